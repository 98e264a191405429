#!/usr/bin/env bash
# Where `skelseg segment` spends its time: a perf sampling profile of one run (self time per
# symbol, all threads), with report.json's seconds per stage beside it.
# Usage: bench/profile.sh [MESH] [RESOLUTION] [TOP]    (default armadillo_15k.obj, 96, 25)
# Needs linux-perf (scripts/setup --perf) and perf_event access (root, or kernel.perf_event_paranoid ≤ 1).
set -euo pipefail
cd "$(dirname "$0")/.."
data="${SKELSEG_DATA:-../shared/data}"
mesh="${1:-$data/meshes/armadillo_15k.obj}"
res="${2:-96}"
top="${3:-25}"
bin=${SKELSEG_BIN:-build/release/skelseg}
[[ -x $bin ]] || { echo "bench/profile.sh: $bin not built (scripts/setup)" >&2; exit 1; }
[[ -f $mesh ]] || { echo "bench/profile.sh: mesh '$mesh' not found (set SKELSEG_DATA)" >&2; exit 1; }
command -v perf >/dev/null || { echo "bench/profile.sh: perf not installed (scripts/setup --perf)" >&2; exit 1; }
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
perf record -q -F 1999 -g -o "$out/perf.data" -- "$bin" --quiet segment "$mesh" -o "$out/seg" --set voxel.resolution="$res" >/dev/null 2>&1
/usr/bin/python3 - "$out/seg/report.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))["seconds"]
print("report.json seconds: " + ", ".join(f"{k} {v:.2f}" for k, v in s.items()))
PY
perf report -i "$out/perf.data" --no-children --sort dso,symbol --stdio --percent-limit 0.5 2>/dev/null |
  grep -E '^ +[0-9.]+%' | sed -E 's/ +-? +-? *$//; s/openvdb::v10_0::/vdb::/g; s/skelseg::\(anonymous namespace\)::/skelseg::/' |
  sed -E 's/<[^ ]*>//g' | cut -c1-150 | head -n "$top"

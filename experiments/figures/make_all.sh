#!/usr/bin/env bash
# Regenerates every figure and table in experiments/figures (PNGs and .md tables), headless.
# Needs scripts/setup (the build, VTK, matplotlib, xvfb) and the shared data folder.
set -euo pipefail
cd "$(dirname "$0")"
[[ -x ../../build/release/skelseg ]] || ../../scripts/setup
start=$(date +%s)
for script in duo_table2_fig5.py fig2_armadillo.py fig3_profiles.py fig4_lshape.py fig5_zone_ankle.py fig6_cow.py fig7_dragon_dino.py gallery.py \
              fig8_buddha_human.py fig9_10_comparison.py resolution_independence.py timing.py; do
  echo "== $script"
  /usr/bin/python3 "$script"
done
# Each PNG and table written now gets the commit and date it was made at.
/usr/bin/python3 figlib.py --stamp-since "$start"
echo "figures written to $(pwd)"

#!/usr/bin/env bash
# A sweep on a real Slurm, end to end on this machine (issue 19): scripts/slurm-up starts a
# one-node cluster, `skelseg sweep --submit` sends a 2 × 2 sweep (two resolutions × two built-in
# shapes) as an array job; one task is cancelled while it runs, `--collect` must report it
# missing and `--resubmit` must complete it; then sweep_means.csv must equal a local `--jobs 2`
# run's (every column but the mean seconds). The cluster is stopped on every exit.
# Usage: tests/slurm/sweep_on_slurm.sh SKELSEG_BIN WORK_DIR
# Exit 77 (ctest: skipped) without root or the Slurm packages, unless CI=true (then it fails).
set -euo pipefail
bin="$1"
work="$2"
root="$(cd "$(dirname "$0")/../.." && pwd)"
fail() { echo "sweep_on_slurm: FAIL: $*" >&2; exit 1; }
skip() {
  [[ "${CI:-}" == "true" ]] && fail "$* (CI must run this test; scripts/setup installs munge and slurm-wlm)"
  echo "sweep_on_slurm: skipped: $*"
  exit 77
}
[[ $(id -u) -eq 0 ]] || skip "needs root (slurmd)"
for b in munged slurmctld slurmd sbatch squeue scancel; do command -v "$b" >/dev/null || skip "$b not installed"; done

rm -rf "$work"
mkdir -p "$work"
cluster="$work/cluster"
trap '"$root/scripts/slurm-down" "$cluster" >/dev/null 2>&1 || true' EXIT
# Ports of their own, so a cluster from a plain scripts/slurm-up can run beside this one.
up="$("$root/scripts/slurm-up" "$cluster" --port 16827)" || fail "scripts/slurm-up failed"
export SLURM_CONF="$cluster/slurm.conf"
[[ "$up" == *"export SLURM_CONF=$SLURM_CONF"* ]] || fail "slurm-up did not name its slurm.conf: $up"

cat >"$work/exp.toml" <<'EOF'
[experiment]
name = "slurm-sweep"
output = "unused"

[[inputs]]
shape = "star"

[[inputs]]
shape = "dumbbell"
EOF
# The star at 160 (task 3) runs for seconds: long enough to be cancelled while it runs.
for name in cluster local; do
  cat >"$work/sweep_$name.toml" <<EOF
[sweep]
base = "exp.toml"
output = "out_$name"

[sweep.grid]
"voxel.resolution" = [64, 160]
EOF
done

# Polls until `cond` holds, at most `limit` seconds.
wait_for() {
  local limit="$1" what="$2"
  shift 2
  local end=$((SECONDS + limit))
  until "$@"; do
    ((SECONDS < end)) || fail "$what: not after $limit s (squeue: $(squeue -h -r -o '%i %T' | tr '\n' ' '))"
    sleep 0.2
  done
}
queue_empty() { [[ -z "$(squeue -h -o %i)" ]]; }
task_state() { squeue -h -r -j "$job" -o '%K %T' | awk -v t="$1" '$1 == t { print $2 }'; }
task3_running() { [[ "$(task_state 3)" == RUNNING ]]; }

cd "$work"
out="$("$bin" --quiet sweep sweep_cluster.toml --submit)" || fail "--submit failed: $out"
job="$(sed -n 's/^submitted job \([0-9]*\):.*/\1/p' <<<"$out")"
[[ -n "$job" ]] || fail "no job id in: $out"
[[ -s out_cluster/sweep.slurm && $(wc -l <out_cluster/jobs.txt) -eq 4 ]] || fail "sweep.slurm or its 4 jobs missing"

wait_for 60 "task 3 running" task3_running
sleep 0.5 # into the segmentation
scancel "${job}_3"
wait_for 120 "the array finished" queue_empty
for t in 1 2 3 4; do [[ -f out_cluster/slurm/task-$t.out && -f out_cluster/slurm/task-$t.err ]] || fail "no output files of task $t"; done
grep -q CANCELLED out_cluster/slurm/task-3.err || fail "task 3 was not cancelled: $(cat out_cluster/slurm/task-3.err)"

set +e
collected="$("$bin" --quiet sweep sweep_cluster.toml --collect)"
rc=$?
set -e
[[ $rc -eq 1 ]] || fail "--collect with a task missing exited $rc: $collected"
[[ "$collected" == *"3 runs finished"* ]] || fail "--collect did not count 3 finished runs: $collected"
grep -q '^s001 shape-star (task 3): missing' <<<"$collected" || fail "--collect did not report task 3 missing: $collected"
[[ $(grep -c '(task ' <<<"$collected") -eq 1 ]] || fail "--collect reported more than task 3: $collected"

resub="$("$bin" --quiet sweep sweep_cluster.toml --resubmit)" || fail "--resubmit failed: $resub"
[[ "$resub" == "resubmitted 1 tasks (3) as job "* ]] || fail "--resubmit did not send task 3 alone: $resub"
wait_for 120 "the resubmitted task finished" queue_empty
collected="$("$bin" --quiet sweep sweep_cluster.toml --collect)" || fail "--collect after --resubmit: $collected"
[[ "$collected" == *"4 runs finished"* ]] || fail "not every run finished after --resubmit: $collected"
again="$("$bin" --quiet sweep sweep_cluster.toml --resubmit)" || fail "second --resubmit failed: $again"
[[ "$again" == "nothing to resubmit: 4 of 4 tasks finished"* ]] || fail "second --resubmit: $again"

"$bin" --quiet sweep sweep_local.toml --jobs 2 >/dev/null || fail "the local sweep failed"
# Every column but mean_seconds (wall time differs from run to run).
no_seconds() {
  /usr/bin/python3 -c 'import csv,sys
rows = list(csv.reader(open(sys.argv[1])))
keep = [i for i, c in enumerate(rows[0]) if c != "mean_seconds"]
assert len(keep) == len(rows[0]) - 1, rows[0]
for r in rows: print(",".join(r[i] for i in keep))' "$1"
}
diff <(no_seconds out_cluster/sweep_means.csv) <(no_seconds out_local/sweep_means.csv) >&2 ||
  fail "sweep_means.csv on Slurm differs from the local run's"
[[ $(wc -l <out_cluster/sweep_means.csv) -eq 3 ]] || fail "sweep_means.csv should have 2 settings"
echo "sweep_on_slurm: passed (jobs $job and the resubmission)"

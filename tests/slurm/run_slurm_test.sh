#!/usr/bin/env bash
# `sca sweep --slurm` on a real single-node Slurm cluster started here
# (scripts/slurm/cluster.sh: munged, slurmctld, slurmd, as root).
#   bash tests/slurm/run_slurm_test.sh SCA_BINARY SOURCE_DIR
# 1. A sharded study (2 robots x 2 controllers x 3 values of k, 2 shards per
#    run: 24 array tasks and a dependent collect job) gives the study.csv of
#    the same study run locally, byte for byte.
# 2. An array task cancelled midway: the table names the missing run, and a
#    resubmission runs only that run.
# Fails (never skips) when the daemons cannot start, with their logs.
set -euo pipefail
sca=$1
src=$2
work=$(mktemp -d /tmp/sca-slurm-test.XXXXXX)
cluster=$work/cluster
t_start=$SECONDS

cleanup() {
  bash "$src"/scripts/slurm/cluster.sh stop "$cluster" || true
  if [ "${SCA_KEEP_SLURM_TEST:-}" != "1" ]; then rm -rf "$work"; else echo "kept $work"; fi
}
trap cleanup EXIT
fail() {
  echo "FAIL: $*" >&2
  bash "$src"/scripts/slurm/cluster.sh logs "$cluster" || true
  exit 1
}
log() { echo "[$((SECONDS - t_start)) s] $*"; }

bash "$src"/scripts/slurm/cluster.sh start "$cluster" || fail "the Slurm daemons did not start"
# shellcheck disable=SC1091
source "$cluster"/env
log "cluster up: $(sinfo -h -o '%P %a %D %T %C')"

# Waits until job $1 has left the queue (at most $2 s), then prints its final state.
wait_job() {
  local id=$1 limit=$2 t0=$SECONDS
  while squeue -h -j "$id" 2>/dev/null | grep -q .; do
    if [ $((SECONDS - t0)) -gt "$limit" ]; then
      squeue >&2 || true
      fail "job $id still queued after $limit s"
    fi
    sleep 0.5
  done
  scontrol show job "$id" 2>/dev/null | grep -o 'JobState=[A-Z_]*' | head -n1 | cut -d= -f2
}

# ---- the second robot: a public robot fitted here, else ASIMO with the left hand only
if [ -f "$src"/../shared/robots/unitree_g1/g1_description/g1_29dof_rev_1_0.urdf ]; then
  mkdir -p "$work"/g1
  "$sca" fit "$src"/../shared/robots/unitree_g1/g1_description/g1_29dof_rev_1_0.urdf \
    --package-path "$src"/../shared/robots/unitree_g1 -o "$work"/g1/m.collision.yaml --pairs > "$work"/fit.log 2>&1 ||
    { cat "$work"/fit.log >&2; fail "sca fit of the G1"; }
  second="{name: g1, model: $work/g1}"
  log "fitted the Unitree G1"
else
  second="{name: asimo-left, model: $src/models/asimo, effectors: [l_hand]}"
  log "no ../shared/robots/unitree_g1: the second robot is ASIMO with the left hand only"
fi

# ---- 1. sharded study on Slurm == the same study locally
cat > "$work"/study.yaml <<YAML
description: the Slurm round trip of the tests
robots:
  - {name: asimo, model: $src/models/asimo}
  - $second
controllers: [nullspace-task-interval, none]
grid:
  k: [10, 20, 30]
sets:
  - {random: 6, seeds: [3], duration: 2}
YAML
"$sca" sweep "$work"/study.yaml --out "$work"/slurm-out --slurm --shards-per-run 2 > "$work"/submit.log 2>&1 ||
  { cat "$work"/submit.log >&2; fail "sca sweep --slurm"; }
cat "$work"/submit.log
grep -q '(24 tasks: 0-23)' "$work"/submit.log || fail "expected 24 array tasks"
collect_id=$(sed -n 's/.*collect job \([0-9]*\).*/\1/p' "$work"/submit.log)
state=$(wait_job "$collect_id" 200)
log "collect job $collect_id: $state"
[ "$state" = COMPLETED ] || { cat "$work"/slurm-out/slurm/logs/*.out >&2 || true; fail "collect job ended $state"; }
"$sca" sweep "$work"/study.yaml --out "$work"/local-out --threads 2 -q || fail "local sweep"
log "local study done"
rows=$(tail -n +2 "$work"/slurm-out/study.csv | wc -l)
[ "$rows" -eq 12 ] || fail "expected 12 rows, got $rows"
complete=$(grep -c ',complete,' "$work"/slurm-out/study.csv || true)
[ "$complete" -eq 12 ] || fail "expected 12 complete runs, got $complete"
[ -f "$work"/slurm-out/plots/k.svg ] || fail "no plot of k"
[ -d "$work"/slurm-out/shards ] || fail "the runs were not sharded"
cmp "$work"/slurm-out/study.csv "$work"/local-out/study.csv ||
  { diff "$work"/slurm-out/study.csv "$work"/local-out/study.csv >&2 || true; fail "Slurm and local study.csv differ"; }
log "study.csv from Slurm (24 shards merged) == local, $(wc -c < "$work"/local-out/study.csv) bytes"

# ---- 2. an array task cancelled midway
cat > "$work"/cancel.yaml <<YAML
robots: [$src/models/asimo]
controllers: [nullspace-task-interval]
grid:
  k: [10, 20, 30]
sets:
  - {random: 800, seeds: [1]}
YAML
"$sca" sweep "$work"/cancel.yaml --out "$work"/cancel-out --slurm > "$work"/submit2.log 2>&1 ||
  { cat "$work"/submit2.log >&2; fail "sca sweep --slurm (cancel study)"; }
cat "$work"/submit2.log
array_id=$(sed -n 's/.*array job \([0-9]*\).*/\1/p' "$work"/submit2.log)
collect_id=$(sed -n 's/.*collect job \([0-9]*\).*/\1/p' "$work"/submit2.log)
victim=asimo-nullspace-task-interval-random800-s1-k=20
t0=$SECONDS
until squeue -h -j "${array_id}_1" -t RUNNING 2>/dev/null | grep -q .; do
  [ $((SECONDS - t0)) -lt 60 ] || fail "array task 1 did not start"
  sleep 0.2
done
sleep 1
[ ! -f "$work/cancel-out/runs/$victim/summary.json" ] || fail "task 1 finished before it could be cancelled"
scancel "${array_id}_1"
log "cancelled array task ${array_id}_1 ($victim) while running"
wait_job "$array_id" 200 > /dev/null
wait_job "$collect_id" 60 > /dev/null
set +e
"$sca" sweep "$work"/cancel.yaml --out "$work"/cancel-out --collect > "$work"/collect.out 2> "$work"/collect.err
code=$?
set -e
cat "$work"/collect.err
[ "$code" -eq 1 ] || fail "--collect with a missing run: exit $code, expected 1"
grep -q "run $victim missing" "$work"/collect.err || fail "the missing run is not named"
grep -q "array task 1 started 1 time, did not finish" "$work"/collect.err || fail "the cancelled task is not named"
grep -q "^$victim,missing," "$work"/cancel-out/study.csv || fail "study.csv has no missing row for $victim"
[ "$(grep -c ',complete,' "$work"/cancel-out/study.csv)" -eq 2 ] || fail "expected 2 complete runs"
before_0=$(stat -c %y "$work"/cancel-out/runs/asimo-nullspace-task-interval-random800-s1-k=10/summary.json)
"$sca" sweep "$work"/cancel.yaml --out "$work"/cancel-out --slurm > "$work"/submit3.log 2>&1 ||
  { cat "$work"/submit3.log >&2; fail "resubmission"; }
cat "$work"/submit3.log
grep -q '(1 tasks: 1)' "$work"/submit3.log || fail "the resubmission should run array task 1 only"
collect_id=$(sed -n 's/.*collect job \([0-9]*\).*/\1/p' "$work"/submit3.log)
state=$(wait_job "$collect_id" 200)
[ "$state" = COMPLETED ] || fail "collect job of the resubmission ended $state"
[ "$(grep -c ',complete,' "$work"/cancel-out/study.csv)" -eq 3 ] || fail "the resubmission did not complete the study"
after_0=$(stat -c %y "$work"/cancel-out/runs/asimo-nullspace-task-interval-random800-s1-k=10/summary.json)
[ "$before_0" = "$after_0" ] || fail "a finished run was run again"
log "the table named $victim, the resubmission ran only it; slurm test passed in $((SECONDS - t_start)) s"

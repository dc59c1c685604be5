#!/usr/bin/env bash
# What `sca sweep` adds to the batches it runs: a local study of RUNS runs of
# EPISODES random episodes each on ASIMO (one seed per run), timed from the
# command's start to its end, against the sum of the batch wall times the runs
# record (DIR/timings.csv). With THREADS = 1 the runs go one after another and
# the overhead is elapsed / sum - 1; with more threads each run takes one core
# and the sum is spread over THREADS lanes: elapsed * THREADS / sum - 1.
# DURATION (seconds, default the batch default of 6) shortens the episodes:
# shorter batches make the fixed cost per run a larger share.
#   bash scripts/bench-sweep.sh [RUNS=1000] [EPISODES=100] [THREADS=1] [DURATION]   # needs build/cli/sca
set -euo pipefail
cd "$(dirname "$0")/.."
runs=${1:-1000}
episodes=${2:-100}
threads=${3:-1}
duration=${4:-}
sca=${SCA:-build/cli/sca}
dir=$(mktemp -d /tmp/sca-bench-sweep.XXXXXX)
trap 'rm -rf "$dir"' EXIT
seeds=$(seq -s, 1 "$runs")
cat > "$dir"/study.yaml <<YAML
description: overhead of sca sweep, $runs runs of $episodes episodes
robots: [$PWD/models/asimo]
sets:
  - {random: $episodes, seeds: [$seeds]${duration:+, duration: $duration}}
YAML
t0=$(date +%s.%N)
"$sca" sweep "$dir"/study.yaml --out "$dir"/out --threads "$threads" -q
t1=$(date +%s.%N)
python3 - "$dir"/out/timings.csv "$t0" "$t1" "$threads" "$runs" "$episodes" <<'PY'
import csv, sys
path, t0, t1, threads, runs, episodes = sys.argv[1], float(sys.argv[2]), float(sys.argv[3]), int(sys.argv[4]), sys.argv[5], sys.argv[6]
rows = list(csv.DictReader(open(path)))
assert all(r["status"] == "complete" for r in rows), "incomplete study"
total = sum(float(r["batch_wall_s"]) for r in rows)
elapsed = t1 - t0
lanes = min(threads, len(rows))
overhead = elapsed * lanes / total - 1.0
print(f"sca sweep: {runs} runs x {episodes} episodes, {threads} thread(s): elapsed {elapsed:.2f} s, "
      f"sum of batch wall times {total:.2f} s over {lanes} lane(s): overhead {100 * overhead:.2f} %")
PY

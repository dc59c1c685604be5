#!/usr/bin/env bash
# The soak (issue 7): `sca batch --random` on ASIMO (both arms, seeded, the
# paper's controller), then 1,000 targets on every other model in models/ and
# on each public robot of ../shared/robots (fitted first with `sca fit
# --pairs`). Prints, per robot, the
# red-zone entries, NaN count, joint-limit violations, reach rate within the
# reach tolerance (1 mm) and the wall time; fails when a safety figure is not
# zero or a reach rate is below 99.5 %. Takes minutes: not in the
# default test run.
#   bash scripts/soak.sh                 # 10000 ASIMO targets, seed 2007
#   SOAK_N=1000 SOAK_SEED=5 bash scripts/soak.sh
set -euo pipefail
cd "$(dirname "$0")/.."
n=${SOAK_N:-10000} seed=${SOAK_SEED:-2007} n_other=${SOAK_N_OTHER:-1000}
sca=${SCA_BINARY:-build/cli/sca}
[ -x "$sca" ] || bash scripts/build.sh
outdir=${SOAK_OUT:-out/soak}
mkdir -p "$outdir"
status=0
field() { grep -o "\"$2\": *[-0-9.eE+a-z]*" "$1" | head -1 | sed 's/.*: *//'; }
soak() {  # name model count min_reach_percent
  local name=$1 model=$2 count=$3 min_reach=$4 out=$outdir/$1
  rm -rf "$out"
  set +e
  "$sca" batch --robot "$model" --random "$count" --seed "$seed" --quiet --out "$out" 2> "$outdir/$name.stderr"
  local rc=$?
  set -e
  if [ ! -f "$out/summary.json" ]; then
    echo "$name: FAILED (exit $rc): $(head -c 300 "$outdir/$name.stderr")"; status=1; return
  fi
  local s=$out/summary.json
  local red nan lim tt tr wall
  red=$(field "$s" red_zone_violations); nan=$(field "$s" nan_count); lim=$(field "$s" joint_limit_violations)
  tt=$(field "$s" targets_total); tr=$(field "$s" targets_reached); wall=$(field "$s" wall_s)
  local rate
  rate=$(awk -v a="$tr" -v b="$tt" 'BEGIN { printf "%.2f", (b > 0 ? 100 * a / b : 0) }')
  printf '%-12s episodes %6s  red-zone entries %s  NaN %s  limit violations %s  reached %s/%s = %s %%  emergency stops %s  unreachable %s  wall %.1f s\n' \
    "$name" "$(field "$s" episodes)" "$red" "$nan" "$lim" "$tr" "$tt" "$rate" "$(field "$s" emergency_stops)" \
    "$(field "$s" unreachable)" "$wall"
  if [ "$red" != 0 ] || [ "$nan" != 0 ] || [ "$lim" != 0 ]; then status=1; fi
  if awk -v r="$rate" -v m="$min_reach" 'BEGIN { exit !(r < m) }'; then
    echo "$name: reach rate $rate % below $min_reach %"; status=1
  fi
}
soak asimo models/asimo "$n" 99.5
for m in models/*/; do
  [ -f "$m/robot.yaml" ] || continue
  name=$(basename "$m")
  [ "$name" = asimo ] && continue
  soak "$name" "$m" "$n_other" 99.5
done
# The public robots: fitted here with `sca fit --pairs` (capsules, manifest,
# pair exclusions, rest posture), as a new user would, then soaked.
public=(
  "unitree_h1 h1_description/urdf/h1.urdf ."
  "icub example-robot-data/robots/icub_description/robots/icub.urdf example-robot-data/robots"
  "unitree_g1 g1_description/g1_29dof_rev_1_0.urdf ."
)
for entry in "${public[@]}"; do
  read -r name urdf root <<<"$entry"
  dir=../shared/robots/$name
  if [ ! -f "$dir/$urdf" ]; then echo "$name: $dir/$urdf absent, not soaked"; continue; fi
  model=$outdir/models/$name
  rm -rf "$model"; mkdir -p "$model"
  if ! "$sca" fit "$dir/$urdf" --package-path "$dir/$root" -o "$model/m.collision.yaml" --pairs > "$outdir/$name.fit.log" 2>&1; then
    echo "$name: FAILED to fit (see $outdir/$name.fit.log)"; status=1; continue
  fi
  soak "$name" "$model" "$n_other" 99.5
done
exit $status

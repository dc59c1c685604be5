#!/usr/bin/env bash
# The soak: a wide search for safety failures. `sca batch --random` with the
# paper's controller, for several seeds, on ASIMO, on every other model in
# models/ and on each public robot of ../shared/robots that `sca fit --pairs`
# supports (fitted here first, as a new user would). Prints, per robot and
# seed, the red-zone entries, emergency stops, NaN count, joint-limit
# violations, reach rate within the reach tolerance (1 mm) and the wall time,
# then one total line per robot. Every red-zone entry is printed as one line
# that reproduces it:
#   RED robot=R seed=S episode=random-K t=T pair=A-B d=D  (sca batch --robot M --random N --seed S)
# Fails when a safety figure is not zero or a robot's reach rate is below
# 99.5 %. Takes minutes: not in the default test run (tests/realrobot runs a
# small variant of the same search).
#   bash scripts/soak.sh                                   # ASIMO 10,000 x 2 seeds, 1,000 x 2 seeds elsewhere
#   SOAK_SEEDS="1 2 3 4" SOAK_N=5000 SOAK_N_OTHER=5000 bash scripts/soak.sh   # 20,000 per robot
set -euo pipefail
cd "$(dirname "$0")/.."
n=${SOAK_N:-10000} n_other=${SOAK_N_OTHER:-1000}
read -r -a seeds <<<"${SOAK_SEEDS:-2007 5555}"
sca=${SCA_BINARY:-build/cli/sca}
[ -x "$sca" ] || bash scripts/build.sh
outdir=${SOAK_OUT:-out/soak}
shared=${SOAK_SHARED:-../shared/robots}
mkdir -p "$outdir"
status=0
field() { grep -o "\"$2\": *[-0-9.eE+a-z]*" "$1" | head -1 | sed 's/.*: *//'; }

# Locates the first red-zone step of episode K of a seeded random set: reruns
# that one episode with a trace (the same episodes: a target file with the
# same robot, count, seed and clearance) and prints the RED line.
locate_red() {  # name model count seed episode_index episode_name
  local name=$1 model=$2 count=$3 seed=$4 k=$5 ep=$6 dir=$outdir/red/$1-$4-$5
  rm -rf "$dir"; mkdir -p "$dir"
  printf 'robot: %s\ncontroller: nullspace-task-interval\nrandom: {n: %s, seed: %s, clearance: 0.05}\n' \
    "$(cd "$model" && pwd)" "$count" "$seed" > "$dir/episode.yaml"
  "$sca" run "$dir/episode.yaml" --episode "$k" --out "$dir/run" > /dev/null 2>&1 || true
  local where="(trace not written)"
  if [ -f "$dir/run/trace.csv" ]; then
    where=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; ++i) c[$i] = i; next }
                     $c["zone"] == "red" { printf "t=%.3f pair=%s-%s d=%.6f", $c["t"], $c["link_a"], $c["link_b"], $c["min_distance"]; exit }' \
            "$dir/run/trace.csv")
  fi
  echo "RED robot=$name seed=$seed episode=$ep $where  (sca batch --robot $model --random $count --seed $seed)"
}

soak_seed() {  # name model count seed -> appends "episodes red estop nan lim reached total wall" to $totals
  local name=$1 model=$2 count=$3 seed=$4 out=$outdir/$1-$4
  rm -rf "$out"
  set +e
  "$sca" batch --robot "$model" --random "$count" --seed "$seed" --quiet --out "$out" 2> "$outdir/$name-$seed.stderr"
  local rc=$?
  set -e
  if [ ! -f "$out/summary.json" ]; then
    echo "$name seed $seed: FAILED (exit $rc): $(head -c 300 "$outdir/$name-$seed.stderr")"; status=1; return
  fi
  local s=$out/summary.json red estop nan lim tt tr wall
  red=$(field "$s" red_zone_violations); estop=$(field "$s" emergency_stops); nan=$(field "$s" nan_count)
  lim=$(field "$s" joint_limit_violations); tt=$(field "$s" targets_total); tr=$(field "$s" targets_reached)
  wall=$(field "$s" wall_s)
  printf '%-12s seed %-6s episodes %6s  red-zone entries %s  emergency stops %s  NaN %s  limit violations %s  reached %s/%s  min distance %s m  wall %.1f s\n' \
    "$name" "$seed" "$(field "$s" episodes)" "$red" "$estop" "$nan" "$lim" "$tr" "$tt" "$(field "$s" min_distance_m)" "$wall"
  if [ "$red" != 0 ] || [ "$estop" != 0 ] || [ "$nan" != 0 ] || [ "$lim" != 0 ]; then status=1; fi
  # episodes.csv columns: index,name,...,red_zone_entered (10th)
  awk -F, 'NR > 1 && $10 == 1 { print $1, $2 }' "$out/episodes.csv" | while read -r k ep; do
    locate_red "$name" "$model" "$count" "$seed" "$k" "$ep"
  done
  echo "$(field "$s" episodes) $red $estop $nan $lim $tr $tt $wall" >> "$totals"
}

soak() {  # name model count
  local name=$1 model=$2 count=$3
  totals=$(mktemp)
  for seed in "${seeds[@]}"; do soak_seed "$name" "$model" "$count" "$seed"; done
  awk -v name="$name" -v seeds="${seeds[*]}" '
    { e += $1; r += $2; s += $3; n += $4; l += $5; tr += $6; tt += $7; w += $8 }
    END { printf "TOTAL %-12s seeds %s: episodes %d  red-zone entries %d  emergency stops %d  NaN %d  limit violations %d  reached %d/%d = %.2f %%  wall %.1f s\n",
                 name, seeds, e, r, s, n, l, tr, tt, (tt > 0 ? 100 * tr / tt : 0), w
          if (tt == 0 || 100 * tr / tt < 99.5) exit 1 }' "$totals" || { echo "$name: reach rate below 99.5 %"; status=1; }
  rm -f "$totals"
}

soak asimo models/asimo "$n"
for m in models/*/; do
  [ -f "$m/robot.yaml" ] || continue
  name=$(basename "$m")
  [ "$name" = asimo ] && continue
  soak "$name" "$m" "$n_other"
done
# The public robots: fitted here with `sca fit --pairs` (capsules, manifest,
# pair exclusions, rest posture), as a new user would, then soaked.
public=(
  "unitree_h1 h1_description/urdf/h1.urdf ."
  "icub example-robot-data/robots/icub_description/robots/icub.urdf example-robot-data/robots"
  "unitree_g1 g1_description/g1_29dof_rev_1_0.urdf ."
  "pr2 example-robot-data/robots/pr2_description/urdf/pr2.urdf example-robot-data"
  "baxter example-robot-data/robots/baxter_description/urdf/baxter.urdf example-robot-data"
  "dexmate_vega dexmate-urdf/robots/humanoid/vega_1/vega.urdf dexmate-urdf"
)
for entry in "${public[@]}"; do
  read -r name urdf root <<<"$entry"
  dir=$shared/$name
  if [ ! -f "$dir/$urdf" ]; then echo "$name: $dir/$urdf absent, not soaked"; continue; fi
  model=$outdir/models/$name
  rm -rf "$model"; mkdir -p "$model"
  if ! "$sca" fit "$dir/$urdf" --package-path "$dir/$root" -o "$model/m.collision.yaml" --pairs > "$outdir/$name.fit.log" 2>&1; then
    echo "$name: FAILED to fit (see $outdir/$name.fit.log)"; status=1; continue
  fi
  soak "$name" "$model" "$n_other"
done
exit $status

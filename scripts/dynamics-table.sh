#!/usr/bin/env bash
# The kinematic-vs-MuJoCo table of docs/results.md: the 100-target set on
# ASIMO (models/asimo/random-100.yaml) for every controller, in the kinematic
# loop and in the MuJoCo simulation, with the reach counted at 1 mm (the
# file's tolerance) and at 5 mm (the issue's). Prints a markdown table; the
# batch outputs stay in OUT.
#   bash scripts/dynamics-table.sh [BUILD_DIR (default build)] [OUT (default out/dynamics)]
set -euo pipefail
cd "$(dirname "$0")/.."
build=${1:-build}
out=${2:-out/dynamics}
sca="$build/cli/sca"
[ -x "$sca" ] || { echo "dynamics-table: $sca not built (cmake --build $build)" >&2; exit 1; }
mkdir -p "$out"
file1=models/asimo/random-100.yaml
file5="$out/random-100-5mm.yaml"
# The same set at 5 mm: the tolerance changed, the robot path made absolute.
sed -e 's/^reach_tolerance: .*/reach_tolerance: 0.005/' -e "s#^robot: .*#robot: $PWD/models/asimo#" "$file1" >"$file5"

controllers=(nullspace-task-interval none emergency-stop gradient-nullspace repulsive-task-priority)
for c in "${controllers[@]}"; do
  for sim in kinematic mujoco; do
    for tol in 1 5; do
      f=$file1
      [ "$tol" = 5 ] && f=$file5
      d="$out/$c-$sim-${tol}mm"
      rm -rf "$d"
      # exit code 1: the run had safety failures (the baselines do): expected here
      "$sca" batch "$f" --controller "$c" --sim "$sim" --quiet --out "$d" || [ $? -eq 1 ]
    done
  done
done

# One value of a summary.json (our writer puts one key per line).
val() { sed -n "s/^  \"$2\": \(.*\)$/\1/p" "$1" | sed 's/,$//' | head -1; }

echo "| controller | simulation | red-zone episodes | targets reached, 5 mm | targets reached, 1 mm | MuJoCo self-contacts (episodes) | deepest penetration [mm] | min distance [mm] | joint tracking max / rms [rad] | hand tracking max [mm] | wall, 1 mm run [s] |"
echo "|---|---|---|---|---|---|---|---|---|---|---|"
for c in "${controllers[@]}"; do
  for sim in kinematic mujoco; do
    s1="$out/$c-$sim-1mm/summary.json"
    s5="$out/$c-$sim-5mm/summary.json"
    total=$(val "$s1" targets_total)
    r1=$(val "$s1" targets_reached)
    r5=$(val "$s5" targets_reached)
    red=$(val "$s1" red_zone_violations)
    mind=$(val "$s1" min_distance_m)
    wall=$(val "$s1" wall_s)
    if [ "$sim" = mujoco ]; then
      con="$(val "$s1" sim_contacts) ($(val "$s1" sim_contact_episodes))"
      pen=$(awk -v v="$(val "$s1" sim_max_penetration_m)" 'BEGIN{printf "%.1f", v*1000}')
      trk=$(awk -v a="$(val "$s1" tracking_error_max)" -v b="$(val "$s1" tracking_error_rms)" 'BEGIN{printf "%.3f / %.4f", a, b}')
      hand=$(awk -v v="$(val "$s1" effector_tracking_max_m)" 'BEGIN{printf "%.1f", v*1000}')
    else
      con="-"; pen="-"; trk="0 / 0"; hand="0"
    fi
    awk -v c="$c" -v sim="$sim" -v red="$red" -v r1="$r1" -v r5="$r5" -v t="$total" -v con="$con" -v pen="$pen" \
      -v mind="$mind" -v trk="$trk" -v hand="$hand" -v wall="$wall" 'BEGIN{
        printf "| `%s` | %s | %d | %d/%d (%.1f%%) | %d/%d (%.1f%%) | %s | %s | %.1f | %s | %s | %.1f |\n",
          c, sim, red, r5, t, 100*r5/t, r1, t, 100*r1/t, con, pen, mind*1000, trk, hand, wall }'
  done
done

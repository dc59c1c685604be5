#!/usr/bin/env bash
# Installs dependencies, builds, and runs the main job on the bundled ASIMO
# model: the 100-target batch with the paper's controller (summary table on
# stdout), then the Fig. 6 scenario with its plots.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
sca=./build/cli/sca
$sca batch models/asimo/random-100.yaml --out out/random-100
$sca run models/asimo/fig6.yaml --out out/fig6
$sca plot out/fig6
$sca model models/asimo --svg out/asimo-rest.svg > /dev/null
echo "demo: outputs in out/random-100, out/fig6 (trace.csv, summary.json, fig6a_xy.svg, fig6b_time.svg)"

#!/usr/bin/env bash
# Installs dependencies, builds, and runs the main job on the bundled ASIMO model.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/install-deps.sh
bash scripts/build.sh
./build/cli/sca model models/asimo --svg out/asimo-rest.svg

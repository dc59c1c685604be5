#!/usr/bin/env bash
# Installs the Debian packages sca needs. Non-interactive and idempotent:
# packages that are already installed are skipped, and apt is not touched at
# all when nothing is missing. Run as root (CI and the README commands do).
set -euo pipefail
pkgs=(
  build-essential cmake pkg-config
  libfcl-dev libccd-dev libeigen3-dev liburdfdom-dev libassimp-dev
  libyaml-cpp-dev libcli11-dev libtinyxml2-dev
  # the physics simulation of `sca run/batch --sim mujoco` (MuJoCo 2.2.2)
  libmujoco-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libjs-three zlib1g-dev
  # the viewer's browser test (sca view) runs in headless Chromium
  chromium
  cppcheck
  # the Python module (cli/python, tests/python): Debian's /usr/bin/python3
  pybind11-dev python3-pybind11 python3-numpy python3-dev python3-pytest
  # `sca sweep --slurm` and its test on a single-node cluster (tests/slurm)
  slurm-wlm munge
)
missing=()
for p in "${pkgs[@]}" "$@"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done
if [ ${#missing[@]} -eq 0 ]; then
  echo "install-deps: all ${#pkgs[@]} packages present"
  exit 0
fi
echo "install-deps: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO=sudo; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"

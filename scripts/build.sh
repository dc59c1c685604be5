#!/usr/bin/env bash
# Configures and builds sca (Release) into build/. Warnings are errors when CI=true.
set -euo pipefail
cd "$(dirname "$0")/.."
werror=OFF
if [ "${CI:-}" = "true" ]; then werror=ON; fi
cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DSCA_WERROR=${werror} "$@" >/dev/null
cmake --build build -j"$(nproc)"
# The Python module (build/cli/python/sca, when pybind11 is installed): made
# importable for Debian's /usr/bin/python3 by a .pth file in its site
# directory that points at the build tree (as root; `cmake --install` puts a
# copy in place instead).
if [ -d build/cli/python/sca ] && [ -x /usr/bin/python3 ] && [ "$(id -u)" -eq 0 ]; then
  site=$(/usr/bin/python3 -c 'import sysconfig; print(sysconfig.get_path("purelib"))')
  mkdir -p "$site"
  printf '%s\n' "$PWD/build/cli/python" > "$site/sca-build.pth"
fi

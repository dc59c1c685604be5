#!/usr/bin/env bash
# Renders docs/viewer-fig6.png: `sca view` on the Fig. 6 scenario, the
# paper's controller beside the same move without avoidance (`--compare none`),
# at t = 0.95 s (inside the yellow zone), screenshot by headless Chromium.
# Usage: scripts/viewer-screenshot.sh [SCA_BINARY] [OUT.png]
set -euo pipefail
cd "$(dirname "$0")/.."
sca=${1:-./build/cli/sca}
out=${2:-docs/viewer-fig6.png}
chromium=${CHROMIUM:-/usr/bin/chromium}
[ -x "$sca" ] || { echo "viewer-screenshot: no sca binary at $sca (build first)" >&2; exit 2; }
[ -x "$chromium" ] || { echo "viewer-screenshot: $chromium is absent (apt-get install chromium)" >&2; exit 2; }
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
"$sca" run models/asimo/fig6.yaml --out "$tmp/fig6" > /dev/null || [ $? -eq 1 ]
"$sca" view "$tmp/fig6" --compare none -o "$tmp/fig6.html"
mkdir -p "$(dirname "$out")"
timeout 120 "$chromium" --headless --no-sandbox --disable-gpu --enable-unsafe-swiftshader --disable-quic \
  --no-first-run --disable-background-networking --disable-component-update --disable-sync --hide-scrollbars \
  --virtual-time-budget=4000 --user-data-dir="$tmp/profile" --window-size=1400,800 \
  --screenshot="$out" "file://$tmp/fig6.html#t=0.95" > "$tmp/chromium.log" 2>&1 \
  || { cat "$tmp/chromium.log" >&2; exit 1; }
echo "wrote $out"

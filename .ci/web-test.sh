#!/usr/bin/env bash
# Headless-browser test of the web build: serve dist/ on 127.0.0.1, load the page in Debian's
# Chromium (SwiftShader WebGL), and check that the app rendered (a non-blank screenshot with plot
# content) and that the console shows no panic. Prints where the screenshot is.
set -euo pipefail
cd "$(dirname "$0")/.."
DIST=${1:-dist}
OUT=${OUT:-target/web-test}
mkdir -p "$OUT"
PORT=${PORT:-8765}
python3 -m http.server "$PORT" --bind 127.0.0.1 --directory "$DIST" >"$OUT/server.log" 2>&1 &
SERVER=$!
trap 'kill $SERVER 2>/dev/null || true' EXIT
for _ in $(seq 1 50); do
  curl -fs "http://127.0.0.1:$PORT/" >/dev/null 2>&1 && break
  sleep 0.2
done
PROFILE=$(mktemp -d)
start=$(date +%s.%N)
timeout 120 chromium --headless --no-sandbox --enable-unsafe-swiftshader --use-angle=swiftshader \
  --disable-background-networking --disable-component-update --disable-sync --no-first-run \
  --disable-gpu-sandbox --user-data-dir="$PROFILE" --window-size=1280,800 \
  --virtual-time-budget=20000 --enable-logging=stderr --v=0 \
  --screenshot="$OUT/screenshot.png" "http://127.0.0.1:$PORT/" >"$OUT/console.log" 2>&1 || true
end=$(date +%s.%N)
echo "web test: screenshot at $OUT/screenshot.png (chromium run $(echo "$end - $start" | bc) s)"
if [ ! -s "$OUT/screenshot.png" ]; then
  echo "web test FAILED: no screenshot"; exit 1
fi
if grep -Eiq "panicked|RuntimeError|unreachable executed" "$OUT/console.log"; then
  echo "web test FAILED: panic in the console:"; grep -Ei "panicked|RuntimeError" "$OUT/console.log" | head; exit 1
fi
if ! grep -q "resetlab: first frame" "$OUT/console.log"; then
  echo "web test FAILED: the app did not log its first frame"; tail -20 "$OUT/console.log"; exit 1
fi
# Non-blank with plot content: many distinct colours, and the plot area not uniform.
colours=$(convert "$OUT/screenshot.png" -format %k info:)
plot_sd=$(convert "$OUT/screenshot.png" -crop 800x500+400+150 -colorspace Gray -format "%[fx:standard_deviation]" info:)
echo "web test: $colours distinct colours, plot-area grey std-dev $plot_sd"
if [ "$colours" -lt 50 ] || [ "$(echo "$plot_sd < 0.02" | bc)" = 1 ]; then
  echo "web test FAILED: the page looks blank"; exit 1
fi
echo "web test passed"

# Files and links in the real browser: open a design JSON written by the CLI, save it back as a
# download, refuse a non-design, explain a damaged link (playwright-core from .tools, see .ci/run).
DESIGN="$OUT/set2-sosre.json"
cargo run -q -p resetlab-cli -- preset set2-sosre > "$DESIGN"
node .ci/web-files.js "http://127.0.0.1:$PORT/" "$DESIGN" "$OUT"

# Every tab clicked, the paper table run in the browser's time slices, two lessons by link;
# screenshots of every view land in $OUT (UPDATE_DOCS_IMG=1 copies them into docs/img/).
node .ci/web-tabs.js "http://127.0.0.1:$PORT/" "$OUT"
if [ "${UPDATE_DOCS_IMG:-0}" = 1 ]; then
  mkdir -p docs/img
  convert "$OUT/screenshot.png" -colors 96 PNG8:docs/img/app.png
  for f in "$OUT"/view-*.png "$OUT"/lesson-*.png; do
    convert "$f" -colors 96 "PNG8:docs/img/$(basename "$f")"
  done
fi

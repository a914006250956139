#!/usr/bin/env bash
# Builds vibro-core as WebAssembly, checks it in Node.js against the host (every number
# bit for bit, analytic and Monte Carlo), then loads the web page in headless
# Chromium at two slider settings and checks the screenshots.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
rustup target list --installed | grep -qx wasm32-unknown-unknown || rustup target add wasm32-unknown-unknown
command -v node >/dev/null || { apt-get update -qq && apt-get install -y -qq nodejs; }
command -v chromium >/dev/null || { apt-get update -qq && apt-get install -y -qq chromium; }

(cd "$here" && cargo build --release --quiet --target wasm32-unknown-unknown)
wasm="$here/target/wasm32-unknown-unknown/release/vibro_wasm.wasm"
work=$(mktemp -d)
node "$here/run.mjs" "$wasm" > "$work/wasm.txt"
(cd "$root" && cargo run --profile opt-test --quiet --example embedded_reference) > "$work/host.txt"
cat "$work/wasm.txt"
python3 "$root/examples/compare_outputs.py" "$work/host.txt" "$work/wasm.txt" "wasm"

# The page, served on loopback (Chromium does not fetch WebAssembly from file://).
cp "$here/web/index.html" "$here/web/app.js" "$wasm" "$work/"
port=$(python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
python3 -m http.server "$port" --bind 127.0.0.1 --directory "$work" > /dev/null 2>&1 &
server=$!
trap 'kill $server 2>/dev/null || true' EXIT
for _ in $(seq 50); do python3 -c "import urllib.request; urllib.request.urlopen('http://127.0.0.1:$port/index.html')" 2>/dev/null && break; sleep 0.1; done
shot() {
  chromium --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync \
    --user-data-dir="$work/profile-$1" --window-size=1200,900 --virtual-time-budget=10000 \
    --screenshot="$work/$1.png" "http://127.0.0.1:$port/index.html?$2" > /dev/null 2>&1
}
shot a "r=0.9&f=1"
shot b "r=0.4&f=2&theory=5"
python3 "$here/check_png.py" "$work/a.png" "$work/b.png"
cp "$work/b.png" /tmp/vibro-web-screenshot.png
echo "wasm: module $(wc -c < "$wasm") bytes; web page checked in headless Chromium"

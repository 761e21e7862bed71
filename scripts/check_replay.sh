#!/usr/bin/env bash
# check_replay.sh — load a replay page (written by `prrtc run WORLD --out DIR`) in headless
# Chromium and check that it draws: the script ran, the ego footprint and the trail were
# drawn into the scene at the requested time. Also saves a screenshot.
#
#   scripts/check_replay.sh [WORLD] [T]     (default worlds/cross_traffic.ron, T = 15 s)
#
# Needs the Debian `chromium` package (apt-get install -y chromium) and a built
# target/release/prrtc. Not part of `cargo test`: it needs a browser.
set -euo pipefail
cd "$(dirname "$0")/.."
world=${1:-worlds/cross_traffic.ron}
t=${2:-15}
browser=$(command -v chromium || command -v chromium-browser || true)
if [ -z "$browser" ]; then
    echo "check_replay: chromium not found (apt-get install -y chromium)" >&2
    exit 2
fi
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
./target/release/prrtc run "$world" --out "$out/run" >/dev/null || true  # any outcome can be replayed
page="$out/run/replay.html"
[ -s "$page" ] || { echo "check_replay: no $page" >&2; exit 1; }
flags=(--headless --no-sandbox --disable-gpu --disable-background-networking
       --disable-component-update --no-first-run --user-data-dir="$out/profile"
       --virtual-time-budget=3000)
"$browser" "${flags[@]}" --dump-dom "file://$page?t=$t" > "$out/dom.html" 2>/dev/null
"$browser" "${flags[@]}" --window-size=1300,1150 --screenshot="$out/replay.png" "file://$page?t=$t" >/dev/null 2>&1
fail=0
check() { if grep -q -- "$1" "$out/dom.html"; then echo "PASS  $2"; else echo "FAIL  $2"; fail=1; fi; }
check 'data-replay-ready="true"' "the replay script ran"
check 'id="replay-ego"[^>]*points="[-0-9.]' "the ego footprint is drawn"
check 'id="replay-trail"[^>]*points="[-0-9.]' "the driven trail is drawn"
check "readout\">t ${t}" "the read-out shows t = $t s"
mkdir -p target
cp "$out/replay.png" target/replay-screenshot.png
echo "screenshot: target/replay-screenshot.png"
exit $fail

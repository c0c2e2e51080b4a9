#!/usr/bin/env bash
# Regenerate screenshots/*.png from the real app under Xvfb.
# Needs: apt-get install -y --no-install-recommends xvfb imagemagick xdotool
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release
export DISPLAY=:97
Xvfb "$DISPLAY" -screen 0 1600x1000x24 -nolisten tcp &
XVFB=$!
trap 'kill $APP $XVFB 2>/dev/null || true' EXIT
sleep 1
XDG_RUNTIME_DIR=$(mktemp -d) ./target/release/ballboy &
APP=$!
sleep 4
import -window root screenshots/demo_court.png
# "Plan path" sits below the planner controls in the left panel (positions for 1600x1000;
# re-measure them from demo_court.png when the panel changes).
xdotool mousemove 43 622 click 1
sleep 1.5
import -window root screenshots/ga_live.png
sleep 4
import -window root screenshots/plan_done.png
# The white-line mask overlay: its checkbox is the first one under "Overlays".
xdotool mousemove 15 273 click 1
sleep 0.5
xdotool mousemove 600 300
sleep 0.5
xdotool mousemove 620 320
sleep 1
import -window root screenshots/mask_overlay.png
# Start a retrieval with the simulated EV3 ("Start retrieval" in the Robot panel), then STOP.
xdotool mousemove 15 273 click 1
xdotool mousemove 70 205 click 1
sleep 6
import -window root screenshots/retrieval_running.png
xdotool mousemove 150 668 click 1
sleep 2
import -window root screenshots/retrieval_stopped.png
echo "wrote screenshots/demo_court.png ga_live.png plan_done.png mask_overlay.png retrieval_running.png retrieval_stopped.png"

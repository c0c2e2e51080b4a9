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
xdotool mousemove 43 759 click 1
sleep 1.5
import -window root screenshots/ga_live.png
sleep 4
import -window root screenshots/plan_done.png
# The white-line mask overlay: its checkbox is the first one under "Overlays".
xdotool mousemove 15 410 click 1
sleep 0.5
xdotool mousemove 600 300
sleep 0.5
xdotool mousemove 620 320
sleep 1
import -window root screenshots/mask_overlay.png
# Start a retrieval with the simulated EV3 ("Start retrieval" in the Robot panel), then STOP
# (in the bottom bar).
xdotool mousemove 15 410 click 1
xdotool mousemove 54 342 click 1
sleep 6
import -window root screenshots/retrieval_running.png
xdotool mousemove 127 873 click 1
sleep 2
import -window root screenshots/retrieval_stopped.png
# Calibrate by clicking: the button in the Calibration panel, then the first five keypoints the
# app asks for, at the demo camera's projections of them (image drawn at x 307.6 + 0.5523·u,
# y 9.2 + 0.5523·v on this screen).
xdotool mousemove 63 108 click 1
sleep 0.5
for p in "358 136" "882 484" "1160 134" "769 58" "640 100"; do
  set -- $p
  xdotool mousemove "$1" "$2" click 1
  sleep 0.4
done
xdotool mousemove 990 230
sleep 1
import -window root screenshots/manual_calibration.png
echo "wrote screenshots/demo_court.png ga_live.png plan_done.png mask_overlay.png retrieval_running.png retrieval_stopped.png manual_calibration.png"

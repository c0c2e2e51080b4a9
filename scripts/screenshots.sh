#!/usr/bin/env bash
# Regenerate screenshots/*.png from the real app under Xvfb, at 1280×720 and 1920×1080.
# Needs: apt-get install -y --no-install-recommends xvfb imagemagick xdotool
# Positions in the left panel are fixed (the panel is 340 points wide, top-aligned); where the
# image is drawn follows from the layout (see the calibration step).
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release
mkdir -p screenshots
export DISPLAY=:97
Xvfb "$DISPLAY" -screen 0 1920x1080x24 -nolisten tcp &
XVFB=$!
APP=
trap 'kill $APP $XVFB 2>/dev/null || true' EXIT
sleep 1

shot() { import -window root -crop "${W}x${H}+0+0" +repage "screenshots/$1_${W}x${H}.png"; }

for size in 1280x720 1920x1080; do
  W=${size%x*}
  H=${size#*x}
  XDG_RUNTIME_DIR=$(mktemp -d) XDG_DATA_HOME=$(mktemp -d) ./target/release/ballboy &
  APP=$!
  sleep 2
  WIN=$(xdotool search --sync --name '^ballboy$' | head -1)
  xdotool windowmove "$WIN" 0 0 windowsize "$WIN" "$W" "$H"
  sleep 4
  shot demo
  # Plan path (left panel, below Live source), the GA live, then done.
  xdotool mousemove 43 191 click 1
  sleep 1.2
  shot ga_live
  sleep 4
  shot plan_done
  # Enter starts a retrieval with the simulated EV3; Space is STOP.
  # (a click on the image takes the keyboard focus from the Plan path button first)
  xdotool mousemove 700 150 click 1 windowfocus "$WIN" key Return
  sleep 6
  shot retrieval_running
  xdotool key --window "$WIN" space
  sleep 2
  shot retrieval_stopped
  # Calibrate by clicking: the first six keypoints the app asks for, at the demo camera's
  # projections of them (assets/demo_court.json), through where the image is drawn.
  xdotool mousemove 63 86 click 1
  sleep 0.6
  # The image fills the central area's width: from x 348 (the 340-point side panel and its
  # margin) to the map panel (a fifth of the width, 230–380 points), below a 31-point toolbar.
  MAPW=$(python3 -c "print(min(max($W * 0.2, 230), 380))")
  S=$(python3 -c "print(($W - 340 - $MAPW - 16) / 1600)")
  for px in "91.1 229.4" "1039.1 859.5" "1543.4 226.0" "834.6 88.2" "602.1 163.2" "1223.8 350.9"; do
    set -- $px
    X=$(python3 -c "print(round(348 + ($1 + 0.5) * $S))")
    Y=$(python3 -c "print(round(31 + ($2 + 0.5) * $S))")
    xdotool mousemove "$X" "$Y" click 1
    sleep 0.6
  done
  xdotool mousemove $((W / 2)) $((H / 3))
  sleep 1
  shot manual_calibration
  # The shortcuts (F1).
  xdotool key --window "$WIN" F1
  sleep 0.8
  shot shortcuts
  kill "$APP"
  wait "$APP" 2>/dev/null || true
  APP=
done
echo "wrote screenshots/{demo,ga_live,plan_done,retrieval_running,retrieval_stopped,manual_calibration,shortcuts}_{1280x720,1920x1080}.png"

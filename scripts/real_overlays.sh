#!/usr/bin/env bash
# Overlays of every real photo in ../shared/scenes/real (test data, not redistributable: the
# overlays go to out/real/, which git ignores), plus one summary line per image: court found or
# the reason, camera position, lines used, balls and players. A person checks the overlays by eye;
# BENCHMARKS.md lists which ones are right.
set -uo pipefail
cd "$(dirname "$0")/.."
dir=../shared/scenes/real
out=out/real
mkdir -p "$out"
cargo build --release --quiet --bin ballboy || exit 1
for img in "$dir"/*.jpg "$dir"/*.png; do
    name=$(basename "$img")
    case "$name" in *legend*) continue ;; esac
    stem=${name%.*}
    json=$(./target/release/ballboy analyze "$img" --json --overlay "$out/$stem.png" 2>/dev/null)
    python3 - "$stem" <<PY
import json, sys
d = json.loads('''$json''' or '{}')
c = d.get("calibration")
cal = ("camera (%.1f, %.1f, %.1f) m, f %.0f px, %d lines, rms %.2f px" % (*c["position_m"], c["focal_px"], c["lines_used"], c["reprojection_rms_px"])) if c else "no court"
print("%s: %s; %d balls; %d players" % (sys.argv[1][:2], cal, len(d.get("balls", [])), len(d.get("players", []))))
PY
done

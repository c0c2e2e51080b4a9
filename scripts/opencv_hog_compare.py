#!/usr/bin/env python3
"""Dev script (not a test dependency): OpenCV's full-image HOG people detector beside ballboy's
geometry-aware search on the same image.

    python3 -m venv /tmp/cvenv && /tmp/cvenv/bin/pip install "opencv-python-headless<5"   # OpenCV 5 moved HOG out
    cargo build --release --no-default-features
    /tmp/cvenv/bin/python scripts/opencv_hog_compare.py [IMAGE]

Without IMAGE it renders the detection benchmark's scene (seed 308, 2304x1536, with a player).
Prints OpenCV's boxes and median time of detectMultiScale(winStride 8, padding 8, scale 1.05) on
one thread and on two,
then `ballboy analyze`'s players and its timings (calibration included separately).
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time

import cv2

root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
exe = os.path.join(root, "target", "release", "ballboy")
if len(sys.argv) > 1:
    image = sys.argv[1]
else:
    image = os.path.join(tempfile.gettempdir(), "ballboy_hog_compare.png")
    subprocess.run([exe, "render", "--seed", "308", "--width", "2304", "--height", "1536",
                    "--net-and-player", "true", "--out", image], check=True)

img = cv2.imread(image)
hog = cv2.HOGDescriptor()
hog.setSVMDetector(cv2.HOGDescriptor_getDefaultPeopleDetector())
cv2.setNumThreads(1)
times, boxes = [], None
for _ in range(3):
    t = time.perf_counter()
    boxes, weights = hog.detectMultiScale(img, winStride=(8, 8), padding=(8, 8), scale=1.05)
    times.append(time.perf_counter() - t)
opencv_ms = statistics.median(times) * 1e3
print(f"OpenCV {cv2.__version__} detectMultiScale, 1 thread: {opencv_ms:.0f} ms, "
      f"{len(boxes)} boxes {[list(map(int, b)) for b in boxes]}")
cv2.setNumThreads(2)
times2 = []
for _ in range(3):
    t = time.perf_counter()
    hog.detectMultiScale(img, winStride=(8, 8), padding=(8, 8), scale=1.05)
    times2.append(time.perf_counter() - t)
print(f"OpenCV detectMultiScale, 2 threads: {statistics.median(times2) * 1e3:.0f} ms "
      f"(ballboy's whole-image scan: `cargo bench --bench detection -- players_whole`)")

runs = []
for _ in range(3):
    out = subprocess.run([exe, "analyze", image, "--json"], capture_output=True, text=True)
    runs.append(json.loads(out.stdout))
ours_ms = statistics.median(r["timings_ms"]["players"] for r in runs)
print(f"ballboy geometry-aware players: {ours_ms:.0f} ms (calibration "
      f"{statistics.median(r['timings_ms']['calibration'] for r in runs):.0f} ms), "
      f"{[(p['window_px'], p['feet_court_m']) for p in runs[0]['players']]}")
print(f"ratio OpenCV / ballboy: {opencv_ms / ours_ms:.1f}x")

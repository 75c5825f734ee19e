#!/usr/bin/env python3
"""Compare reorient's tactile pose extraction with OpenCV on the same frames, in one run.

Steps:
  1. `cargo run --release --example tactile_frames -- DIR N` writes N synthetic frames
     per peg (6.35 x 76.2 mm and 4 x 40 mm, random poses, rendered by the sensor
     crate's array model, ideal and thresholded at half coverage: the accuracy test's
     renderer) as PBM files, with the
     ground truth, reorient's fused pose of each frame and reorient's in-process time
     per frame (best of 5 passes) in DIR/frames.json.
  2. This script reads the same PBM files with OpenCV and runs the usual OpenCV recipe:
     cv2.moments (principal axis 0.5*atan2(2 mu11, mu20 - mu02), centroid m10/m00,
     m01/m00) and cv2.Canny + cv2.HoughLines at OpenCV's customary 1 px / 1 deg bins
     (the axis is the strongest line's direction).  It times moments + Canny +
     HoughLines per frame (best of 5 passes; Python call overhead included, about a
     microsecond per call).
  3. It prints the axis-angle RMS / worst error and the centroid RMS (in taxels) of each
     side, and the time ratio OpenCV / reorient.

Usage:  python3 scripts/opencv_pose_compare.py [--frames N] [--dir DIR] [--no-build]
Needs:  pip install opencv-python-headless numpy
"""

import argparse
import json
import math
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

PITCH_MM = 1.27


def axis_difference_deg(a, b):
    """a - b for axis angles (mod 180 deg), in [-90, 90)."""
    return (a - b + 90.0) % 180.0 - 90.0


def opencv_moments(contact):
    m = cv2.moments(contact, binaryImage=True)
    if m["m00"] == 0:
        return None, None
    angle = 0.5 * math.degrees(math.atan2(2.0 * m["mu11"], m["mu20"] - m["mu02"]))
    # Pixel (c, r) has its centre at ((c + 0.5) p, (r + 0.5) p) in the pad frame.
    centroid = ((m["m10"] / m["m00"] + 0.5) * PITCH_MM, (m["m01"] / m["m00"] + 0.5) * PITCH_MM)
    return angle, centroid


def opencv_hough(contact):
    edges = cv2.Canny(contact * 255, 50, 150)
    lines = cv2.HoughLines(edges, 1, np.pi / 180, 8)
    if lines is None:
        return None
    theta = float(lines[0][0][1])  # the strongest line's normal angle (image x right, y down)
    return axis_difference_deg(math.degrees(theta) - 90.0, 0.0)


def stats(errors):
    errors = [e for e in errors if e is not None]
    if not errors:
        return float("nan"), float("nan")
    return math.sqrt(sum(e * e for e in errors) / len(errors)), max(abs(e) for e in errors)


def best_time_per_frame(images, passes=5):
    best = float("inf")
    for _ in range(passes):
        start = time.perf_counter()
        for contact in images:
            opencv_moments(contact)
            opencv_hough(contact)
        best = min(best, (time.perf_counter() - start) / len(images))
    return best


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=100, help="frames per peg")
    parser.add_argument("--dir", type=Path, help="frame directory (default: a temporary one)")
    parser.add_argument("--no-build", action="store_true", help="reuse DIR/frames.json")
    args = parser.parse_args()
    root = Path(__file__).resolve().parent.parent
    out = args.dir or Path(tempfile.mkdtemp(prefix="tactile_frames_"))
    if not args.no_build:
        subprocess.run(
            ["cargo", "run", "--quiet", "--release", "--example", "tactile_frames", "--",
             str(out), str(args.frames)],
            cwd=root, check=True,
        )
    doc = json.loads((out / "frames.json").read_text())
    frames = doc["frames"]
    images = []
    for f in frames:
        grey = cv2.imread(str(out / f["file"]), cv2.IMREAD_GRAYSCALE)
        if grey is None or grey.shape != (44, 44):
            sys.exit(f"cannot read {f['file']} as a 44x44 image")
        images.append((grey == 0).astype(np.uint8))  # PBM: a 1 bit (black) is contact

    rows = {}
    for peg in sorted({f["truth"]["peg"] for f in frames}):
        err = {"moments": [], "hough": [], "ours": []}
        cen = {"moments": [], "ours": []}
        for f, contact in zip(frames, images):
            truth = f["truth"]
            if truth["peg"] != peg:
                continue
            tx, ty = truth["centroid_mm"]
            angle, centroid = opencv_moments(contact)
            err["moments"].append(None if angle is None else axis_difference_deg(angle, truth["angle_deg"]))
            if centroid is not None:
                cen["moments"].append(math.hypot(centroid[0] - tx, centroid[1] - ty) / PITCH_MM)
            h = opencv_hough(contact)
            err["hough"].append(None if h is None else axis_difference_deg(h, truth["angle_deg"]))
            ours = f["ours"]
            err["ours"].append(None if ours is None else axis_difference_deg(ours["angle_deg"], truth["angle_deg"]))
            if ours is not None:
                ox, oy = ours["centroid_mm"]
                cen["ours"].append(math.hypot(ox - tx, oy - ty) / PITCH_MM)
        rows[peg] = (err, cen)

    print(f"{len(frames)} frames in {out}")
    print(f"{'peg':<10} {'method':<28} {'RMS (deg)':>9} {'worst':>8} {'centroid RMS (taxel)':>21} {'no answer':>9}")
    for peg, (err, cen) in rows.items():
        for key, label in [("moments", "OpenCV cv2.moments"),
                           ("hough", "OpenCV Canny+HoughLines 1deg"),
                           ("ours", "reorient fused")]:
            rms, worst = stats(err[key])
            c = cen.get(key)
            crms = math.sqrt(sum(x * x for x in c) / len(c)) if c else float("nan")
            missing = sum(e is None for e in err[key])
            ctext = f"{crms:.3f}" if c else "-"
            print(f"{peg:<10} {label:<28} {rms:>9.3f} {worst:>8.3f} {ctext:>21} {missing:>9}")

    cv_time = best_time_per_frame(images)
    ours_time = doc["ours_seconds_per_frame"]
    print(f"time per frame: OpenCV moments+Canny+HoughLines {cv_time * 1e6:.1f} us, "
          f"reorient full fused pose {ours_time * 1e6:.1f} us; "
          f"ratio OpenCV/reorient = {cv_time / ours_time:.2f}")


if __name__ == "__main__":
    main()

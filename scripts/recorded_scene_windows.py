#!/usr/bin/env python3
"""World files of windows of a recording, sampled from a seed: `cavf track scene` per window.

For window k (k = 0 .. count-1), Python's `random.Random(seed * 1_000_003 + k)` draws the window
start T0 uniform in [t_min, t_max - length] and an x position x0 uniform in [x_lo, x_hi]; the
agent crosses the scene's walking direction (+-x in the synthetic corridor of
scripts/synthetic_recording.py) from (x0, y_start) to (x0, y_goal). A window whose start or goal
lies inside a pedestrian at its start is skipped (cavf refuses it) and counted.

    python3 scripts/recorded_scene_windows.py synthetic-obsmat.txt --count 100 -o scenes
    cavf compare scenes/*.json --controllers cavf,cavf-dhdt,modulation,cbf,apf,orca,nominal --out scenes-compare
"""
import argparse
import os
import random
import subprocess


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("recording")
    ap.add_argument("--cavf", default="target/release/cavf")
    ap.add_argument("--format", default="eth-obsmat")
    ap.add_argument("--fps", default="15")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--count", type=int, default=100)
    ap.add_argument("--length", type=float, default=15.0)
    ap.add_argument("--t-range", default="10,110")
    ap.add_argument("--x-range", default="5,15")
    ap.add_argument("--y-start", type=float, default=-1.0)
    ap.add_argument("--y-goal", type=float, default=7.0)
    ap.add_argument("-o", "--out", required=True)
    a = ap.parse_args()
    t_min, t_max = map(float, a.t_range.split(","))
    x_lo, x_hi = map(float, a.x_range.split(","))
    os.makedirs(a.out, exist_ok=True)
    skipped = 0
    for k in range(a.count):
        rng = random.Random(a.seed * 1_000_003 + k)
        t0 = rng.uniform(t_min, t_max - a.length)
        x0 = rng.uniform(x_lo, x_hi)
        out = os.path.join(a.out, "w%05d.json" % k)
        r = subprocess.run(
            [a.cavf, "track", "scene", a.recording, "--format", a.format, "--fps", a.fps,
             "--window", "%r,%r" % (t0, t0 + a.length), "--start", "%r,%r" % (x0, a.y_start),
             "--goal", "%r,%r" % (x0, a.y_goal), "--semi-axes", "0.3,0.2", "-o", out],
            capture_output=True, text=True)
        if r.returncode != 0:
            skipped += 1
    print("%d windows written, %d skipped" % (a.count - skipped, skipped))


if __name__ == "__main__":
    main()

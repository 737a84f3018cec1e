#!/usr/bin/env python3
"""A SYNTHETIC pedestrian recording in the ETH `obsmat.txt` layout (docs/recordings.md).

No dataset ships with cavf and this machine has no network, so the recorded-scene table of
docs/crowds.md runs on this file instead: two opposite streams of pedestrians walking along x
through a 20 m x 6 m corridor, moved by a simple social force model (a relaxation to the
desired velocity plus exponential repulsion between pedestrians, Helbing & Molnar 1995), sampled
every 0.4 s (frame numbers stepping by 6 at 15 frames per second, as ETH's seq_eth), written as
`frame id pos_x pos_z pos_y v_x v_z v_y` with pos_z = 0. Pedestrians enter at one end and
leave at the other, so windows hold pedestrians that appear and disappear.

    python3 scripts/synthetic_recording.py --seed 1 --seconds 120 -o synthetic-obsmat.txt

Everything comes from the seed (Python's `random`), so the same call writes the same file.
"""
import argparse
import math
import random


def simulate(seed, seconds, rate=0.8, dt=0.05, length=20.0, width=6.0):
    rng = random.Random(seed)
    peds = {}  # id -> [x, y, vx, vy, direction, speed]
    next_id = 1
    rows = []
    steps = int(round(seconds / dt))
    for k in range(steps + 1):
        t = k * dt
        # Arrivals: a Poisson stream at each end.
        for direction in (1, -1):
            if rng.random() < rate * dt:
                x = 0.0 if direction == 1 else length
                y = rng.uniform(0.5, width - 0.5)
                speed = rng.gauss(1.3, 0.2)
                peds[next_id] = [x, y, direction * speed, 0.0, direction, speed]
                next_id += 1
        # Output every 0.4 s (frame = 15 t, every 6 frames).
        if k % int(round(0.4 / dt)) == 0:
            frame = int(round(15 * t))
            for i in sorted(peds):
                x, y, vx, vy = peds[i][:4]
                rows.append((frame, i, x, y, vx, vy))
        # Social force step.
        forces = {}
        for i, p in peds.items():
            fx = (p[4] * p[5] - p[2]) / 0.5
            fy = (0.0 - p[3]) / 0.5
            for j, q in peds.items():
                if i == j:
                    continue
                dx, dy = p[0] - q[0], p[1] - q[1]
                d = math.hypot(dx, dy)
                if d < 1e-9 or d > 3.0:
                    continue
                f = 2.0 * math.exp((0.6 - d) / 0.3)
                fx += f * dx / d
                fy += f * dy / d
            # Walls at y = 0 and y = width.
            fy += 2.0 * math.exp((0.3 - p[1]) / 0.2) - 2.0 * math.exp((0.3 - (width - p[1])) / 0.2)
            forces[i] = (fx, fy)
        for i, (fx, fy) in forces.items():
            p = peds[i]
            p[2] += fx * dt
            p[3] += fy * dt
            s = math.hypot(p[2], p[3])
            if s > 1.3 * p[5]:
                p[2] *= 1.3 * p[5] / s
                p[3] *= 1.3 * p[5] / s
            p[0] += p[2] * dt
            p[1] = min(max(p[1] + p[3] * dt, 0.25), width - 0.25)
        for i in [i for i, p in peds.items() if p[0] < -0.01 or p[0] > length + 0.01]:
            del peds[i]
    return rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--seconds", type=float, default=120.0)
    ap.add_argument("-o", "--out", required=True)
    a = ap.parse_args()
    with open(a.out, "w") as f:
        for frame, i, x, y, vx, vy in simulate(a.seed, a.seconds):
            f.write(
                "   %.7e   %.7e   %.7e   %.7e   %.7e   %.7e   %.7e   %.7e\n"
                % (frame, i, x, 0.0, y, vx, 0.0, vy)
            )


if __name__ == "__main__":
    main()

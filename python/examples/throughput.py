"""Environment steps per second of cavf's Gymnasium environments, measured on this machine.

    python python/examples/throughput.py [--world moving_ellipse] [--seconds 3]

Rows: ``CavfEnv`` (one environment, one Python call per step), Gymnasium's ``SyncVectorEnv``
of 16 ``CavfEnv``, and ``CavfVectorEnv`` with N = 1, 16 and 256 (one call into Rust per batch
step, the environments spread over one thread per core), each with the continuous-time
certificate on and off. Actions are drawn uniformly in the box beforehand (the policy costs
nothing); episodes end and reset as they do in training (autoreset for the vector
environments). ``CavfEnv.step``'s overhead over the Rust step is the time of one
``CavfEnv.step`` minus the time per environment of a 256-environment ``CavfVectorEnv`` on one
thread (where the call's cost is shared by 256 steps). Each figure is the median of
``--repeats`` runs of ``--seconds`` each, with the smallest and largest.
"""

import argparse
import statistics
import time

import numpy as np
from gymnasium.vector import SyncVectorEnv

from cavf.gym import CavfEnv, CavfVectorEnv


def timed(step, seconds):
    """Calls ``step()`` (which returns the number of env steps it took) for ``seconds``;
    returns (steps per wall second, steps per CPU second of the process, all its threads)."""
    steps, start, cpu = 0, time.perf_counter(), time.process_time()
    while (elapsed := time.perf_counter() - start) < seconds:
        steps += step()
    return steps / elapsed, steps / (time.process_time() - cpu)


def single_rate(world, certificate, seconds):
    env = CavfEnv(world, certificate=certificate)
    actions = np.random.default_rng(0).uniform(-1, 1, (1000, env.action_space.shape[0]))
    env.reset(seed=0)
    step = env.step

    def thousand():
        for a in actions:
            _, _, term, trunc, _ = step(a)
            if term or trunc:
                env.reset()
        return len(actions)

    return timed(thousand, seconds)


def sync_rate(world, n, certificate, seconds):
    env = SyncVectorEnv([lambda: CavfEnv(world, certificate=certificate) for _ in range(n)])
    actions = np.random.default_rng(0).uniform(-1, 1, (100,) + env.action_space.shape)
    env.reset(seed=0)

    def hundred():
        for a in actions:
            env.step(a)
        return len(actions) * n

    return timed(hundred, seconds)


def vector_rate(world, n, certificate, seconds, threads=0):
    env = CavfVectorEnv(n, world, certificate=certificate, threads=threads)
    actions = np.random.default_rng(0).uniform(-1, 1, (100,) + env.action_space.shape)
    env.reset(seed=0)

    def hundred():
        for a in actions:
            env.step(a)
        return len(actions) * n

    return timed(hundred, seconds)


def measure(f, repeats):
    """(median, min, max) of the wall rate, and the median CPU rate."""
    runs = [f() for _ in range(repeats)]
    xs = [w for w, _ in runs]
    return statistics.median(xs), min(xs), max(xs), statistics.median(c for _, c in runs)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--world", default="moving_ellipse")
    ap.add_argument("--seconds", type=float, default=2.0)
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args()
    w, s, r = args.world, args.seconds, args.repeats
    rows = []
    for cert in (True, False):
        rows.append(("CavfEnv", 1, cert, measure(lambda: single_rate(w, cert, s), r)))
        rows.append(("SyncVectorEnv(CavfEnv)", 16, cert, measure(lambda: sync_rate(w, 16, cert, s), r)))
        for n in (1, 16, 256):
            rows.append(("CavfVectorEnv", n, cert, measure(lambda: vector_rate(w, n, cert, s), r)))
    print(f"world {w}; env steps/s, median [min, max] of {r} runs of {s} s; per CPU second")
    print("| environment | N | certificate | steps/s (wall) | steps per CPU s |")
    print("|---|---:|---|---:|---:|")
    for name, n, cert, (med, lo, hi, cpu) in rows:
        on = "on" if cert else "off"
        print(f"| {name} | {n} | {on} | {med:,.0f} [{lo:,.0f}, {hi:,.0f}] | {cpu:,.0f} |")
    # CPU time per step (one thread each): the load of other processes is left out.
    single = measure(lambda: single_rate(w, True, s), r)[3]
    batch = measure(lambda: vector_rate(w, 256, True, s, threads=1), r)[3]
    print(
        f"CavfEnv.step {1e6 / single:.2f} µs CPU; Rust step (N = 256, one thread) "
        f"{1e6 / batch:.2f} µs CPU; overhead {1e6 / single - 1e6 / batch:.2f} µs"
    )


if __name__ == "__main__":
    main()

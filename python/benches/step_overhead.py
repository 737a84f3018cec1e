"""The overhead of `CavfEnv.step` over the Rust step it calls (target ≤ 3 µs).

The same episode is run twice, many times over: through Python, one `CavfEnv.step` per step
(and `_core.step`, the native method alone, without the Python wrapper), and in Rust alone,
by `EnvCore.replay`, which resets and applies the episode's inputs in one call (the same
`Env` steps, observation included, no Python per step). The episode is the world's own
controller's run (its inputs, as actions in [-1, 1]), so it is a realistic one: the agent
moves among the obstacles to the goal, and every step is certified. The overhead per step is
the difference of the two times, divided by the number of steps; each figure is the median
of the repeats, with the interquartile range. Times are the calling thread's CPU time
(`--wall` for wall time), which leaves out the waits of a loaded machine.

    python python/benches/step_overhead.py [--world moving_ellipse] [--repeats 31]
"""

import argparse
import statistics
import time

import numpy as np

import cavf
from cavf.gym import CavfEnv


def quartiles(xs):
    q = statistics.quantiles(xs, n=4)
    return statistics.median(xs), q[0], q[2]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--world", default="moving_ellipse")
    ap.add_argument("--repeats", type=int, default=31)
    ap.add_argument("--certificate", type=int, default=1)
    ap.add_argument("--wall", action="store_true", help="wall time instead of the thread's CPU time")
    args = ap.parse_args()
    # The thread's CPU time by default: on a loaded machine, the time the process waits for a
    # core is left out (everything here runs on the calling thread).
    clock = time.perf_counter if args.wall else time.thread_time
    w = cavf.World.builtin(args.world)
    u = cavf.run(w).control
    # A power of two as the action bound keeps a = u / bound and a · bound exact: the steps
    # through Python apply the replayed inputs.
    bound = 2.0 ** np.ceil(np.log2(np.abs(u).max()))
    env = CavfEnv(w, certificate=bool(args.certificate), action_bound=bound)
    # The last input is the controller's at the final sample, never applied.
    actions = [np.ascontiguousarray(row / bound) for row in u[:-1]]
    n = len(actions)

    def through_python(step):
        env.reset(seed=0)
        t0 = clock()
        for a in actions:
            step(a)
        dt = clock() - t0
        assert env._core.ended, "the episode through Python ended elsewhere"
        return dt

    def in_rust():
        inputs = np.array([a * bound for a in actions])
        t0 = clock()
        env._core.replay(0, inputs)
        return clock() - t0

    def reset_only():
        t0 = clock()
        env._core.reset(None)
        return clock() - t0

    rows = {"CavfEnv.step": [], "EnvCore.step (native method)": [], "Rust (replay)": [], "reset": []}
    for _ in range(args.repeats):
        rows["CavfEnv.step"].append(through_python(env.step))
        rows["EnvCore.step (native method)"].append(through_python(env._core.step))
        rows["Rust (replay)"].append(in_rust())
        rows["reset"].append(reset_only())
    # The replay includes one reset, the Python loops do not: take it out.
    reset = statistics.median(rows["reset"])
    rust = [r - reset for r in rows["Rust (replay)"]]
    print(f"{args.world}: {n} steps per episode, certificate {'on' if args.certificate else 'off'}, "
          f"{args.repeats} repeats, {'wall' if args.wall else 'thread CPU'} time "
          "(median [q1, q3], µs per step)")
    for name in ("CavfEnv.step", "EnvCore.step (native method)"):
        m, a, b = quartiles([x / n * 1e6 for x in rows[name]])
        print(f"  {name:<30} {m:7.2f} [{a:.2f}, {b:.2f}]")
    m, a, b = quartiles([x / n * 1e6 for x in rust])
    print(f"  {'Rust step alone':<30} {m:7.2f} [{a:.2f}, {b:.2f}]")
    for name in ("CavfEnv.step", "EnvCore.step (native method)"):
        over = [(x - r) / n * 1e6 for x, r in zip(rows[name], rust)]
        m, a, b = quartiles(over)
        print(f"  overhead of {name:<18} {m:7.2f} [{a:.2f}, {b:.2f}]")


if __name__ == "__main__":
    main()

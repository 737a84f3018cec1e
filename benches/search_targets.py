#!/usr/bin/env python3
"""Reproduces the measurements of docs/search.md and docs/estimators.md with the release binary.

Every number in those tables comes from one of these commands; each prints a Markdown table
and writes its raw results to OUT/<target>.json. Runs under `nice -n 5`; the budgets are the
arguments, so a loaded machine can run a smaller version (the tables say which was run).

    python3 benches/search_targets.py vs-random   [--seeds 20] [--budget 2000] [--family L] [--methods M,...]
    python3 benches/search_targets.py below-mc    [--random 10000] [--budget 2000] [--seeds 5] [--chunk 0]
    python3 benches/search_targets.py estimators  [--mc 10000] [--seeds 20] [--estimators mc,subset,ce-is]
                                                  [--family LABEL]   (processes may share --out)
    python3 benches/search_targets.py rare        [--budget 50000] [--estimators subset,ce-is] [--family LABEL] [--seed S]
    python3 benches/search_targets.py shrink      [--count 10000] [--sample 0] [--limit 0]
    python3 benches/search_targets.py psytaliro   [--budget 200] [--seeds 5] [--family L]   (needs the venv)

Each run appends its records to OUT/<target>.partial.jsonl as they are measured; vs-random and
shrink stopped with SIGINT print the table of what finished.

The binary is target/release/cavf (override with CAVF=...); OUT is /tmp/cavf-search-targets
(override with --out).
"""

from __future__ import annotations

import argparse
import json
import math
import os
import shutil
import statistics
import subprocess
import sys
import time
import zlib
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
CAVF = os.environ.get("CAVF", str(ROOT / "target" / "release" / "cavf"))

# The families of the targets: (label, spec argument list). None: the built-in spec.
DEFAULT_2D = ("default 2D", [])
FAST_SPIN = ("fast spin 2D", [str(ROOT / "specs" / "fast_spin_2d.json")])
KEYFRAMED = ("keyframed 2D", [str(ROOT / "specs" / "waypoints_2d.json")])
DHDT_2D = ("∂h/∂t 2D", [str(ROOT / "specs" / "dhdt_2d.json")])
DEFAULT_3D = ("default 3D", ["--dimension", "3"])
KEYFRAMED_DHDT = ("keyframed ∂h/∂t 2D", [str(ROOT / "specs" / "waypoints_dhdt_2d.json")])


def run(args: list[str], check: bool = True) -> subprocess.CompletedProcess:
    """Runs cavf niced; returns the completed process."""
    p = subprocess.run(["nice", "-n", "5", CAVF, *args], capture_output=True, text=True)
    if check and p.returncode != 0:
        sys.exit(f"cavf {' '.join(args)}: exit {p.returncode}\n{p.stderr}")
    return p


def quartiles(xs: list[float]) -> str:
    """q25 / median / q75 of the found values, or —."""
    if not xs:
        return "—"
    if len(xs) == 1:
        return f"{xs[0]:g}"
    q = statistics.quantiles(sorted(xs), n=4, method="inclusive")
    return f"{q[0]:g} / {q[1]:g} / {q[2]:g}"


def falsify(spec: list[str], method: str, budget: int, seed: int, out: Path, until: str = "first") -> dict:
    """One `cavf falsify` run; returns the method's record of falsify.json (evaluations dropped)."""
    d = out / f"falsify-{method}-{seed}"
    run(["falsify", *spec, "--controller", "cavf", "--method", method, "--budget", str(budget),
         "--seed", str(seed), "--until", until, "--out", str(d)])
    rec = json.loads((d / "falsify.json").read_text())
    m = rec["methods"][0]
    m.pop("evaluations", None)
    m["dimension"] = rec["dimension"]
    shutil.rmtree(d)
    return m


def vs_random(a: argparse.Namespace) -> None:
    rows, raw = [], {}
    for label, spec in [DEFAULT_2D, FAST_SPIN, KEYFRAMED]:
        if not wanted(a, label):
            continue
        for method in a.methods.split(","):
            recs = []
            try:
                for s in range(a.seeds):
                    recs.append(falsify(spec, method, a.budget, s, a.out))
                    partial(a, "vs-random", {"family": label, "method": method, "seed": s, **recs[-1]})
            except KeyboardInterrupt:
                print(f"# stopped: {label} {method} after {len(recs)} seeds", flush=True)
            if not recs:
                continue
            found = [r["simulations_to_first_falsification"] for r in recs
                     if r["simulations_to_first_falsification"] is not None]
            raw[f"{label}/{method}"] = recs
            rows.append(f"| {label} (d = {recs[0]['dimension']}) | {method} | {len(found)} of {len(recs)} "
                        f"| {quartiles(found)} |")
            print(rows[-1], flush=True)
    table = ("| family | method | found | sims to first contact: q25 / median / q75 (found runs) |\n"
             "|---|---|---|---|\n" + "\n".join(rows))
    finish(a, "vs-random", table, raw)


def below_mc(a: argparse.Namespace) -> None:
    rows, raw = [], {}
    for label, spec in [DHDT_2D, DEFAULT_3D, KEYFRAMED_DHDT]:
        if a.family and a.family not in label:
            continue
        # The N random points in runs of `--chunk` points (seeds 10000, 10001, ...), each recorded
        # as it ends, interleaved with the optimizer runs, so a stopped run still has both.
        chunk = a.chunk or a.random
        seeds = list(range(10_000, 10_000 + math.ceil(a.random / chunk)))
        chunks, opt = [], {"cmaes": [], "ce": []}
        try:
            for i in range(max(len(seeds), a.seeds)):
                if i < len(seeds):
                    n = min(chunk, a.random - i * chunk)
                    chunks.append(falsify(spec, "random", n, seeds[i], a.out, until="budget"))
                    partial(a, "below-mc", {"family": label, "method": "random", "seed": seeds[i], **chunks[-1]})
                for m in opt if i < a.seeds else []:
                    opt[m].append(falsify(spec, m, a.budget, i, a.out))
                    partial(a, "below-mc", {"family": label, "method": m, "seed": i, **opt[m][-1]})
        except KeyboardInterrupt:
            print(f"# stopped: {label} after {len(chunks)} random runs", flush=True)
        lowest = min(chunks, key=lambda r: r["best_robustness"])
        rnd = {**lowest, "simulations": sum(r["simulations"] for r in chunks)}
        opt = {m: recs for m, recs in opt.items() if recs}
        raw[label] = {"random": rnd, **opt}
        for m, recs in opt.items():
            found = sum(r["simulations_to_first_falsification"] is not None for r in recs)
            best = [r["best_robustness"] for r in recs]
            below = sum(b < rnd["best_robustness"] for b in best)
            rows.append(f"| {label} | {rnd['simulations']} random worlds: {rnd['best_robustness']:.4g} m "
                        f"({rnd['best_verdict']}) | {m} | {found} of {len(recs)} | "
                        f"{statistics.median(best):.4g} m (min {min(best):.4g}) | {below} of {len(recs)} |")
            print(rows[-1], flush=True)
    table = ("| family | lowest robustness of N uniform random worlds | method (budget "
             f"{a.budget}) | certified contact | best robustness: median (min) | below the random minimum |\n"
             "|---|---|---|---|---|---|\n" + "\n".join(rows))
    finish(a, "below-mc", table, raw)


def estimate(spec: list[str], estimator: str, budget: int, seed: int, out: Path, keep_levels: bool = False) -> dict:
    # The family is part of the directory, so that processes running other families may share --out.
    d = out / f"estimate-{zlib.crc32(' '.join(spec).encode()):08x}-{estimator}-{seed}"
    t = time.time()
    run(["campaign", *spec, "--controller", "cavf", "--estimator", estimator, "--budget", str(budget),
         "--seed", str(seed), "--out", str(d)])
    rec = json.loads((d / "estimate.json").read_text())
    rec["wall_s"] = time.time() - t
    if not keep_levels:
        rec.get("joint", {}).pop("levels", None)
        rec.get("joint", {}).pop("stages", None)
    shutil.rmtree(d)
    return rec


def pct(x: float | None) -> str:
    return "—" if x is None else f"{100 * x:.3g} %"


def cached_mc(label: str, spec: list[str], a: argparse.Namespace, run_it: bool) -> dict:
    """MC's record of a family: read from OUT/mc-<label>.json, or run and written there (when
    `run_it`), or waited for (another process runs it)."""
    path = a.out / f"mc-{label.replace(' ', '_')}.json"
    if run_it and not path.exists():
        path.write_text(json.dumps(estimate(spec, "mc", a.mc, 0, a.out)))
    while not path.exists():
        time.sleep(10)
    return json.loads(path.read_text())


def estimators(a: argparse.Namespace) -> None:
    rows, raw = [], {}
    which = a.estimators.split(",") if a.estimators != "subset,ce-is" else ["mc", "subset", "ce-is"]
    for label, spec in [DEFAULT_2D, KEYFRAMED]:
        if a.family and a.family not in label:
            continue
        recs_of = {}
        for est in [e for e in which if e != "mc"]:
            recs = []
            for s in range(a.seeds):
                recs.append(estimate(spec, est, a.mc // 5, s, a.out))
                print(f"# {label} {est} seed {s}: {json.dumps(recs[-1]['rate'])} simulations "
                      f"{recs[-1]['simulations']}", flush=True)
            recs_of[est] = recs
        mc = cached_mc(label, spec, a, "mc" in which)
        lo, hi = mc["rate"]["low"], mc["rate"]["high"]
        raw[label] = {"mc": mc, **recs_of}
        rows.append(f"| {label} | mc | {mc['simulations']} | {pct(mc['rate']['estimate'])} "
                    f"[{pct(lo)}, {pct(hi)}] | — | — |")
        for est, recs in recs_of.items():
            vals = [r["rate"]["estimate"] for r in recs if r["rate"]["estimate"] is not None]
            inside = sum(r["rate"]["estimate"] is not None and lo <= r["rate"]["estimate"] <= hi for r in recs)
            mc_p = mc["rate"]["estimate"]
            covers = sum(r["rate"]["low"] <= mc_p <= (r["rate"]["high"] if r["rate"]["high"] is not None else 1.0)
                         for r in recs)
            sims = statistics.median(r["simulations"] for r in recs)
            med = statistics.median(vals) if vals else None
            degenerate = sum(bool(r["joint"].get("degenerate")) for r in recs)
            kinds = sorted({r["rate"]["interval_kind"].split(",")[0] for r in recs})
            rows.append(f"| {label} | {est} | {sims:g} (median) | median {pct(med)} ({len(vals)} of {len(recs)} "
                        f"with an estimate; {degenerate} degenerate; {' / '.join(kinds)}) | {inside} of {len(recs)} "
                        f"| {covers} of {len(recs)} |")
        print("\n".join(rows[-1 - len(recs_of):]), flush=True)
    table = ("| family | estimator | simulations | rate | estimate inside MC's interval | interval holds MC's estimate |\n"
             "|---|---|---|---|---|---|\n" + "\n".join(rows))
    finish(a, "estimators-" + "-".join(which) + ("-" + a.family.replace(" ", "_") if a.family else ""), table, raw)


def rare(a: argparse.Namespace) -> None:
    rows, raw = [], {}
    for label, spec in [DHDT_2D, DEFAULT_3D]:
        if a.family and a.family not in label:
            continue
        for est in a.estimators.split(","):
            r = estimate(spec, est, a.budget, a.seed, a.out, keep_levels=True)
            raw[f"{label}/{est}"] = r
            j = r["joint"]
            e, lo, hi = r["rate"]["estimate"], r["rate"]["low"], r["rate"]["high"]
            cov = j.get("coefficient_of_variation")
            diag = (f"c.o.v. {cov:.2f}" if cov is not None else "no c.o.v.")
            if j.get("levels"):
                diag += "; levels: " + ", ".join(f"b={lv['threshold']:.3g} p={lv['conditional_probability']:.3g} "
                                                  f"γ={lv['gamma']:.1f} acc={lv['acceptance'] or 0:.3g}"
                                                  for lv in j["levels"])
            if j.get("effective_sample_size") is not None or j.get("degenerate") is not None:
                diag += f"; ESS {j.get('effective_sample_size') or 0:.1f}, degenerate {j.get('degenerate')}"
            rows.append(f"| {label} | {est} | {r['simulations']} | {pct(e)} | [{pct(lo)}, {pct(hi)}] | "
                        f"{r['rate']['interval_kind'].split(',')[0]} | {r['outcomes']['contacts']} contacts, "
                        f"{r['outcomes']['undecided']} undecided | {diag} | {r['wall_s']:.0f} s |")
            print(rows[-1], flush=True)
    table = ("| family | estimator | simulations | estimate | interval | kind | outcomes | diagnostics | wall (loaded) |\n"
             "|---|---|---|---|---|---|---|---|---|\n" + "\n".join(rows))
    finish(a, "rare" + ("-" + a.family.replace(" ", "_") if a.family else ""), table, raw)


def shrink(a: argparse.Namespace) -> None:
    camp = a.out / "campaign-2d"
    if not (camp / "failures").is_dir():
        run(["campaign", "--controller", "cavf", "--count", str(a.count), "--out", str(camp)], check=False)
    files = sorted((camp / "failures").glob("*.json"), key=lambda p: int(p.stem))
    if a.sample:
        step = max(1, len(files) // a.sample)
        files = files[::step][: a.sample]
    if a.limit:
        files = files[: a.limit]
    kept, times, raw, skipped = [], [], [], 0
    try:
        shrink_all(a, files, kept, times, raw)
    except KeyboardInterrupt:
        print(f"# stopped after {len(raw)} of {len(files)} worlds (seed order)", flush=True)
        files = files[: len(raw)]
    skipped = sum("exit" in r for r in raw)
    before = [r["obstacles_before"] for r in raw if "obstacles_before" in r]
    table = ("| worlds shrunk | obstacles before: median (max) | kept: median (max) | start moved | "
             "median time to shrink (loaded machine) | not shrunk |\n|---|---|---|---|---|---|\n"
             f"| {len(kept)} of {len(files)} failing | {statistics.median(before):g} ({max(before)}) | "
             f"{statistics.median(kept):g} ({max(kept)}) | "
             f"{sum(r.get('start_time', 0) > 0 for r in raw)} | {statistics.median(times):.2f} s | {skipped} |")
    finish(a, "shrink", table, raw)


def shrink_all(a: argparse.Namespace, files: list, kept: list, times: list, raw: list) -> None:
    """Shrinks `files` in order, appending to the lists as each finishes."""
    for f in files:
        d = a.out / "shrink-one"
        t = time.time()
        p = run(["shrink", str(f), "--controller", "cavf", "--out", str(d)], check=False)
        dt = time.time() - t
        if p.returncode != 0:
            raw.append({"world": f.name, "exit": p.returncode, "stderr": p.stderr[-300:]})
            partial(a, "shrink", raw[-1])
            continue
        s = json.loads((d / "shrink.json").read_text())
        s["world"], s["wall_s"] = f.name, dt
        raw.append(s)
        kept.append(s["obstacles_after"])
        times.append(dt)
        partial(a, "shrink", s)
        shutil.rmtree(d)


def psytaliro(a: argparse.Namespace) -> None:
    rows, raw = [], []
    script = ROOT / "python" / "examples" / "psytaliro_falsify.py"
    for label, spec in [DEFAULT_2D, KEYFRAMED]:
        if not wanted(a, label):
            continue
        per: dict[str, list] = {}
        for s in range(1, a.seeds + 1):  # PSY-TaLiRo's seeds start at 1
            args = [sys.executable, str(script), *spec[:1], "--budget", str(a.budget), "--seed", str(s)]
            for opt in ["dual-annealing", "uniform"]:
                # cavf falsify's three methods run once per seed, beside dual annealing.
                only = ["--psytaliro-only"] if opt != "dual-annealing" else []
                p = subprocess.run(["nice", "-n", "5", *args, "--optimizer", opt, *only],
                                   capture_output=True, text=True)
                if p.returncode != 0:
                    sys.exit(p.stderr)
                rec = json.loads(p.stdout)
                raw.append({"family": label, "seed": s, "optimizer": opt, **rec})
                partial(a, "psytaliro", raw[-1])
                for r in rec["rows"]:
                    if r["method"].startswith("cavf") and opt != "dual-annealing":
                        continue
                    per.setdefault(r["method"], []).append(r)
        for method, rs in per.items():
            found = [r["simulations_to_first_contact"] for r in rs if r["simulations_to_first_contact"] is not None]
            best = [r["best_robustness"] for r in rs]
            rows.append(f"| {label} | {method} | {len(found)} of {len(rs)} | {quartiles(found)} | "
                        f"{statistics.median(best):.4g} m (min {min(best):.4g}) |")
            print(rows[-1], flush=True)
    table = (f"| family | tool and method (budget {a.budget}) | certified contact | sims to first contact: "
             "q25 / median / q75 | best robustness: median (min) |\n|---|---|---|---|---|\n" + "\n".join(rows))
    finish(a, "psytaliro", table, raw)


def partial(a: argparse.Namespace, name: str, rec) -> None:
    """Appends one record to OUT/<name>.partial.jsonl as it is measured, so a run stopped
    before its end still leaves its results."""
    with open(a.out / f"{name}.partial.jsonl", "a") as f:
        f.write(json.dumps(rec) + "\n")


def wanted(a: argparse.Namespace, label: str) -> bool:
    return not a.family or a.family in label


def finish(a: argparse.Namespace, name: str, table: str, raw) -> None:
    (a.out / f"{name}.json").write_text(json.dumps(raw, indent=1))
    (a.out / f"{name}.md").write_text(table + "\n")
    print(table)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("target", choices=["vs-random", "below-mc", "estimators", "rare", "shrink", "psytaliro"])
    ap.add_argument("--out", type=Path, default=Path("/tmp/cavf-search-targets"))
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--budget", type=int, default=None)
    ap.add_argument("--random", type=int, default=10_000)
    ap.add_argument("--chunk", type=int, default=0, help="below-mc: the random points in runs of this many (0: one run)")
    ap.add_argument("--mc", type=int, default=10_000)
    ap.add_argument("--count", type=int, default=10_000)
    ap.add_argument("--seed", type=int, default=0, help="rare: the estimator seed")
    ap.add_argument("--family", default="", help="below-mc, estimators, rare: only the families whose label contains this")
    ap.add_argument("--estimators", default="subset,ce-is", help="rare: the estimators, comma-separated")
    ap.add_argument("--sample", type=int, default=0, help="shrink: this many failing worlds (0: all)")
    ap.add_argument("--limit", type=int, default=0, help="shrink: only the first this many failing worlds in seed order")
    ap.add_argument("--methods", default="cmaes,ce,random", help="vs-random: the methods, comma-separated")
    a = ap.parse_args()
    a.out.mkdir(parents=True, exist_ok=True)
    defaults = {"vs-random": 2000, "below-mc": 2000, "rare": 50_000, "psytaliro": 200}
    a.budget = a.budget or defaults.get(a.target, 0)
    {"vs-random": vs_random, "below-mc": below_mc, "estimators": estimators, "rare": rare,
     "shrink": shrink, "psytaliro": psytaliro}[a.target](a)


if __name__ == "__main__":
    main()

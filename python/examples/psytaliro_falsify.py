"""Falsify the CAVF with PSY-TaLiRo's optimizers on cavf's search space, beside ``cavf falsify``.

PSY-TaLiRo (``pip install psy-taliro``) searches static inputs in boxes with an optimizer on a
cost. Here the inputs are the coordinates of ``z ∈ [0, 1]^d`` of a campaign spec
(``cavf.Spec``) and the cost is cavf's robustness signal (``Spec.robustness``): negative
exactly when the certificate proves a contact, so ``min_cost=0`` stops a search at its first
certified contact. Both tools get the same spec, controller and budget; the script prints, for
each, the simulations to the first certified contact and the best robustness.

    python python/examples/psytaliro_falsify.py --budget 200 --seed 1
    python python/examples/psytaliro_falsify.py specs/waypoints_2d.json --optimizer uniform
"""

from __future__ import annotations

import argparse
import json

import staliro
from staliro.optimizers import DualAnnealing, UniformRandom

import cavf


def psytaliro(spec: cavf.Spec, controller: str, optimizer: str, budget: int, seed: int) -> dict:
    """Runs one PSY-TaLiRo search; returns its evaluations' summary."""
    names = [f"z{i}" for i in range(spec.dimension)]
    options = staliro.TestOptions(
        runs=1,
        iterations=budget,
        seed=seed,
        static_inputs={n: (0.0, 1.0) for n in names},
    )

    @staliro.costfunc
    def cost(inputs: staliro.Inputs) -> staliro.Result:
        # Optimizers may step a hair outside the box; the space takes [0, 1] only.
        z = [min(1.0, max(0.0, inputs.static[n])) for n in names]
        r = spec.robustness(z, controller=controller)
        return staliro.Result(r.robustness, r.outcome)

    opt = DualAnnealing(min_cost=0.0) if optimizer == "dual-annealing" else UniformRandom(min_cost=0.0)
    (run,) = staliro.staliro(cost, opt, options)
    return summarize([(e.cost, e.extra) for e in run.evaluations], f"psy-taliro {optimizer}")


def summarize(evaluations: list, method: str) -> dict:
    """Simulations to the first certified contact and the best robustness of a search
    (infeasible points are not simulations)."""
    simulations = 0
    first = None
    for cost, outcome in evaluations:
        if outcome != "infeasible":
            simulations += 1
        if outcome == "contact" and first is None:
            first = simulations
    return {
        "method": method,
        "evaluations": len(evaluations),
        "simulations": simulations,
        "simulations_to_first_contact": first,
        "best_robustness": min(c for c, _ in evaluations) if evaluations else None,
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("spec", nargs="?", help="a campaign spec (default: the built-in 2D spec)")
    ap.add_argument("--controller", default="cavf")
    ap.add_argument("--budget", type=int, default=200)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--optimizer", choices=["dual-annealing", "uniform"], default="dual-annealing")
    ap.add_argument("--psytaliro-only", action="store_true", help="skip cavf falsify's run")
    args = ap.parse_args()
    spec = cavf.Spec(args.spec)
    rows = [psytaliro(spec, args.controller, args.optimizer, args.budget, args.seed)]
    if not args.psytaliro_only:
        result = cavf.falsify(spec, controller=args.controller, budget=args.budget, seed=args.seed)
        for run in result["runs"]:
            rows.append(
                summarize(
                    [(e["robustness"], e["verdict"]) for e in run["evaluations"]],
                    f"cavf falsify {run['method']}",
                )
            )
    print(json.dumps({"spec": repr(spec), "budget": args.budget, "seed": args.seed, "rows": rows}, indent=2))


if __name__ == "__main__":
    main()

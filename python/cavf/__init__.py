"""cavf from Python: the same worlds, physics (Rapier) and continuous-time oracle as the Rust
crate and its CLI, with your own controller, NumPy results and a Gymnasium environment.

- :class:`World` — ``World.load(path)``, ``World.builtin(name)``, ``World.from_dict(d)``,
  ``.to_dict()``; :func:`worlds` lists the built-in worlds; bad worlds raise
  :class:`WorldError` (``.file``, ``.path``: the JSON path, as the CLI prints it).
- :func:`run` — one world with a built-in controller (``"cavf"``, ``"nominal"``,
  ``"modulation"``, ``"cbf"``, ``"apf"``, ``"orca"``) or a Python callable
  ``u = f(t, position, velocity, obstacles)``; returns a :class:`Result`.
- :func:`campaign` — many generated worlds; a Python controller runs in worker processes.
  :func:`default_spec` is the default campaign spec (what ``cavf campaign --print-spec``
  prints); a bad spec raises :class:`SpecError` (``.file``, ``.path``).
- :class:`Spec` — a campaign spec's search space: ``.dimension``, ``.world(z)`` for
  ``z ∈ [0, 1]^d``, ``.robustness(z, controller=...)``; :func:`robustness` judges one world by
  its certified minimum clearance; :func:`falsify` runs ``cavf falsify``'s optimizers. These
  let any search tool (e.g. PSY-TaLiRo) drive cavf (docs/search.md).
- :func:`evaluate` — a controller at given states: its input, saturation, diagnostics and
  velocity field (what ``cavf field --csv`` writes), vectorised over (N, D) arrays.
- :mod:`cavf.gym` — :class:`cavf.gym.CavfEnv`, a Gymnasium environment (``pip install
  ./python[gym]``).
"""

from __future__ import annotations

import json
import multiprocessing
import os
from dataclasses import dataclass, field
from typing import Any, Callable, NamedTuple, Optional, Sequence, Union

import numpy as np

from . import _cavf
from ._cavf import (
    NativeController,
    Obstacles,
    Space,
    SpecError,
    World,
    WorldError,
    native_controller,
    worlds,
)

from ._evaluate import Evaluation, evaluate

#: The version of the package (and of the Rust crate it binds).
__version__: str = _cavf.__version__

__all__ = [
    "World",
    "WorldError",
    "SpecError",
    "Obstacles",
    "NativeController",
    "Result",
    "CampaignResult",
    "worlds",
    "run",
    "campaign",
    "default_spec",
    "native_controller",
    "Spec",
    "Space",
    "InfeasiblePointError",
    "Robustness",
    "robustness",
    "falsify",
    "evaluate",
    "Evaluation",
    "CONTROLLERS",
    "BACKENDS",
]

#: The built-in controllers, by name, in the order of the registry
#: (``src/controllers/params.rs``).
CONTROLLERS: tuple = tuple(_cavf.CONTROLLERS)
#: The backends, as the CLI's ``--backend`` names them: Rapier (the physics engine), a plain RK4
#: integration of the closed loop (``ode``) and explicit Euler, the authors' integrator
#: (``euler``).
BACKENDS: tuple = tuple(_cavf.BACKENDS)

Controller = Callable[[float, np.ndarray, np.ndarray, Obstacles], Sequence[float]]


def _world(world: Union[World, str, os.PathLike]) -> World:
    """A World from a World, a built-in name, or a path (a built-in name wins when no file of
    that name exists, as on the command line)."""
    if isinstance(world, World):
        return world
    if isinstance(world, (str, os.PathLike)):
        if not os.path.exists(world) and str(world) in worlds():
            return World.builtin(str(world))
        return World.load(world)
    raise TypeError(f"world must be a cavf.World, a built-in name or a path, not {type(world).__name__}")


@dataclass(frozen=True)
class Result:
    """The outcome of one run.

    ``t`` (N,), ``position``/``velocity``/``control`` (N, D) and ``clearance`` (N,) are the
    rows of ``trajectory.csv`` (t = 0 included; ``control`` is the input applied from ``t``;
    ``clearance`` the oracle's smallest signed distance to any obstacle or wall).
    ``report`` is ``report.json`` as a dict, ``verdict`` is ``"pass"`` or ``"fail"``.
    """

    t: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    control: np.ndarray
    clearance: np.ndarray
    report: dict
    diagnostics: dict = field(default_factory=dict)
    control_effort: float = 0.0
    obstacles: list = field(default_factory=list)
    timing: dict = field(default_factory=dict)
    _files: Any = field(default=None, repr=False, compare=False)

    def write(self, dir: Union[str, os.PathLike]) -> None:
        """Writes the run's files into ``dir``, exactly as ``cavf run --out DIR`` does:
        ``world.json``, ``trajectory.csv``, ``obstacles.csv``, ``diagnostics.csv``,
        ``report.json``, the figures and ``replay.html`` (a Python controller has no velocity
        field: ``field.svg`` and the replay's field overlay are left out)."""
        if self._files is None:
            raise RuntimeError("this Result holds no run to write (unpickled, or built by hand)")
        self._files.write(os.fspath(dir))

    def __getstate__(self) -> dict:
        # The run kept for write() stays in this process.
        return {k: v for k, v in self.__dict__.items() if k != "_files"}

    def __setstate__(self, state: dict) -> None:
        for k, v in state.items():
            object.__setattr__(self, k, v)
        object.__setattr__(self, "_files", None)

    @property
    def verdict(self) -> str:
        """``"pass"`` or ``"fail"`` (the reasons are in ``report["failures"]``)."""
        return self.report["verdict"]

    @property
    def passed(self) -> bool:
        """Whether the verdict is a pass."""
        return self.verdict == "pass"

    @property
    def dimension(self) -> int:
        """2 or 3."""
        return int(self.position.shape[1])

    def columns(self) -> dict:
        """The trajectory as columns named as in ``trajectory.csv`` (``t, px, py, vx, vy, ux,
        uy, clearance`` in 2D), then the controller's diagnostics."""
        axes = "xyz"[: self.dimension]
        cols: dict = {"t": self.t}
        for prefix, a in (("p", self.position), ("v", self.velocity), ("u", self.control)):
            for j, ax in enumerate(axes):
                cols[prefix + ax] = a[:, j]
        cols["clearance"] = self.clearance
        cols.update(self.diagnostics)
        return cols

    def to_pandas(self):
        """The trajectory as a ``pandas.DataFrame`` (pandas is optional: ``pip install
        pandas``)."""
        try:
            import pandas as pd
        except ImportError as e:  # pragma: no cover - depends on the environment
            raise ImportError("Result.to_pandas() needs pandas: pip install pandas") from e
        return pd.DataFrame(self.columns())

    def __repr__(self) -> str:
        r = self.report
        return (
            f"Result(world={r['world']!r}, backend={r['backend']!r}, verdict={r['verdict']!r}, "
            f"steps={r['steps']}, time_to_goal={r['time_to_goal']}, min_clearance={r['min_clearance']})"
        )


def _result(d: dict) -> Result:
    return Result(
        t=d["t"],
        position=d["position"],
        velocity=d["velocity"],
        control=d["control"],
        clearance=d["clearance"],
        report=json.loads(d["report"]),
        diagnostics=d["diagnostics"],
        control_effort=d["control_effort"],
        obstacles=d["obstacles"],
        timing=d["timing"],
        _files=d.get("_files"),
    )


def run(
    world: Union[World, str, os.PathLike],
    controller: Union[None, str, Controller] = None,
    backend: str = "rapier",
    contacts: bool = False,
    out: Union[None, str, os.PathLike] = None,
) -> Result:
    """Runs ``world`` under the oracle and returns its :class:`Result`; with ``out``, writes
    the run's files there as ``cavf run --out`` does (:meth:`Result.write`).

    ``controller``: ``None`` (the world's own, the CAVF unless its file says otherwise), a
    built-in name (:data:`CONTROLLERS`), or a Python callable
    ``u = f(t, position, velocity, obstacles)`` called once per step (four times with
    ``backend="ode"``, at the RK4 stages; once with ``"euler"``): ``position``, ``velocity`` are NumPy arrays of the
    agent's state, ``obstacles`` an :class:`Obstacles` snapshot at ``t``; it returns ``u``
    (the acceleration) as any sequence of D numbers. An exception raised inside it stops the
    run and propagates with its traceback. ``backend``: one of :data:`BACKENDS`
    (``"rapier"``, ``"ode"``, ``"euler"``).
    ``contacts``: let Rapier resolve agent-obstacle contacts (off: the agent is a sensor).
    """
    result = _result(_cavf._run(_world(world), controller, backend, contacts))
    if out is not None:
        result.write(out)
    return result


class CampaignResult(NamedTuple):
    """A campaign's ``summary`` (``summary.json`` as a dict) and ``results`` (one dict per
    world, the lines of ``results.jsonl``, in seed order)."""

    summary: dict
    results: list


def default_spec(dimension: int = 2) -> dict:
    """The default campaign spec of ``dimension`` (2 or 3) as a dict: every knob, exactly what
    ``cavf campaign --print-spec --dimension D`` prints. Edit it and pass it to
    :func:`campaign`."""
    return json.loads(_cavf._default_spec(dimension))


def _spec_json(spec: Union[None, dict, str, os.PathLike], dimension: int = 2) -> str:
    if spec is None:
        return _cavf._default_spec(dimension)
    if isinstance(spec, dict):
        return _cavf._parse_spec(json.dumps(spec), "<dict>")
    path = os.fspath(spec)
    with open(path, encoding="utf-8") as f:
        return _cavf._parse_spec(f.read(), path)


def _campaign_worker(job: tuple) -> str:
    spec, seed, controller, backend = job
    world = _cavf._generate(spec, seed)
    d = _cavf._run(world, controller, backend, False)
    return _cavf._world_result(seed, world, d["report"], d["control_effort"])


def campaign(
    spec: Union[None, dict, str, os.PathLike],
    count: int,
    seed: int = 0,
    controller: Union[None, str, Controller] = None,
    jobs: int = 0,
    backend: str = "rapier",
    dimension: int = 2,
) -> CampaignResult:
    """Generates ``count`` worlds from ``spec`` (a dict, a spec file, or ``None`` for the
    default spec of ``dimension``) with the seeds ``seed .. seed + count - 1``, runs each
    under the oracle and summarises them, as ``cavf campaign`` does (without writing files).

    A built-in ``controller`` (or ``None``) runs natively in ``jobs`` threads (0: one per
    core). A Python callable runs in ``jobs`` worker processes (``multiprocessing``, spawned;
    0: one per core): it must be picklable (a module-level function or an instance of a
    module-level class), and a script must call ``campaign`` under ``if __name__ ==
    "__main__":`` (each worker imports the main module). The same arguments give the same
    results.
    """
    if count < 0:
        raise ValueError(f"count must be >= 0, not {count}")
    spec_json = _spec_json(spec, dimension)
    seeds = list(range(seed, seed + count))
    if controller is None or isinstance(controller, str):
        lines = _cavf._campaign_native(spec_json, seeds, controller, backend, jobs)
    elif callable(controller):
        workers = jobs if jobs > 0 else (os.cpu_count() or 1)
        work = [(spec_json, s, controller, backend) for s in seeds]
        if workers == 1 or len(work) <= 1:
            lines = [_campaign_worker(w) for w in work]
        else:
            ctx = multiprocessing.get_context("spawn")
            with ctx.Pool(min(workers, len(work))) as pool:
                lines = pool.map(_campaign_worker, work, chunksize=max(1, len(work) // (4 * workers)))
    else:
        raise TypeError("controller must be None, a controller name or a callable")
    summary = json.loads(_cavf._summarize(lines))
    results = sorted((json.loads(l) for l in lines), key=lambda r: r["seed"])
    return CampaignResult(summary, results)


def generate(spec: Union[None, dict, str, os.PathLike], seed: int, dimension: int = 2) -> World:
    """The world that ``spec`` (as in :func:`campaign`) generates from ``seed``."""
    return _cavf._generate(_spec_json(spec, dimension), seed)


__all__.append("generate")


class InfeasiblePointError(ValueError):
    """A point ``z`` whose world violates the generator's assumptions (``Spec.world``).

    ``.distance`` is the measured distance to feasibility (m), ``.violations`` the list of
    violated assumptions (dicts with ``element``, ``what``, ``metres``)."""

    def __init__(self, z, infeasibility: dict):
        self.z = list(z)
        self.distance = float(infeasibility["distance"])
        self.violations = list(infeasibility["violations"])
        first = "; ".join(f"{v['element']}: {v['what']}" for v in self.violations[:3])
        super().__init__(f"z has no world (distance to feasibility {self.distance:.3g} m): {first}")


class Robustness(NamedTuple):
    """The judgement of one run (docs/search.md).

    ``robustness``: negative for a certified contact (minus its depth), the certified minimum
    clearance for a world certified clear, 0 when undecided or on a numerical failure, and
    ``cap + distance`` for an infeasible point. ``outcome``: ``"contact"``, ``"clear"``,
    ``"undecided"``, ``"error"``, ``"timeout"`` (objective ``"liveness"``) or
    ``"infeasible"``. ``certified_min_clearance`` and ``verdict`` come from the run's report
    (``None`` for an infeasible point), ``report`` is the report as a dict."""

    robustness: float
    outcome: str
    certified_min_clearance: Optional[float]
    verdict: Optional[str]
    report: Optional[dict]

    @property
    def falsified(self) -> bool:
        """Whether the outcome falsifies the objective (a certified contact; a timeout under
        ``"liveness"``)."""
        return self.outcome in ("contact", "timeout")


def _robustness_of(value: float, outcome: str, report: Optional[str]) -> Robustness:
    r = json.loads(report) if report is not None else None
    return Robustness(
        robustness=float(value),
        outcome=outcome,
        certified_min_clearance=None if r is None else r["certified_min_clearance"],
        verdict=None if r is None else r["verdict"],
        report=r,
    )


class Spec:
    """The search space of a campaign spec: points ``z ∈ [0, 1]^d`` that map to worlds.

    ``Spec(None)`` is the default spec of ``dimension``; ``Spec(d)`` a spec given as a dict;
    ``Spec(path)`` a spec file, or a world file with a ``parameters`` section (its free
    parameters). The map is the one of ``cavf campaign SPEC --print-world`` (same worlds, bit
    for bit)."""

    def __init__(self, spec: Union[None, dict, str, os.PathLike] = None, dimension: int = 2):
        if spec is None:
            self._space = Space.from_spec_json(_cavf._default_spec(dimension), "campaign spec")
        elif isinstance(spec, dict):
            self._space = Space.from_spec_json(json.dumps(spec), "<dict>")
        elif isinstance(spec, (str, os.PathLike)):
            self._space = Space.load(os.fspath(spec))
        else:
            raise TypeError(f"spec must be None, a dict or a path, not {type(spec).__name__}")

    @property
    def dimension(self) -> int:
        """The dimension ``d`` of the space."""
        return self._space.dimension

    @property
    def clearance_cap(self) -> float:
        """The clearance above which the robustness is cut, m."""
        return self._space.clearance_cap

    def layout(self) -> list:
        """Every coordinate as ``(index, name, map)``."""
        return self._space.layout()

    def world(self, z: Sequence[float]) -> World:
        """The world of ``z`` (``d`` numbers in ``[0, 1]``); raises :class:`InfeasiblePointError`
        when the point has no world, ``ValueError`` when ``z`` is not a point of the space."""
        world, why = self._space.point([float(x) for x in z])
        if world is None:
            raise InfeasiblePointError(z, json.loads(why))
        return world

    def robustness(
        self, z: Sequence[float], controller: Optional[str] = None, objective: str = "clearance"
    ) -> Robustness:
        """The :class:`Robustness` of ``z``: its world run with ``controller`` (a built-in name;
        ``None``: the world's own, the CAVF) under the oracle and the certificate, or the
        infeasibility robustness (no run)."""
        return _robustness_of(*self._space.robustness([float(x) for x in z], controller, objective))

    def __repr__(self) -> str:
        return f"Spec({self._space.label!r}, dimension={self.dimension})"


def robustness(
    world: Union[World, str, os.PathLike],
    controller: Optional[str] = None,
    objective: str = "clearance",
) -> Robustness:
    """The :class:`Robustness` of one world (a World, built-in name or path) run with
    ``controller`` (a built-in name; ``None``: the world's own): its certified minimum
    clearance, verdict and outcome. The clearance cap is that of a world file (docs/search.md)."""
    return _robustness_of(*_cavf._robustness(_world(world), controller, objective))


#: The falsifier's methods (``cavf falsify --method``).
FALSIFY_METHODS = ("cmaes", "ce", "random")


def falsify(
    spec: Union["Spec", None, dict, str, os.PathLike],
    controller: Optional[str] = None,
    methods: Union[str, Sequence[str]] = FALSIFY_METHODS,
    budget: int = 200,
    seed: int = 0,
    until: str = "first",
    objective: str = "clearance",
    jobs: int = 0,
) -> dict:
    """Runs ``cavf falsify``'s search (CMA-ES, the cross-entropy method, uniform random search)
    on the space of ``spec`` (a :class:`Spec`, or what :class:`Spec` takes), minimising the
    robustness; each method gets ``budget`` evaluations and stops at its first certified
    contact (``until="first"``) or at the budget (``"budget"``). Returns
    ``{"runs": [...]}``, one dict per method as in ``falsify.json``: ``method``,
    ``simulations``, ``first_falsification`` (``evaluation``, ``simulations``) or ``None``,
    ``best`` (the evaluation number of the lowest robustness) and ``evaluations`` (each with
    ``z``, ``robustness``, ``verdict``). Deterministic for a seed, whatever ``jobs``."""
    if not isinstance(spec, Spec):
        spec = Spec(spec)
    if isinstance(methods, str):
        methods = FALSIFY_METHODS if methods == "all" else (methods,)
    if budget < 1:
        raise ValueError(f"budget must be at least 1, not {budget}")
    runs = json.loads(
        _cavf._falsify(spec._space, list(methods), budget, seed, until, objective, controller, jobs)
    )
    return {"runs": runs}

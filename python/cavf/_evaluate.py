"""A controller at given states: :func:`evaluate` (the crate's ``run::evaluate``, the numbers
``cavf field --csv`` writes)."""

from __future__ import annotations

import json
import os
from typing import Any, Dict, List, NamedTuple, Optional, Union

import numpy as np

from . import _cavf
from ._cavf import World


class Evaluation(NamedTuple):
    """A controller's numbers at one state or an array of states.

    For one state (``position`` of shape ``(D,)``): ``u`` (D,), ``saturated`` a bool,
    ``diagnostics`` a dict of floats, ``field`` (D,) or ``None``, ``error`` a message or
    ``None``. For N states (``(N, D)``): ``u`` (N, D), ``saturated`` (N,), ``diagnostics`` a
    dict of (N,) arrays, ``field`` (N, D) or ``None``, ``error`` a list of N messages or
    ``None``. NaN marks a value a state does not have (the controller failed there, or does not
    report that diagnostic there, or has no field there).
    """

    u: np.ndarray
    saturated: Any
    diagnostics: Dict[str, Any]
    field: Optional[np.ndarray]
    error: Any


def _controller_json(controller: Union[None, str, dict]) -> Optional[str]:
    if controller is None:
        return None
    if isinstance(controller, str):
        from . import CONTROLLERS

        if controller not in CONTROLLERS:
            raise ValueError(
                f"unknown controller {controller!r}: expected one of {', '.join(CONTROLLERS)}"
            )
        return json.dumps({"kind": controller})
    if isinstance(controller, dict):
        return json.dumps(controller)
    raise TypeError(
        "controller must be None, a controller name or a controller section (dict), "
        f"not {type(controller).__name__}"
    )


def _states(name: str, value: Any, dimension: int) -> np.ndarray:
    a = np.ascontiguousarray(value, dtype=np.float64)
    if a.ndim == 1:
        a = a.reshape(1, -1)
    if a.ndim != 2 or a.shape[1] != dimension:
        raise ValueError(
            f"{name} must have shape ({dimension},) or (N, {dimension}) for this "
            f"{dimension}D world, not {np.shape(value)}"
        )
    return a


def evaluate(
    world: Union[World, str, os.PathLike],
    controller: Union[None, str, dict],
    t: float,
    position: Any,
    velocity: Any = None,
) -> Evaluation:
    """What ``controller`` would do in ``world`` at time ``t`` at the state(s) ``(position,
    velocity)``: the input ``u``, whether it was saturated, its diagnostics and, where the
    controller has one, the velocity field it tracks at ``(t, position)`` (the CAVF's ``h``
    with the agent at rest, the modulation's modulated velocity ``v_d``, the nominal law's
    velocity; ``None`` for the CBF and the APF).

    ``controller`` is ``None`` (the world's own), a name (its defaults) or a ``controller``
    section as a dict, e.g. ``{"kind": "modulation", "variant": "huber"}``. ``position`` and
    ``velocity`` (default: at rest) are ``(D,)`` for one state or ``(N, D)`` for N states.
    Each state is evaluated by a controller built afresh, as at the first step of a run
    started there. A world whose obstacles move with the run (a crowd, a perception model) is
    refused with ``ValueError``.
    """
    from . import _world

    w = _world(world)
    d = w.dimension
    single = np.ndim(position) == 1
    p = _states("position", position, d)
    v = np.zeros_like(p) if velocity is None else _states("velocity", velocity, d)
    if v.shape != p.shape:
        raise ValueError(f"position {p.shape} and velocity {v.shape} differ in shape")
    out = _cavf._evaluate(w, _controller_json(controller), float(t), p, v)
    names: List[str] = out["names"]
    diagnostics = {n: out["diagnostics"][:, j] for j, n in enumerate(names)}
    field = out["field"]
    errors = out["errors"]
    if single:
        return Evaluation(
            u=out["u"][0],
            saturated=bool(out["saturated"][0]),
            diagnostics={n: float(a[0]) for n, a in diagnostics.items()},
            field=None if field is None else field[0],
            error=errors[0],
        )
    return Evaluation(
        u=out["u"],
        saturated=out["saturated"],
        diagnostics=diagnostics,
        field=field,
        error=None if all(e is None for e in errors) else errors,
    )

"""Typed stubs of the native module ``cavf._cavf`` (PyO3)."""

import os
from typing import Any, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

FloatArray = npt.NDArray[np.float64]

__version__: str
"""The version of the package and of the Rust crate it binds."""
BACKENDS: list[str]
"""Every backend by name, as the CLI's ``--backend``: ``rapier``, ``ode``, ``euler``."""
CONTROLLERS: list[str]
"""Every controller by name, as the CLI's ``--controller``: ``cavf``, ``nominal``,
``modulation``, ``cbf``, ``apf``, ``orca``."""

class WorldError(ValueError):
    """A world that cannot be read, parsed or accepted (the CLI's message, exit 2 there)."""

    file: str
    """The file (or label: ``built-in world NAME``, ``<dict>``) the world came from."""
    path: str
    """The JSON path of the offending value, e.g. ``obstacles[2].semi_axes``; ``top level`` for
    the whole document."""

class SpecError(ValueError):
    """A campaign spec that cannot be parsed or accepted (the CLI's message, exit 2 there)."""

    file: str
    """The spec file, or ``<dict>`` for a spec given as a dict."""
    path: str
    """The JSON path of the offending value, e.g. ``obstacles.count``; ``top level`` for the
    whole document."""

class World:
    """A validated world file (2D or 3D)."""

    @staticmethod
    def load(
        path: Union[str, os.PathLike[str]],
        data_dirs: Optional[Sequence[Union[str, os.PathLike[str]]]] = None,
    ) -> World: ...
    @staticmethod
    def builtin(name: str) -> World: ...
    @staticmethod
    def from_json(
        text: str,
        label: str = "<json>",
        base_dir: Optional[Union[str, os.PathLike[str]]] = None,
        data_dirs: Optional[Sequence[Union[str, os.PathLike[str]]]] = None,
    ) -> World: ...
    @staticmethod
    def from_dict(
        d: dict[str, Any],
        label: str = "<dict>",
        base_dir: Optional[Union[str, os.PathLike[str]]] = None,
        data_dirs: Optional[Sequence[Union[str, os.PathLike[str]]]] = None,
    ) -> World: ...
    def to_json(self) -> str: ...
    def to_dict(self) -> dict[str, Any]: ...
    @property
    def name(self) -> str: ...
    @property
    def label(self) -> str: ...
    @property
    def dimension(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def duration(self) -> float: ...
    @property
    def goal(self) -> FloatArray: ...
    @property
    def controller(self) -> str: ...
    def __eq__(self, other: object) -> bool: ...
    def __hash__(self) -> int: ...

class Obstacles:
    """The obstacles (walls included) at time ``t``, one row per obstacle."""

    @property
    def t(self) -> float: ...
    @property
    def names(self) -> list[str]: ...
    def __len__(self) -> int: ...
    @property
    def goal(self) -> FloatArray:
        """The goal (D,)."""
    @property
    def agent_radius(self) -> float: ...
    @property
    def max_input(self) -> Optional[float]: ...
    @property
    def center(self) -> FloatArray:
        """(n, D)"""
    @property
    def velocity(self) -> FloatArray:
        """(n, D)"""
    @property
    def semi_axes(self) -> FloatArray:
        """(n, D)"""
    @property
    def semi_axes_rate(self) -> FloatArray:
        """(n, D)"""
    @property
    def orientation(self) -> FloatArray:
        """(n, D, D) rotation matrices, body axes as columns."""
    @property
    def angular_velocity(self) -> FloatArray:
        """(n,) in 2D, (n, 3) in 3D."""

class NativeController:
    """A built-in controller callable as a Python controller."""

    def __call__(
        self,
        t: float,
        position: Sequence[float] | FloatArray,
        velocity: Sequence[float] | FloatArray,
        obstacles: Optional[Obstacles] = None,
    ) -> FloatArray: ...
    @property
    def name(self) -> str: ...

class EnvCore:
    """One environment of ``cavf.gym.CavfEnv`` (``cavf::run::batch::Env``): normalised
    observation and action, clipping, next-episode replay for pickling."""

    def __init__(
        self,
        world: Optional[World] = None,
        spec: Optional[str] = None,
        backend: str = "rapier",
        k: int = 3,
        action_bound: Optional[float] = None,
        length_scale: Optional[float] = None,
        speed_scale: Optional[float] = None,
        goal_reward: float = 1.0,
        collision_reward: float = -1.0,
        certificate: bool = True,
    ) -> None: ...
    @property
    def dimension(self) -> int: ...
    @property
    def observation_size(self) -> int: ...
    @property
    def ended(self) -> bool: ...
    def config(self) -> dict[str, Any]: ...
    def reset(self, world_seed: Optional[int] = None) -> tuple[FloatArray, dict[str, Any]]: ...
    def step(
        self, action: Sequence[float] | FloatArray
    ) -> tuple[FloatArray, float, bool, bool, dict[str, Any]]: ...
    def inputs(self) -> FloatArray: ...
    def replay(self, world_seed: int, inputs: FloatArray) -> FloatArray: ...
    def render_svg(self) -> str:
        """The figure of the episode so far (``path.svg`` in 2D, ``projections.svg`` in 3D)."""
    def render(self) -> npt.NDArray[np.uint8]:
        """``render_svg()`` rasterised without its text, ``(H, W, 3)``."""
    def report(self) -> str: ...

class VectorCore:
    """The batch of ``cavf.gym.CavfVectorEnv`` (``cavf::run::batch::Batch``): ``num_envs``
    environments stepped in Rust on ``threads`` threads, next-step autoreset."""

    def __init__(
        self,
        num_envs: int,
        world: Optional[World] = None,
        spec: Optional[str] = None,
        backend: str = "rapier",
        k: int = 3,
        action_bound: Optional[float] = None,
        length_scale: Optional[float] = None,
        speed_scale: Optional[float] = None,
        goal_reward: float = 1.0,
        collision_reward: float = -1.0,
        certificate: bool = True,
        threads: int = 0,
        seed: int = 0,
    ) -> None: ...
    @property
    def observation_size(self) -> int: ...
    @property
    def dimension(self) -> int: ...
    @property
    def action_bound(self) -> float: ...
    def reset(
        self, seeds: list[Optional[int]], world_seeds: list[Optional[int]]
    ) -> tuple[FloatArray, dict[str, Any]]: ...
    def step(
        self, actions: FloatArray
    ) -> tuple[FloatArray, FloatArray, npt.NDArray[np.bool_], npt.NDArray[np.bool_], dict[str, Any]]: ...

class RunFiles:
    """A run kept for ``cavf.Result.write``: writes what ``cavf run --out`` writes."""

    def write(self, dir: str) -> None: ...

def rasterize_svg(text: str) -> npt.NDArray[np.uint8]:
    """An SVG document rasterised onto white as ``CavfEnv.render()`` does, ``(H, W, 3)``
    (text is not drawn)."""

def worlds() -> list[str]: ...
def backends() -> list[str]: ...
def native_controller(world: World, name: Optional[str] = None) -> NativeController: ...
def _world_from_json(text: str, label: str) -> World: ...
def _run(
    world: World, controller: Any = None, backend: str = "rapier", contacts: bool = False
) -> dict[str, Any]: ...
def _parse_spec(text: str, label: str) -> str: ...
def _default_spec(dimension: int) -> str: ...
def _generate(spec: str, seed: int) -> World: ...
def _world_result(seed: int, world: World, report: str, control_effort: float) -> str: ...
def _campaign_native(
    spec: str,
    seeds: list[int],
    controller: Optional[str] = None,
    backend: str = "rapier",
    jobs: int = 0,
) -> list[str]: ...
def _summarize(lines: list[str]) -> str: ...

class Space:
    """A search space: a campaign spec's points z in [0, 1]^d, or a world file's parameters."""

    @staticmethod
    def from_spec_json(text: str, label: str = "campaign spec") -> Space: ...
    @staticmethod
    def load(path: Union[str, os.PathLike[str]]) -> Space: ...
    @property
    def dimension(self) -> int: ...
    @property
    def clearance_cap(self) -> float: ...
    @property
    def label(self) -> str: ...
    def layout(self) -> list[tuple[int, str, str]]: ...
    def point(self, z: Sequence[float]) -> tuple[Optional[World], Optional[str]]: ...
    def robustness(
        self, z: Sequence[float], controller: Optional[str] = None, objective: str = "clearance"
    ) -> tuple[float, str, Optional[str]]: ...

def _robustness(
    world: World, controller: Optional[str] = None, objective: str = "clearance", cap: float = ...
) -> tuple[float, str, Optional[str]]: ...
def _falsify(
    space: Space,
    methods: list[str],
    budget: int,
    seed: int = 0,
    until: str = "first",
    objective: str = "clearance",
    controller: Optional[str] = None,
    jobs: int = 0,
) -> str: ...
def _evaluate(
    world: World,
    controller: Optional[str],
    t: float,
    positions: FloatArray,
    velocities: FloatArray,
) -> dict[str, Any]:
    """The controller (a ``controller`` section as JSON; None: the world's own) at time ``t``
    and each row of ``positions``/``velocities`` (N × D): a dict of ``u`` (N × D),
    ``saturated`` (N), ``names``, ``diagnostics`` (N × K), ``field`` (N × D or None) and
    ``errors`` (N messages or None)."""

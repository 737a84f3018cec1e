"""Gymnasium environments over cavf worlds (``pip install './python[gym]'``).

- :class:`CavfEnv` — one world (or a campaign spec drawing a world at each reset) as a
  :class:`gymnasium.Env`; registered as ``"cavf/Navigate-v0"`` on import of this module
  (``gymnasium.make("cavf/Navigate-v0", source="moving_ellipse")``, or without importing it
  first: ``gymnasium.make("cavf.gym:cavf/Navigate-v0")``).
- :class:`CavfVectorEnv` — ``num_envs`` environments stepped together in Rust across threads
  (a :class:`gymnasium.vector.VectorEnv`, next-step autoreset, NumPy in and out);
  ``gymnasium.make_vec("cavf/Navigate-v0", num_envs=N, vectorization_mode="vector_entry_point")``.

Both step a world (Rapier by default) with the acceleration held over the step, under the
oracle: the new state is checked at the sample and, with ``certificate=True`` (the default),
the whole step interval is certified in continuous time.

**Action** ``a ∈ [-1, 1]^D`` (float64): clipped into the box, scaled by ``action_bound``
(default: the world's ``max_input``, else 10 m/s²) and, when the world bounds ``‖u‖`` by
``max_input``, saturated to it; ``info["action_clipped"]`` says when the applied input differs
from ``a · action_bound``.

**Observation** (float64, in ``[-1, 1]``, every entry clipped): ``(goal − P) / L`` (D),
``V / S`` (D), ``t / duration`` (1), then for each of the ``k`` obstacles (walls included)
nearest to the agent: ``present`` (1; an empty slot is zeros), clearance ``/ L`` (1), the
closest boundary point relative to the agent ``/ L`` (D), the center relative to the agent
``/ L`` (D), the center's velocity relative to the agent's ``/ S`` (D), the semi-axes ``/ L``
(D) and the rotation matrix (D·D). ``L`` (``length_scale``) defaults to the largest side of
the world's bounds, else twice the start-to-goal distance; ``S`` (``speed_scale``) to
``√(2 · action_bound · L)``. The defaults are taken from the fixed world, or from the spec's
world of seed 0.

**Reward**: the progress toward the goal over the step (m), plus ``goal_reward`` (1) at the
goal and ``collision_reward`` (-1) at a collision. ``terminated`` at the goal, a collision (a
penetration at the sample or a certified contact in the step) or a numerical failure;
``truncated`` at the end of the world's duration. The full definitions: ``docs/python.md``.
"""

from __future__ import annotations

import json
import os
from typing import Any, Optional, Sequence, Union

import numpy as np

try:
    import gymnasium as gym
    from gymnasium import spaces
    from gymnasium.vector import AutoresetMode, VectorEnv
    from gymnasium.vector.utils import batch_space
except ImportError as e:  # pragma: no cover - depends on the environment
    raise ImportError("cavf.gym needs gymnasium: pip install './python[gym]'") from e

from . import _cavf, _spec_json, _world
from ._cavf import World

__all__ = ["CavfEnv", "CavfVectorEnv", "ENV_ID"]

#: The id of the environments in Gymnasium's registry.
ENV_ID = "cavf/Navigate-v0"

_END = {1: "goal", 2: "duration", 3: "numerical", 4: "wall_time_limit"}


def _source(source, spec):
    """(world, spec JSON): exactly one is set; neither given is the default 2D spec."""
    if source is not None and spec is not None:
        raise ValueError("give either a world (source) or a campaign spec (spec=...), not both")
    if isinstance(source, dict):
        source, spec = None, source
    if source is None:
        return None, _spec_json(spec)
    return _world(source), None


class CavfEnv(gym.Env):
    """A cavf world as a Gymnasium environment (see the module documentation for the spaces,
    the reward and the ends).

    ``source``: a :class:`cavf.World` (or a built-in name or a world file path), a fixed world
    that ``reset`` restarts; or a campaign spec (a dict, or ``spec=`` a dict or spec file path)
    from which ``reset`` draws a world; neither: the default 2D spec. A spec's world seed is
    drawn from the environment's ``np_random`` (seeded by ``reset(seed=...)``), or given as
    ``reset(options={"world_seed": n})``; ``info["world_seed"]`` holds it.

    ``info`` of a step: ``t``, ``clearance``, ``collision``, ``contact_intervals``,
    ``undecided_intervals``, ``left_bounds``, ``distance_to_goal``, ``action_clipped``,
    ``end``. :meth:`report` is the run's report so far.

    ``render_mode``: ``"rgb_array"`` (:meth:`render` returns the episode's figure so far as an
    ``(H, W, 3)`` ``uint8`` image), ``"human"`` (the same frames in a pygame window at every
    step; ``pip install pygame``) or ``None``.

    Pickling and :func:`copy.deepcopy` rebuild the episode from the world, its seed and the
    inputs applied so far (the same state bit for bit) and keep ``np_random``'s state.
    """

    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 30}

    def __init__(
        self,
        source: Union[World, str, os.PathLike, dict, None] = None,
        *,
        spec: Union[dict, str, os.PathLike, None] = None,
        k: int = 3,
        backend: str = "rapier",
        action_bound: Optional[float] = None,
        length_scale: Optional[float] = None,
        speed_scale: Optional[float] = None,
        goal_reward: float = 1.0,
        collision_reward: float = -1.0,
        certificate: bool = True,
        render_mode: Optional[str] = None,
    ) -> None:
        super().__init__()
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(
                f"render_mode {render_mode!r}: expected one of {self.metadata['render_modes']} or None"
            )
        self.render_mode = render_mode
        world, spec_json = _source(source, spec)
        self._args = dict(
            k=int(k),
            backend=backend,
            action_bound=action_bound,
            length_scale=length_scale,
            speed_scale=speed_scale,
            goal_reward=float(goal_reward),
            collision_reward=float(collision_reward),
            certificate=bool(certificate),
        )
        self._fixed: Optional[World] = world
        self._spec: Optional[str] = spec_json
        self._core = _cavf.EnvCore(world=world, spec=spec_json, **self._args)
        config = self._core.config()
        self.action_bound: float = config["action_bound"]
        self.length_scale: float = config["length_scale"]
        self.speed_scale: float = config["speed_scale"]
        self._dimension = self._core.dimension
        self.observation_space = spaces.Box(
            -1.0, 1.0, shape=(self._core.observation_size,), dtype=np.float64
        )
        self.action_space = spaces.Box(-1.0, 1.0, shape=(self._dimension,), dtype=np.float64)
        self._world_seed: Optional[int] = None
        self._started = False
        self._window = None
        self._clock = None

    def reset(self, *, seed: Optional[int] = None, options: Optional[dict] = None):
        """Restarts the fixed world, or draws a world from the spec; returns
        ``(observation, info)`` (``info["world"]`` is the world's name, ``info["world_seed"]``
        its seed for a spec)."""
        super().reset(seed=seed)
        world_seed = None
        if self._spec is not None:
            world_seed = (options or {}).get("world_seed")
            if world_seed is None:
                world_seed = int(self.np_random.integers(0, 2**62))
            world_seed = int(world_seed)
        self._world_seed = world_seed
        self._started = True
        out = self._core.reset(world_seed)
        if self.render_mode == "human":
            self._show()
        return out

    def step(self, action):
        """One step with the action ``action`` (D numbers in ``[-1, 1]``): ``(observation,
        reward, terminated, truncated, info)``."""
        if self.render_mode == "human":
            out = self._core.step(action)
            self._show()
            return out
        return self._core.step(action)

    def render(self):
        """The frame of the episode so far, as Gymnasium's render API gives it.

        ``render_mode="rgb_array"``: a NumPy ``(H, W, 3)`` ``uint8`` image, the figure that
        ``cavf run --out`` draws for the episode so far (``path.svg`` in 2D,
        ``projections.svg`` in 3D: the path, the obstacles at five (2D) or four (3D) times up to
        now, the bounds, the goal and the certificate's marks), with the current state as the
        path's last point, rasterised without its text (titles, axis and time labels).
        ``render_mode="human"``: the same frame in a pygame window, shown at every
        ``reset`` and ``step`` (at most ``metadata["render_fps"]`` frames a second); needs
        ``pip install pygame``. ``None``: nothing (Gymnasium's convention).
        """
        if self.render_mode is None:
            gym.logger.warn("render() without a render mode: CavfEnv(render_mode='rgb_array'|'human')")
            return None
        if not self._started:
            raise gym.error.ResetNeeded("call reset() before render()")
        if self.render_mode == "rgb_array":
            return self._core.render()
        self._show()
        return None

    def render_svg(self) -> str:
        """The figure of the episode so far as SVG text, with its text (what :meth:`render`
        rasterises)."""
        if not self._started:
            raise gym.error.ResetNeeded("call reset() before render_svg()")
        return self._core.render_svg()

    def _show(self) -> None:
        try:
            import pygame
        except ImportError as e:
            raise gym.error.DependencyNotInstalled(
                'render_mode="human" shows frames with pygame: pip install pygame'
            ) from e
        frame = self._core.render()
        h, w, _ = frame.shape
        if self._window is None:
            pygame.init()
            pygame.display.set_caption("cavf")
            self._window = pygame.display.set_mode((w, h))
            self._clock = pygame.time.Clock()
        elif self._window.get_size() != (w, h):
            self._window = pygame.display.set_mode((w, h))
        pygame.event.pump()
        # pygame's surfaces are indexed (x, y): the frame, transposed.
        pygame.surfarray.blit_array(self._window, frame.transpose(1, 0, 2))
        pygame.display.flip()
        self._clock.tick(self.metadata["render_fps"])

    def close(self) -> None:
        """Closes the pygame window of ``render_mode="human"``, if one is open."""
        if self._window is not None:
            import pygame

            pygame.display.quit()
            pygame.quit()
            self._window = None
            self._clock = None
        super().close()

    def report(self) -> dict:
        """The report of the current run so far (``report.json`` as a dict)."""
        return json.loads(self._core.report())

    def inputs(self) -> np.ndarray:
        """The inputs (m/s², after clipping and saturation) applied in this episode, (n, D)."""
        return self._core.inputs()

    # Pickling and deep copy: the constructor's arguments, the RNG, and the episode (world seed
    # and inputs), replayed on unpickling.
    def __getstate__(self) -> dict:
        episode = None
        if self._started:
            episode = (self._world_seed, self._core.inputs())
        return {
            "source": self._fixed,
            "spec": None if self._spec is None else json.loads(self._spec),
            "args": self._args,
            "render_mode": self.render_mode,
            "np_random": self._np_random,
            "np_random_seed": getattr(self, "_np_random_seed", None),
            "episode": episode,
        }

    def __setstate__(self, state: dict) -> None:
        CavfEnv.__init__(
            self,
            state["source"],
            spec=state["spec"],
            render_mode=state["render_mode"],
            **state["args"],
        )
        self._np_random = state["np_random"]
        self._np_random_seed = state["np_random_seed"]
        if state["episode"] is not None:
            world_seed, inputs = state["episode"]
            self._core.replay(0 if world_seed is None else world_seed, np.asarray(inputs, dtype=np.float64).reshape(-1, self._dimension))
            self._world_seed = world_seed
            self._started = True


class CavfVectorEnv(VectorEnv):
    """``num_envs`` cavf environments stepped together in Rust (a
    :class:`gymnasium.vector.VectorEnv`): each ``step`` is one call into Rust that steps every
    world on ``threads`` threads (0: one per core), with NumPy arrays in and out and no Python
    per environment. Spaces, reward and ends are :class:`CavfEnv`'s.

    Autoreset is Gymnasium's next-step mode (``metadata["autoreset_mode"]``): the step after an
    environment terminates or truncates resets it (its action is ignored, its reward is 0,
    ``info["autoreset"]`` marks it). ``reset(seed=s)`` seeds environment ``i`` with ``s + i``
    (a list gives one seed each); a spec's world seeds are then drawn in Rust from each
    environment's generator, or given as ``options={"world_seeds": [...]}``.

    ``info`` holds one array per key (with Gymnasium's ``_key`` masks, all true): ``t``,
    ``clearance``, ``collision``, ``contact_intervals``, ``undecided_intervals``,
    ``left_bounds``, ``distance_to_goal``, ``action_clipped``, ``autoreset``, ``end`` (0 not
    ended, 1 goal, 2 duration, 3 numerical failure, 4 wall-time limit) and ``world_seed``.
    ``certificate=False`` skips the continuous-time certificate of the step intervals (the
    samples are still checked).
    """

    metadata = {"autoreset_mode": AutoresetMode.NEXT_STEP, "render_modes": []}

    def __init__(
        self,
        num_envs: int = 1,
        source: Union[World, str, os.PathLike, dict, None] = None,
        *,
        spec: Union[dict, str, os.PathLike, None] = None,
        k: int = 3,
        backend: str = "rapier",
        action_bound: Optional[float] = None,
        length_scale: Optional[float] = None,
        speed_scale: Optional[float] = None,
        goal_reward: float = 1.0,
        collision_reward: float = -1.0,
        certificate: bool = True,
        threads: int = 0,
        render_mode: Optional[str] = None,
    ) -> None:
        if render_mode is not None:
            raise ValueError("CavfVectorEnv has no render mode")
        self.render_mode = None
        world, spec_json = _source(source, spec)
        self.num_envs = int(num_envs)
        if self.num_envs < 1:
            raise ValueError(f"num_envs must be ≥ 1, got {num_envs}")
        self._core = _cavf.VectorCore(
            self.num_envs,
            world=world,
            spec=spec_json,
            backend=backend,
            k=int(k),
            action_bound=action_bound,
            length_scale=length_scale,
            speed_scale=speed_scale,
            goal_reward=float(goal_reward),
            collision_reward=float(collision_reward),
            certificate=bool(certificate),
            threads=int(threads),
        )
        self._dimension = self._core.dimension
        self.action_bound: float = self._core.action_bound
        self.single_observation_space = spaces.Box(
            -1.0, 1.0, shape=(self._core.observation_size,), dtype=np.float64
        )
        self.single_action_space = spaces.Box(-1.0, 1.0, shape=(self._dimension,), dtype=np.float64)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._mask = np.ones(self.num_envs, dtype=bool)
        self._mask.flags.writeable = False

    def _masked(self, info: dict) -> dict:
        for key in list(info):
            info["_" + key] = self._mask
        return info

    def reset(self, *, seed: Union[int, Sequence[Optional[int]], None] = None, options: Optional[dict] = None):
        """Resets every environment: ``(observations, infos)``."""
        n = self.num_envs
        if seed is None or isinstance(seed, (int, np.integer)):
            super().reset(seed=None if seed is None else int(seed))
        if seed is None:
            seeds = [int(s) for s in self.np_random.integers(0, 2**63, size=n)]
        elif isinstance(seed, (int, np.integer)):
            seeds = [int(seed) + i for i in range(n)]
        else:
            seeds = list(seed)
            if len(seeds) != n:
                raise ValueError(f"expected {n} seeds, got {len(seeds)}")
            drawn = self.np_random.integers(0, 2**63, size=n)
            seeds = [int(drawn[i]) if s is None else int(s) for i, s in enumerate(seeds)]
        world_seeds = (options or {}).get("world_seeds", [None] * n)
        if len(world_seeds) != n:
            raise ValueError(f"expected {n} world seeds, got {len(world_seeds)}")
        obs, info = self._core.reset(seeds, [None if w is None else int(w) for w in world_seeds])
        return obs, self._masked(info)

    def step(self, actions):
        """Steps every environment with ``actions`` (``(num_envs, D)``): ``(observations,
        rewards, terminations, truncations, infos)``."""
        a = np.asarray(actions, dtype=np.float64)
        if a.ndim == 1:
            a = a.reshape(self.num_envs, -1)
        obs, reward, terminated, truncated, info = self._core.step(a)
        return obs, reward, terminated, truncated, self._masked(info)


if ENV_ID not in gym.registry:
    gym.register(
        id=ENV_ID,
        entry_point="cavf.gym:CavfEnv",
        vector_entry_point="cavf.gym:CavfVectorEnv",
    )

"""Golden values of the first-order modulated velocity from Huber's own library.

Not run by CI: it needs the library, which cavf does not depend on. The numbers it writes
(`golden.json`, beside this script) are committed and read by `tests/huber.rs`.

The reference is Lukas Huber's `dynamic_obstacle_avoidance` (Python), at the commit below,
with its helper library `various_tools` (`vartools`) at the commit below (the newest commit of
`various_tools` older than the pinned library commit that provides the library's imports; the
library's submodule pointer, 43d17cf, predates `vartools.states.Pose`/`Twist`, which the library
imports). To reproduce, clone the two GitHub repositories hubernikus/dynamic_obstacle_avoidance
(as `doa`) and hubernikus/various_tools (as `vt`), then:

    git -C doa checkout aa747671326d3f7d66dfe10dddf3bd12ae5e86e7
    git -C vt checkout 8163fb95c3a55f9c1521e6fbfb3d7c072a2aba63
    python3 -m venv venv && . venv/bin/activate
    pip install numpy scipy shapely matplotlib
    pip install --no-deps -e vt -e doa
    python tests/data/huber/make_golden.py

The function evaluated is the library's standard modulation,
`dynamic_obstacle_avoidance.avoidance.modulation.obs_avoidance_interpolation_moving`
(what `ModulationAvoider.avoid` calls), around the library's ellipse
(`obstacles.Ellipse`, i.e. `EllipseWithAxes`) with its distance-based
`Gamma = 1 + |y| (1 - 1/|y / a|)`. The nominal velocity at P is cavf's linear attractor
`f(P) = -(P - goal)` (k_f = 1), computed here with the same floating-point operations.
"""

import json
import os

import numpy as np
from scipy.spatial.transform import Rotation

import dynamic_obstacle_avoidance
from dynamic_obstacle_avoidance.avoidance import ModulationAvoider
from dynamic_obstacle_avoidance.obstacles import Ellipse

LIBRARY = "hubernikus/dynamic_obstacle_avoidance"
LIBRARY_COMMIT = "aa747671326d3f7d66dfe10dddf3bd12ae5e86e7"
VARTOOLS = "hubernikus/various_tools"
VARTOOLS_COMMIT = "8163fb95c3a55f9c1521e6fbfb3d7c072a2aba63"

POINTS_PER_CASE = 240


def world(name, goal, obstacles, radius):
    """The cavf world (file format of docs/world-format.md) of a case."""
    return {
        "name": name,
        "time": {"dt": 0.01, "duration": 5.0},
        "agent": {"position": [-5.0] * len(goal), "radius": radius},
        "goal": list(goal),
        "bounds": None,
        "obstacles": [
            {
                "name": o["name"],
                "center": list(o["center"]),
                "velocity": list(o["velocity"]),
                "semi_axes": list(o["semi_axes"]),
                "orientation": o["orientation"],
                "angular_velocity": o["angular_velocity"],
            }
            for o in obstacles
        ],
    }


def library_obstacles(obstacles, t, radius, tail_effect, reactivity):
    """The library's ellipses at time t (pose moved by the constant twist)."""
    out = []
    for o in obstacles:
        center = np.array(o["center"]) + np.array(o["velocity"]) * t
        if len(center) == 2:
            orientation = o["orientation"] + o["angular_velocity"] * t
            omega = float(o["angular_velocity"])
        else:
            # cavf's 3D orientation [roll, pitch, yaw] is Rz(yaw) Ry(pitch) Rx(roll) (extrinsic
            # x-y-z), and Q(t) = exp(ω t) Q0 with ω a world-frame vector.
            omega = np.array(o["angular_velocity"], dtype=float)
            q0 = Rotation.from_euler("xyz", o["orientation"])
            orientation = Rotation.from_rotvec(omega * t) * q0
        out.append(
            Ellipse(
                center_position=center,
                orientation=orientation,
                axes_length=2.0 * np.array(o["semi_axes"]),
                linear_velocity=np.array(o["velocity"], dtype=float),
                angular_velocity=omega,
                margin_absolut=radius,
                tail_effect=tail_effect,
                reactivity=reactivity,
            )
        )
    return out


def points(rng, obstacles, count):
    """Points around the obstacles, not at a center (where the library returns 0)."""
    lo = np.min([np.array(o["center"]) - 4 * max(o["semi_axes"]) for o in obstacles], 0)
    hi = np.max([np.array(o["center"]) + 4 * max(o["semi_axes"]) for o in obstacles], 0)
    out = []
    while len(out) < count:
        p = rng.uniform(lo, hi)
        if all(np.linalg.norm(p - np.array(o["center"])) > 1e-3 for o in obstacles):
            out.append(p)
    return np.array(out)


def case(name, goal, obstacles, t, radius, tail_effect, reactivity, seed):
    """Evaluates the library at POINTS_PER_CASE points of one case."""
    rng = np.random.default_rng(seed)
    goal = np.array(goal, dtype=float)
    env = library_obstacles(obstacles, t, radius, tail_effect, reactivity)
    avoider = ModulationAvoider(obstacle_environment=env)
    ps = points(rng, obstacles, POINTS_PER_CASE)
    nominal, modulated, gammas = [], [], []
    for p in ps:
        f = -(p - goal)
        v = avoider.avoid(p, f)
        nominal.append(f.tolist())
        modulated.append(np.asarray(v, dtype=float).tolist())
        gammas.append([float(o.get_gamma(p, in_global_frame=True)) for o in env])
    return {
        "name": name,
        "time": t,
        "controller": {
            "kind": "modulation",
            "variant": "huber",
            "rho": reactivity,
            "k_f": 1.0,
            "tail_effect": tail_effect,
        },
        "world": world(name, goal, obstacles, radius),
        "points": ps.tolist(),
        "nominal_velocity": nominal,
        "modulated_velocity": modulated,
        "gamma": gammas,
    }


def ellipse(name, center, semi_axes, orientation=0.0, velocity=(0.0, 0.0), omega=0.0):
    """An obstacle; in 3D, `orientation` is [roll, pitch, yaw] and `omega` a vector."""
    return {
        "name": name,
        "center": list(center),
        "semi_axes": list(semi_axes),
        "orientation": orientation,
        "velocity": list(velocity),
        "angular_velocity": omega,
    }


def main():
    cases = [
        # (a) One static, rotated ellipse, inflated by an agent radius of 0.02.
        case(
            "static_ellipse",
            goal=[0.9, 0.8],
            obstacles=[ellipse("e1", [0.5, 0.4], [0.1, 0.2], orientation=0.3)],
            t=0.0,
            radius=0.02,
            tail_effect=False,
            reactivity=1.0,
            seed=1,
        ),
        # (b) One ellipse translating and rotating, evaluated at t = 0.5 s.
        case(
            "moving_ellipse",
            goal=[0.8, 0.6],
            obstacles=[
                ellipse("e1", [0.6, 0.2], [0.1, 0.2], 0.2, velocity=(0.1, 0.5), omega=0.8)
            ],
            t=0.5,
            radius=0.0,
            tail_effect=False,
            reactivity=1.0,
            seed=2,
        ),
        # (c) Three ellipses, one of them moving, at t = 0.25 s.
        case(
            "three_ellipses",
            goal=[1.0, 1.0],
            obstacles=[
                ellipse("e1", [0.3, 0.5], [0.08, 0.15], 0.4),
                ellipse("e2", [0.7, 0.3], [0.12, 0.06], -0.2, velocity=(-0.2, 0.3), omega=-0.5),
                ellipse("e3", [0.6, 0.75], [0.1, 0.1]),
            ],
            t=0.25,
            radius=0.01,
            tail_effect=False,
            reactivity=1.0,
            seed=3,
        ),
        # (c') Two ellipses with the library's own defaults of `tail_effect` (on) and a
        # reactivity of 2.
        case(
            "two_ellipses_tail",
            goal=[1.0, 0.2],
            obstacles=[
                ellipse("e1", [0.4, 0.3], [0.1, 0.05], 0.7, velocity=(0.0, -0.4)),
                ellipse("e2", [0.6, 0.6], [0.07, 0.14], -0.4),
            ],
            t=0.1,
            radius=0.0,
            tail_effect=True,
            reactivity=2.0,
            seed=4,
        ),
        # (d) 3D: a rotated static ellipsoid and a translating, rotating one, at t = 0.3 s.
        case(
            "two_ellipsoids_3d",
            goal=[1.0, 1.0, 1.0],
            obstacles=[
                ellipse("e1", [0.4, 0.4, 0.5], [0.1, 0.2, 0.15], [0.3, -0.2, 0.5], (0.0, 0.0, 0.0),
                        [0.0, 0.0, 0.0]),
                ellipse("e2", [0.7, 0.6, 0.4], [0.12, 0.08, 0.1], [0.0, 0.4, -0.3],
                        (-0.2, 0.1, 0.3), [0.5, -0.4, 0.9]),
            ],
            t=0.3,
            radius=0.01,
            tail_effect=False,
            reactivity=1.0,
            seed=5,
        ),
    ]
    out = {
        "library": LIBRARY,
        "library_commit": LIBRARY_COMMIT,
        "vartools": VARTOOLS,
        "vartools_commit": VARTOOLS_COMMIT,
        "function": "dynamic_obstacle_avoidance.avoidance.modulation."
        "obs_avoidance_interpolation_moving (ModulationAvoider.avoid)",
        "numpy": np.__version__,
        "cases": cases,
    }
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "golden.json")
    with open(path, "w") as f:
        json.dump(out, f, indent=1)
        f.write("\n")
    print(f"wrote {path}: {sum(len(c['points']) for c in cases)} points")


if __name__ == "__main__":
    main()

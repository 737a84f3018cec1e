"""cavf.gym.CavfEnv by Gymnasium's book: the env checker with every warning an error, bounded and
normalised spaces, clipping reported in info, registration, seeding, pickling and deep copy,
and agreement with a native run."""

import copy
import pickle
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
from gymnasium.utils.env_checker import check_env  # noqa: E402

import cavf  # noqa: E402
from cavf.gym import ENV_ID, CavfEnv  # noqa: E402


def strict_check(env):
    """check_env with every warning (Python's and Gymnasium's logger) an error."""
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env)


@pytest.mark.parametrize(
    "kwargs",
    [
        dict(source="moving_ellipse"),
        dict(source=cavf.World.builtin("growing_ellipsoids"), k=2),
        dict(spec={"dimension": 2}),
        dict(),  # the default spec
        dict(source="walls", backend="ode"),
        dict(source="constrained_input", certificate=False),
    ],
)
def test_the_env_checker_passes_without_any_warning(kwargs):
    # Made by id (the checker tests render modes only of an env with a spec), checked raw (as
    # the checker asks: no wrapper).
    strict_check(gym.make(ENV_ID, **kwargs).unwrapped)


def test_the_spaces_are_bounded_and_normalised():
    env = CavfEnv("moving_ellipse", k=2)
    assert env.action_space == gym.spaces.Box(-1.0, 1.0, (2,), np.float64)
    assert env.observation_space == gym.spaces.Box(-1.0, 1.0, (5 + 2 * 14,), np.float64)
    assert env.action_bound == 10.0  # unbounded input: the documented default
    # No bounds: L is twice the start-to-goal distance, S = sqrt(2 · bound · L).
    d = np.hypot(0.6, 0.4)
    assert env.length_scale == pytest.approx(2 * d, rel=1e-15)
    assert env.speed_scale == pytest.approx(np.sqrt(2 * 10.0 * 2 * d), rel=1e-15)
    walls = CavfEnv("walls")
    assert walls.length_scale == 1.0  # the unit square's side
    assert CavfEnv("constrained_input").action_bound == 1.0  # its max_input


def test_the_observation_layout():
    env = CavfEnv("moving_ellipse", k=2)
    obs, info = env.reset(seed=0)
    assert info["world"] == "moving_ellipse"
    L, S = env.length_scale, env.speed_scale
    np.testing.assert_allclose(obs[:5], [0.6 / L, 0.4 / L, 0.0, 0.0, 0.0], rtol=1e-15, atol=0)
    slot = obs[5:19]
    assert slot[0] == 1.0
    # The ellipse (center [0.6, 0.2], semi-axes [0.1, 0.2]) seen from [0.2, 0.2]: the closest
    # point is its left vertex [0.5, 0.2], the clearance 0.3 m (agent radius 0).
    assert slot[1] == pytest.approx(0.3 / L, abs=1e-12)
    np.testing.assert_allclose(slot[2:4], [0.3 / L, 0.0], atol=1e-12)
    np.testing.assert_allclose(slot[4:6], [0.4 / L, 0.0], atol=1e-15)
    np.testing.assert_allclose(slot[6:8], [0.0, 0.5 / S], atol=1e-15)
    np.testing.assert_allclose(slot[8:10], [0.1 / L, 0.2 / L], atol=1e-15)
    np.testing.assert_allclose(slot[10:14], [1, 0, 0, 1], atol=1e-15)
    np.testing.assert_array_equal(obs[19:], np.zeros(14))  # one obstacle only
    obs, *_ = env.step((0.0, 0.0))
    w = cavf.World.builtin("moving_ellipse")
    assert obs[4] == w.dt / w.duration


def test_every_observation_lies_in_the_box():
    env = CavfEnv(spec={"dimension": 2})
    rng = np.random.default_rng(1)
    for episode in range(3):
        obs, _ = env.reset(seed=episode)
        for _ in range(300):
            assert env.observation_space.contains(obs)
            obs, _, term, trunc, _ = env.step(rng.uniform(-1, 1, 2))
            if term or trunc:
                break


def test_actions_are_clipped_and_the_clipping_reported():
    a, b = CavfEnv("moving_ellipse"), CavfEnv("moving_ellipse")
    a.reset(), b.reset()
    oa, *_, ia = a.step([5.0, -3.0])
    ob, *_, ib = b.step([1.0, -1.0])
    assert ia["action_clipped"] and not ib["action_clipped"]
    np.testing.assert_array_equal(oa, ob)
    np.testing.assert_array_equal(a.inputs(), [[10.0, -10.0]])


def test_a_bounded_input_is_saturated_to_its_norm():
    env = CavfEnv("constrained_input")  # max_input 1 m/s² on ‖u‖
    env.reset()
    *_, info = env.step([1.0, 1.0])
    assert info["action_clipped"]
    assert np.linalg.norm(env.inputs()[0]) == pytest.approx(1.0, rel=1e-15)
    *_, info = env.step([0.6, 0.0])
    assert not info["action_clipped"]
    np.testing.assert_array_equal(env.inputs()[1], [0.6, 0.0])


def test_steps_match_a_native_run_with_the_same_inputs():
    w = cavf.World.builtin("moving_ellipse")
    native = cavf.run(w)
    # A power of two: u / bound · bound is u exactly.
    bound = 2.0 ** np.ceil(np.log2(np.abs(native.control).max()))
    env = CavfEnv(w, action_bound=bound)
    env.reset()
    for k in range(native.t.shape[0] - 1):
        obs, reward, term, trunc, info = env.step(native.control[k] / bound)
        assert not info["action_clipped"]
        assert info["clearance"] == native.clearance[k + 1]
        if term or trunc:
            break
    np.testing.assert_array_equal(env.inputs(), native.control[: k + 1])
    assert term and info["end"] == "goal" and reward > 0.9
    rep = env.report()
    assert rep["verdict"] == "pass" and rep["time_to_goal"] == native.report["time_to_goal"]
    with pytest.raises(RuntimeError, match="reset"):
        env.step((0.0, 0.0))


def test_a_collision_terminates_with_the_findings_in_info():
    env = CavfEnv("single_ellipse")
    env.reset()
    for _ in range(2000):
        obs, reward, term, trunc, info = env.step((1.0, 0.5))  # straight at the ellipse
        if term or trunc:
            break
    assert term and not trunc
    assert info["collision"] and info["contact_intervals"] > 0
    assert reward < 0
    assert env.report()["first_contact"] is not None


def test_the_duration_truncates():
    d = cavf.World.builtin("moving_ellipse").to_dict()
    d["time"]["duration"] = 0.05
    env = CavfEnv(cavf.World.from_dict(d))
    env.reset()
    flags = [env.step([0.0, 0.0])[2:4] for _ in range(5)]
    assert flags == [(False, False)] * 4 + [(False, True)]
    assert env.report()["failures"][0].startswith("timeout")


def test_seeding_follows_gymnasium():
    env = CavfEnv(spec={"dimension": 2})
    oa, a = env.reset(seed=7)
    ob, b = env.reset(seed=7)
    oc, c = env.reset(seed=8)
    assert a == b and a["world_seed"] != c["world_seed"]
    np.testing.assert_array_equal(oa, ob)
    # Without a seed, reset continues the RNG: the next world differs from the first.
    _, d = env.reset(seed=7)
    _, e = env.reset()
    assert e["world_seed"] != d["world_seed"]
    _, f = env.reset(options={"world_seed": 42})
    assert f["world"] == cavf.generate({"dimension": 2}, 42).name == "campaign-2d-42"
    assert f["world_seed"] == 42


def test_pickle_and_deepcopy_continue_the_same_episode():
    env = CavfEnv(spec={"dimension": 2})
    env.reset(seed=3)
    rng = np.random.default_rng(0)
    for _ in range(25):
        env.step(rng.uniform(-1, 1, 2))
    for clone in (pickle.loads(pickle.dumps(env)), copy.deepcopy(env)):
        np.testing.assert_array_equal(clone.inputs(), env.inputs())
        a = rng.uniform(-1, 1, 2)
        o1, r1, *_ = copy.deepcopy(env).step(a)
        o2, r2, *_ = clone.step(a)
        np.testing.assert_array_equal(o1, o2)
        assert r1 == r2
        assert clone.report()["steps"] == 26
        # The RNG is carried: the next worlds drawn are the same.
        assert copy.deepcopy(env).reset()[1] == clone.reset()[1]
    fresh = pickle.loads(pickle.dumps(CavfEnv("moving_ellipse")))
    assert fresh.reset()[1]["world"] == "moving_ellipse"


def test_registration_makes_the_env_by_id():
    env = gym.make(ENV_ID, source="moving_ellipse", k=1)
    assert isinstance(env.unwrapped, CavfEnv)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (5 + 14,)
    default = gym.make(ENV_ID)  # the default 2D campaign spec
    _, info = default.reset(seed=1)
    assert info["world"].startswith("campaign-2d-")


def test_bad_arguments():
    with pytest.raises(ValueError, match="not both"):
        CavfEnv("moving_ellipse", spec={"dimension": 2})
    with pytest.raises(ValueError, match="render_mode"):
        CavfEnv("moving_ellipse", render_mode="human3d")
    with pytest.raises(ValueError, match="action_bound"):
        CavfEnv("moving_ellipse", action_bound=-1.0)
    with pytest.raises(ValueError, match="backend"):
        CavfEnv("moving_ellipse", backend="bullet")
    env = CavfEnv("moving_ellipse")
    with pytest.raises(RuntimeError, match="reset"):
        env.step([0.0, 0.0])
    env.reset()
    with pytest.raises(ValueError, match="expected 2"):
        env.step([1.0, 2.0, 3.0])

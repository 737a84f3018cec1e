"""cavf.gym.CavfVectorEnv: a Gymnasium VectorEnv stepped in Rust, equal step for step to
Gymnasium's SyncVectorEnv of CavfEnv (next-step autoreset included), whatever the number of
threads; seeding, the certificate switch, make_vec and errors."""

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")
from gymnasium.vector import AutoresetMode, SyncVectorEnv  # noqa: E402

import cavf  # noqa: E402
from cavf.gym import ENV_ID, CavfEnv, CavfVectorEnv  # noqa: E402


def short_world(duration=0.05):
    d = cavf.World.builtin("moving_ellipse").to_dict()
    d["time"]["duration"] = duration
    return cavf.World.from_dict(d)


def test_the_spaces_and_the_autoreset_mode():
    env = CavfVectorEnv(4, "moving_ellipse", k=2)
    assert env.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert env.single_observation_space == CavfEnv("moving_ellipse", k=2).observation_space
    assert env.observation_space.shape == (4, 5 + 2 * 14)
    assert env.action_space.shape == (4, 2)
    assert env.action_space.low.min() == -1.0 and env.action_space.high.max() == 1.0
    obs, info = env.reset(seed=0)
    assert obs.shape == (4, 33) and obs.dtype == np.float64
    assert env.observation_space.contains(obs)
    assert set(info) >= {"t", "clearance", "world_seed", "_t", "_clearance"}


@pytest.mark.parametrize("threads", [1, 2, 3])
def test_it_equals_a_sync_vector_env_of_cavf_env_step_for_step(threads):
    world = short_world(0.05)  # 5 steps: episodes end and autoreset within the test
    n = 5
    native = CavfVectorEnv(n, world, threads=threads)
    sync = SyncVectorEnv([lambda: CavfEnv(world) for _ in range(n)])
    assert sync.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    o1, _ = native.reset(seed=0)
    o2, _ = sync.reset(seed=0)
    np.testing.assert_array_equal(o1, o2)
    rng = np.random.default_rng(0)
    resets = 0
    for _ in range(17):
        a = rng.uniform(-1.5, 1.5, (n, 2))
        s1 = native.step(a)
        s2 = sync.step(a)
        for x, y in zip(s1[:4], s2[:4]):
            np.testing.assert_array_equal(x, y)
        stepped = ~s1[4]["autoreset"]  # an autoreset step's info is the reset's
        if stepped.any():
            np.testing.assert_array_equal(s1[4]["clearance"][stepped], s2[4]["clearance"][stepped])
        resets += int(s1[4]["autoreset"].sum())
    assert resets >= n  # every environment was reset at least once


def test_an_autoreset_step_ignores_the_action_and_restarts():
    env = CavfVectorEnv(2, short_world(0.02))
    first, _ = env.reset(seed=0)
    out = [env.step(np.full((2, 2), 0.5)) for _ in range(3)]
    assert list(out[1][3]) == [True, True]  # truncated at the end of the duration
    obs, reward, term, trunc, info = out[2]
    np.testing.assert_array_equal(obs, first)
    assert list(reward) == [0.0, 0.0] and not term.any() and not trunc.any()
    assert info["autoreset"].all() and (info["t"] == 0.0).all()


def test_seeding_draws_reproducible_distinct_worlds():
    env = CavfVectorEnv(3, spec={"dimension": 2})
    _, a = env.reset(seed=11)
    _, b = env.reset(seed=11)
    np.testing.assert_array_equal(a["world_seed"], b["world_seed"])
    assert len(set(a["world_seed"])) == 3
    _, c = env.reset(seed=[11, None, 5])
    assert c["world_seed"][0] == a["world_seed"][0]
    _, d = env.reset(options={"world_seeds": [42, 43, 44]})
    assert list(d["world_seed"]) == [42, 43, 44]
    single = CavfEnv(spec={"dimension": 2})
    o, _ = single.reset(options={"world_seed": 43})
    obs, _ = env.reset(options={"world_seeds": [42, 43, 44]})
    np.testing.assert_array_equal(obs[1], o)


def test_the_certificate_can_be_switched_off():
    on = CavfVectorEnv(1, "single_ellipse")
    off = CavfVectorEnv(1, "single_ellipse", certificate=False)
    on.reset(), off.reset()
    contacts_on = contacts_off = 0
    collided = False
    for _ in range(400):
        a = np.array([[1.0, 0.5]])
        r_on, r_off = on.step(a), off.step(a)
        np.testing.assert_array_equal(r_on[0], r_off[0])  # same states
        contacts_on += int(r_on[4]["contact_intervals"][0])
        contacts_off += int(r_off[4]["contact_intervals"][0])
        collided |= bool(r_off[4]["collision"][0])
        if r_on[2][0]:
            break
    assert contacts_on > 0 and contacts_off == 0
    assert collided  # a penetration at a sample is still found


def test_make_vec_uses_the_native_vector_env():
    env = gym.make_vec(ENV_ID, num_envs=3, vectorization_mode="vector_entry_point", source="walls")
    assert isinstance(env.unwrapped, CavfVectorEnv)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (3, 5 + 3 * 14)


def test_three_dimensional_worlds():
    env = CavfVectorEnv(2, "moving_ellipsoids", k=1)
    obs, _ = env.reset(seed=0)
    assert obs.shape == (2, 7 + 23)
    obs, *_ = env.step(np.zeros((2, 3)))
    assert env.observation_space.contains(obs)


def test_bad_arguments():
    with pytest.raises(ValueError, match="num_envs"):
        CavfVectorEnv(0, "moving_ellipse")
    env = CavfVectorEnv(2, "moving_ellipse")
    env.reset()
    with pytest.raises(ValueError, match="shape"):
        env.step(np.zeros((3, 2)))
    with pytest.raises(ValueError, match="seeds"):
        env.reset(seed=[1, 2, 3])

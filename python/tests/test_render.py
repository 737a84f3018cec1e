"""CavfEnv's render API: an "rgb_array" frame is the figure `cavf run --out` draws for the same
run, rasterised; frames follow the agent; "human" shows them with pygame or says what to
install."""

import csv
import pathlib
import subprocess
import sys
import warnings

import numpy as np
import pytest

gym = pytest.importorskip("gymnasium")

import cavf  # noqa: E402
from cavf import _cavf  # noqa: E402
from cavf.gym import CavfEnv  # noqa: E402


def controls(trajectory: pathlib.Path, dimension: int) -> np.ndarray:
    """The `u` columns of a trajectory.csv, parsed exactly (shortest round-trip decimals)."""
    with trajectory.open() as f:
        rows = list(csv.DictReader(f))
    axes = "xyz"[:dimension]
    return np.array([[float(r["u" + a]) for a in axes] for r in rows], dtype=np.float64)


@pytest.mark.parametrize("world, figure", [("moving_ellipse", "path.svg"), ("multi_ellipsoid", "projections.svg")])
def test_the_frame_of_a_run_is_the_cli_figure_rasterised(tmp_path, cli, world, figure):
    out = tmp_path / "cli"
    subprocess.run([cli, "run", world, "--out", str(out)], check=False, capture_output=True)
    svg = (out / figure).read_text()
    w = cavf.World.builtin(world)
    env = CavfEnv(w, render_mode="rgb_array")
    env.reset(seed=0)
    # The CLI run's inputs, applied as they are: the same run, step for step. (The last row's
    # input is the controller's at the final sample, never applied: the episode ends there.)
    env._core.replay(0, controls(out / "trajectory.csv", w.dimension)[:-1])
    assert env._core.ended
    assert env.render_svg() == svg
    frame = env.render()
    assert frame.dtype == np.uint8 and frame.ndim == 3 and frame.shape[2] == 3
    assert np.array_equal(frame, _cavf.rasterize_svg(svg))
    # Not a blank image: the path, the obstacles and the goal are drawn.
    assert (frame < 200).any(axis=2).mean() > 0.01


def test_frames_follow_the_agent():
    env = CavfEnv("moving_ellipse", render_mode="rgb_array")
    env.reset(seed=0)
    first = env.render()
    again = env.render()
    assert np.array_equal(first, again)  # rendering changes nothing
    frames = [first]
    for _ in range(3):
        for _ in range(40):
            env.step(np.array([1.0, 0.3]))
        frames.append(env.render())
    for a, b in zip(frames, frames[1:]):
        assert not np.array_equal(a, b)


def test_a_3d_frame_follows_the_agent():
    env = CavfEnv("multi_ellipsoid", render_mode="rgb_array")
    env.reset(seed=0)
    a = env.render()
    for _ in range(30):
        env.step(np.array([0.5, 0.5, 0.5]))
    assert not np.array_equal(a, env.render())


def test_render_before_reset_and_without_a_mode():
    env = CavfEnv("moving_ellipse", render_mode="rgb_array")
    with pytest.raises(gym.error.ResetNeeded):
        env.render()
    env = CavfEnv("moving_ellipse")
    env.reset(seed=0)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        assert env.render() is None
    assert any("render mode" in str(c.message) for c in caught)
    with pytest.raises(ValueError, match="render_mode"):
        CavfEnv("moving_ellipse", render_mode="ansi")


def test_check_env_with_rgb_array_has_no_warning():
    from gymnasium.utils.env_checker import check_env

    # Made by id: the checker then makes and checks the environment in every render mode.
    env = gym.make("cavf/Navigate-v0", source="moving_ellipse", render_mode="rgb_array").unwrapped
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        check_env(env)


def test_human_mode_without_pygame_says_what_to_install(monkeypatch):
    monkeypatch.setitem(sys.modules, "pygame", None)  # import pygame fails
    env = CavfEnv("moving_ellipse", render_mode="human")
    with pytest.raises(gym.error.DependencyNotInstalled, match="pip install pygame"):
        env.reset(seed=0)


def test_human_mode_shows_frames():
    pygame = pytest.importorskip("pygame")
    env = CavfEnv("moving_ellipse", render_mode="human")
    env.metadata = dict(env.metadata, render_fps=1000)
    env.reset(seed=0)
    env.step(np.array([1.0, 0.0]))
    shown = pygame.surfarray.array3d(pygame.display.get_surface()).transpose(1, 0, 2)
    assert np.array_equal(shown, env._core.render())
    assert env.render() is None
    env.close()
    assert not pygame.display.get_init()

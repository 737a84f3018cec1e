"""Result.write / cavf.run(out=...) write what `cavf run --out` writes, byte for byte (the
report's wall time aside), for the world's controller, a named controller and a Python
controller."""

import json
import pathlib
import pickle
import subprocess

import numpy as np
import pytest

import cavf


def files(d: pathlib.Path) -> dict:
    return {p.relative_to(d).as_posix(): p.read_bytes() for p in sorted(d.rglob("*")) if p.is_file()}


def without_wall_time(report: bytes) -> dict:
    r = json.loads(report)
    assert r.pop("wall_time_s") >= 0
    return r


def assert_same_files(a: dict, b: dict, names=None):
    names = sorted(a) if names is None else names
    for name in names:
        if name == "report.json":
            assert without_wall_time(a[name]) == without_wall_time(b[name]), name
        else:
            assert a[name] == b[name], f"{name} differs"


@pytest.mark.parametrize(
    "world, controller, backend",
    [("moving_ellipse", None, "rapier"), ("walls", "cbf", "ode"), ("multi_ellipsoid", None, "rapier")],
)
def test_write_equals_the_cli_output(tmp_path, cli, world, controller, backend):
    args = [cli, "run", world, "--backend", backend, "--out", str(tmp_path / "cli")]
    if controller:
        args += ["--controller", controller]
    subprocess.run(args, check=False, capture_output=True)
    r = cavf.run(world, controller, backend=backend, out=tmp_path / "py")
    a, b = files(tmp_path / "cli"), files(tmp_path / "py")
    assert sorted(a) == sorted(b) and "report.json" in a and "replay.html" in a
    assert_same_files(a, b)
    assert json.loads(b["report.json"])["verdict"] == r.verdict


def test_a_python_controller_gets_the_files_too(tmp_path, cli):
    w = cavf.World.builtin("moving_ellipse")
    subprocess.run([cli, "run", "moving_ellipse", "--out", str(tmp_path / "cli")], check=False, capture_output=True)
    r = cavf.run(w, cavf.native_controller(w))  # the world's CAVF, called back from Python
    r.write(tmp_path / "py")
    a, b = files(tmp_path / "cli"), files(tmp_path / "py")
    # A Python controller has no velocity field (no field.svg) and no diagnostics (no
    # diagnostics.csv). Its samples are the native run's, so the trajectory, the obstacles,
    # the report and the figures are the same.
    assert sorted(b) == sorted(set(a) - {"field.svg", "diagnostics.csv"})
    assert_same_files(a, b, ["world.json", "trajectory.csv", "obstacles.csv", "report.json",
                             "path.svg", "convergence.svg", "clearance.svg"])


def test_a_result_pickles_without_its_files():
    r = pickle.loads(pickle.dumps(cavf.run("moving_ellipse")))
    assert r.verdict == "pass"
    with pytest.raises(RuntimeError, match="no run"):
        r.write("unused")

"""cavf.evaluate: a controller at given states. Its numbers are the run's (the first step of a
run, every step of a stateless controller), the CLI's (`cavf field --csv`, same points, same
bits), and vectorised evaluation equals one state at a time."""

import csv
import json
import math
import pathlib
import subprocess

import numpy as np
import pytest

import cavf

HUBER = {"kind": "modulation", "variant": "huber"}
GOLDEN = pathlib.Path(__file__).resolve().parents[2] / "tests" / "data" / "huber" / "golden.json"


@pytest.mark.parametrize("controller", list(cavf.CONTROLLERS))
def test_the_first_step_of_a_run_is_the_evaluation_at_the_start(controller):
    world = cavf.World.builtin("moving_ellipse")
    r = cavf.run(world, controller)
    e = cavf.evaluate(world, controller, 0.0, r.position[0], r.velocity[0])
    assert e.error is None
    np.testing.assert_array_equal(e.u, r.control[0])
    assert set(e.diagnostics) <= set(r.diagnostics)
    for name, value in e.diagnostics.items():
        assert value == r.diagnostics[name][0], name


def test_a_stateless_controller_gives_the_run_at_every_step():
    world = cavf.World.builtin("moving_ellipse")
    r = cavf.run(world, "modulation")
    for k in range(0, len(r.t), 37):
        e = cavf.evaluate(world, "modulation", r.t[k], r.position[k], r.velocity[k])
        np.testing.assert_array_equal(e.u, r.control[k])
        assert e.diagnostics["vd_x"] == r.diagnostics["vd_x"][k]
        np.testing.assert_array_equal(e.field, [e.diagnostics["vd_x"], e.diagnostics["vd_y"]])


def test_arrays_of_states_equal_one_state_at_a_time():
    world = cavf.World.builtin("multi_ellipse")
    rng = np.random.default_rng(0)
    p = rng.uniform(0.0, 1.0, (50, 2))
    v = rng.uniform(-0.5, 0.5, (50, 2))
    for controller in ("cavf", HUBER, "cbf"):
        many = cavf.evaluate(world, controller, 0.3, p, v)
        assert many.u.shape == (50, 2)
        assert many.saturated.shape == (50,)
        for k in range(0, 50, 7):
            one = cavf.evaluate(world, controller, 0.3, p[k], v[k])
            if one.error is not None:
                assert many.error[k] == one.error
                continue
            np.testing.assert_array_equal(many.u[k], one.u)
            assert bool(many.saturated[k]) == one.saturated
            for name, value in one.diagnostics.items():
                assert many.diagnostics[name][k] == value or math.isnan(value)
            if one.field is None:
                assert many.field is None or np.isnan(many.field[k]).all()
            else:
                np.testing.assert_array_equal(many.field[k], one.field)


def test_fields_where_the_controller_has_one():
    world = cavf.World.builtin("single_ellipse")
    p = np.array([0.3, 0.25])
    assert cavf.evaluate(world, "cbf", 0.0, p).field is None
    assert cavf.evaluate(world, "apf", 0.0, p).field is None
    h = cavf.evaluate(world, "cavf", 0.0, p)
    np.testing.assert_array_equal(h.field, [h.diagnostics["h_x"], h.diagnostics["h_y"]])
    assert cavf.evaluate(world, HUBER, 0.0, p).field.shape == (2,)


def test_the_huber_variant_gives_the_library_golden_values():
    g = json.loads(GOLDEN.read_text())
    for case in g["cases"]:
        world = cavf.World.from_dict(case["world"])
        e = cavf.evaluate(world, case["controller"], case["time"], np.array(case["points"]))
        expected = np.array(case["modulated_velocity"])
        rel = np.linalg.norm(e.field - expected, axis=1) / np.linalg.norm(expected, axis=1)
        assert rel.max() <= 1e-9, case["name"]


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    return rows


@pytest.mark.parametrize("controller", ["cavf", json.dumps(HUBER), "cbf"])
def test_the_cli_csv_holds_the_same_numbers(cli, tmp_path, controller):
    out = tmp_path / "field.csv"
    subprocess.run(
        [cli, "field", "moving_ellipse", "--controller", controller, "--time", "0.7",
         "--grid", "6", "--velocity", "0.1,-0.3", "--csv", str(out)],
        check=True, capture_output=True,
    )
    rows = read_csv(out)
    assert len(rows) == 36
    p = np.array([[float(r["x"]), float(r["y"])] for r in rows])
    v = np.array([[float(r["vx"]), float(r["vy"])] for r in rows])
    np.testing.assert_array_equal(v, np.tile([0.1, -0.3], (36, 1)))
    c = json.loads(controller) if controller.startswith("{") else controller
    e = cavf.evaluate("moving_ellipse", c, 0.7, p, v)
    u = np.array([[float(r["ux"]), float(r["uy"])] for r in rows])
    np.testing.assert_array_equal(u, e.u)
    assert [r["saturated"] == "1" for r in rows] == list(e.saturated)
    if e.field is None:
        assert "field_x" not in rows[0]
    else:
        f = np.array([[float(r["field_x"]), float(r["field_y"])] for r in rows])
        np.testing.assert_array_equal(f, e.field)
    for name, column in e.diagnostics.items():
        np.testing.assert_array_equal([float(r[name]) for r in rows], column)
    errors = [r["error"] or None for r in rows]
    assert errors == (e.error or [None] * 36)


def test_bad_input_is_a_clear_error():
    world = cavf.World.builtin("single_ellipse")
    with pytest.raises(ValueError, match="shape"):
        cavf.evaluate(world, "cavf", 0.0, [0.1, 0.2, 0.3])
    with pytest.raises(ValueError, match="unknown controller"):
        cavf.evaluate(world, "nope", 0.0, [0.1, 0.2])
    with pytest.raises(ValueError, match="rho"):
        cavf.evaluate(world, {"kind": "modulation", "rho": -1.0}, 0.0, [0.1, 0.2])
    with pytest.raises(ValueError, match="finite"):
        cavf.evaluate(world, "cavf", float("nan"), [0.1, 0.2])
    with pytest.raises(ValueError, match="finite"):
        cavf.evaluate(world, "cavf", 0.0, [float("inf"), 0.2])
    with pytest.raises(ValueError, match="move with the run"):
        cavf.evaluate("crowd_corridor", "cavf", 0.0, [0.1, 0.2])

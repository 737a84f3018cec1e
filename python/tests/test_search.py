"""The search space, the robustness signal and the falsifier from Python, and PSY-TaLiRo driving
cavf on the same space."""

import json
import pathlib
import subprocess

import pytest

import cavf


def first_points(spec, count):
    """Deterministic points of the cube: a low-discrepancy (Kronecker) sequence."""
    d = spec.dimension
    alphas = [((k + 1) * 0.6180339887498949) % 1.0 for k in range(d)]
    return [[((i + 1) * a) % 1.0 for a in alphas] for i in range(count)]


def test_a_spec_has_a_dimension_and_maps_points_to_worlds_deterministically():
    spec = cavf.Spec()
    assert spec.dimension == len(spec.layout()) > 0
    worlds = 0
    for z in first_points(spec, 30):
        try:
            w = spec.world(z)
        except cavf.InfeasiblePointError as e:
            assert e.distance > 0 and e.violations
            continue
        worlds += 1
        assert w == spec.world(z)
        assert w.dimension == 2
    assert worlds > 0


def test_almost_every_point_of_the_default_spec_is_a_world():
    # Each element takes the first of its candidates that fits (docs/search.md, "Candidates").
    spec = cavf.Spec()
    feasible = 0
    for z in first_points(spec, 100):
        try:
            spec.world(z)
            feasible += 1
        except cavf.InfeasiblePointError:
            pass
    assert feasible >= 95


def test_points_that_are_not_points_of_the_space_are_value_errors():
    spec = cavf.Spec()
    d = spec.dimension
    with pytest.raises(ValueError, match="dimension"):
        spec.world([0.5] * (d + 1))
    with pytest.raises(ValueError, match=r"outside \[0, 1\]"):
        spec.world([0.5] * (d - 1) + [1.5])
    with pytest.raises(TypeError):
        cavf.Spec(3.0)


def test_a_crowdnav_spec_has_no_search_space():
    # The CrowdNav scene is not the generator the space describes (docs/search.md).
    path = pathlib.Path(__file__).resolve().parents[2] / "specs" / "crowdnav_2d.json"
    with pytest.raises(ValueError, match="crowdnav"):
        cavf.Spec(json.loads(path.read_text()))
    with pytest.raises(ValueError, match="crowdnav"):
        cavf.Spec(path)


def test_the_worlds_are_the_clis(cli, tmp_path):
    spec = cavf.Spec()
    for z in first_points(spec, 10):
        text = ",".join(repr(x) for x in z)
        r = subprocess.run([cli, "campaign", "--print-world", text], capture_output=True, text=True)
        try:
            w = spec.world(z)
        except cavf.InfeasiblePointError:
            assert r.returncode == 1
            continue
        assert r.returncode == 0, r.stderr
        assert cavf.World.from_json(r.stdout) == w


def test_robustness_is_the_certified_clearance_of_a_clear_run():
    r = cavf.robustness("moving_ellipse", controller="cavf")
    assert r.outcome == "clear" and not r.falsified
    assert r.verdict == "pass"
    assert r.certified_min_clearance is not None and r.certified_min_clearance > 0
    assert r.robustness == r.certified_min_clearance
    assert r.report["world"] == "moving_ellipse"


def test_spec_robustness_is_the_robustness_of_the_points_world():
    spec = cavf.Spec()
    seen = set()
    for z in first_points(spec, 12):
        r = spec.robustness(z, controller="cavf")
        seen.add(r.outcome)
        if r.outcome == "infeasible":
            assert r.robustness > spec.clearance_cap and r.report is None
            continue
        w = cavf.robustness(spec.world(z), controller="cavf")
        assert w.outcome == r.outcome
        assert w.certified_min_clearance == r.certified_min_clearance
        if r.outcome == "contact":
            assert r.robustness < 0 and r.falsified
        if r.outcome == "clear":
            assert r.robustness == min(r.certified_min_clearance, spec.clearance_cap)
    assert seen <= {"contact", "clear", "undecided", "error", "infeasible"}


def test_psytaliro_drives_cavf_on_the_same_space():
    import staliro
    from staliro.optimizers import UniformRandom

    spec = cavf.Spec()
    names = [f"z{i}" for i in range(spec.dimension)]
    options = staliro.TestOptions(
        runs=1, iterations=8, seed=3, static_inputs={n: (0.0, 1.0) for n in names}
    )

    @staliro.costfunc
    def cost(inputs):
        z = [inputs.static[n] for n in names]
        r = spec.robustness(z, controller="cavf")
        return staliro.Result(r.robustness, r.outcome)

    (run,) = staliro.staliro(cost, UniformRandom(), options)
    assert len(run.evaluations) == 8
    for e in run.evaluations:
        z = [e.inputs.static[n] for n in names]
        again = spec.robustness(z, controller="cavf")
        assert (again.robustness, again.outcome) == (e.cost, e.extra)

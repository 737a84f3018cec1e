//! The modulation against Huber's own library: the first-order modulated velocity `v_d(t, P)`
//! of `{"kind": "modulation", "variant": "huber"}` equals the golden values computed with
//! `hubernikus/dynamic_obstacle_avoidance` at commit
//! aa747671326d3f7d66dfe10dddf3bd12ae5e86e7 (with `hubernikus/various_tools` at
//! 8163fb95c3a55f9c1521e6fbfb3d7c072a2aba63) by `tests/data/huber/make_golden.py`, to 1e-9
//! relative, at 960 points around one static ellipse, one translating and rotating ellipse,
//! three ellipses (one moving) and two ellipses with the tail effect and `ρ = 2`. KZB's form
//! (the default variant) is measured against the same numbers, and must differ: the two
//! variants are not the same law.

use cavf::controllers::ControllerParams;
use cavf::run::evaluate::{evaluate, evaluate_table};
use cavf::world::{AnyWorld, parse_world};
use nalgebra::Vector2;
use serde_json::Value;

const LIBRARY_COMMIT: &str = "aa747671326d3f7d66dfe10dddf3bd12ae5e86e7";
const TOLERANCE: f64 = 1e-9;

fn golden() -> Value {
    let text = include_str!("data/huber/golden.json");
    serde_json::from_str(text).expect("golden.json parses")
}

fn vectors(v: &Value) -> Vec<Vector2<f64>> {
    v.as_array()
        .unwrap()
        .iter()
        .map(|p| Vector2::new(p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
        .collect()
}

/// The case's world with its controller section (`variant` replaced by `variant`).
fn world_of(case: &Value, variant: &str) -> AnyWorld {
    let mut w = case["world"].clone();
    let mut c = case["controller"].clone();
    c["variant"] = Value::from(variant);
    w["controller"] = c;
    let name = case["name"].as_str().unwrap();
    parse_world(name, &w.to_string())
        .and_then(|f| f.validate(name))
        .unwrap_or_else(|e| panic!("{name}: {e}"))
}

/// The largest relative deviation `‖v − v_lib‖ / ‖v_lib‖` of `variant` over the case's points,
/// with the point where it occurs.
fn deviation(case: &Value, variant: &str) -> (f64, usize) {
    let AnyWorld::Two(w) = world_of(case, variant) else {
        panic!("the golden cases are 2D")
    };
    let t = case["time"].as_f64().unwrap();
    let points = vectors(&case["points"]);
    let expected = vectors(&case["modulated_velocity"]);
    let states: Vec<_> = points.iter().map(|p| (*p, Vector2::zeros())).collect();
    let got = evaluate(&w, t, &states).unwrap();
    let mut worst = (0.0, 0);
    for (k, (e, g)) in expected.iter().zip(&got).enumerate() {
        let v = g.field.expect("the modulation has a velocity field");
        let rel = (v - e).norm() / e.norm();
        assert!(rel.is_finite(), "{}: point {k}", case["name"]);
        if rel > worst.0 {
            worst = (rel, k);
        }
    }
    worst
}

#[test]
fn the_golden_values_come_from_the_pinned_commit_and_cover_the_cases() {
    let g = golden();
    assert_eq!(g["library_commit"], LIBRARY_COMMIT);
    let cases = g["cases"].as_array().unwrap();
    let names: Vec<&str> = cases.iter().map(|c| c["name"].as_str().unwrap()).collect();
    assert_eq!(
        names,
        [
            "static_ellipse",
            "moving_ellipse",
            "three_ellipses",
            "two_ellipses_tail"
        ]
    );
    for c in cases {
        assert!(c["points"].as_array().unwrap().len() >= 200);
    }
}

#[test]
fn the_huber_variant_reproduces_the_library_to_1e_9() {
    for case in golden()["cases"].as_array().unwrap() {
        let (worst, k) = deviation(case, "huber");
        println!("{}: max relative deviation {worst:.2e}", case["name"]);
        assert!(
            worst <= TOLERANCE,
            "{}: point {k} deviates by {worst:e}",
            case["name"]
        );
    }
}

#[test]
fn the_kzb_variant_is_a_different_law() {
    for case in golden()["cases"].as_array().unwrap() {
        let (worst, _) = deviation(case, "kzb");
        println!("{}: KZB's max relative deviation {worst:.2e}", case["name"]);
        assert!(worst > 0.1, "{}: {worst:e}", case["name"]);
    }
}

#[test]
fn the_variant_is_read_from_the_controller_section() {
    let p: ControllerParams =
        serde_json::from_str(r#"{"kind": "modulation", "variant": "huber"}"#).unwrap();
    let ControllerParams::Modulation(m) = p else {
        panic!("{p:?}")
    };
    use cavf::controllers::modulation::ModulationVariant;
    assert_eq!(m.variant, ModulationVariant::Huber);
    let p: ControllerParams = serde_json::from_str(r#"{"kind": "modulation"}"#).unwrap();
    let ControllerParams::Modulation(m) = p else {
        panic!("{p:?}")
    };
    assert_eq!(m.variant, ModulationVariant::Kzb);
    let bad = serde_json::from_str::<ControllerParams>(r#"{"kind": "modulation", "variant": "x"}"#);
    assert!(bad.is_err());
}

/// The flat table (Python's and the CLI's form) holds the same field as the typed evaluation,
/// and the modulation's `vd_x`, `vd_y` diagnostics are that field.
#[test]
fn the_table_and_the_diagnostics_carry_the_same_velocity() {
    let case = &golden()["cases"][1];
    let world = world_of(case, "huber");
    let t = case["time"].as_f64().unwrap();
    let points = vectors(&case["points"]);
    let positions: Vec<f64> = points.iter().flat_map(|p| [p.x, p.y]).collect();
    let velocities: Vec<f64> = points.iter().flat_map(|_| [0.1, -0.2]).collect();
    let table = evaluate_table(&world, t, &positions, &velocities).unwrap();
    let field = table.field.as_ref().unwrap();
    for k in 0..table.len() {
        assert_eq!(table.errors[k], None);
        assert_eq!(table.diagnostic(k, "vd_x"), Some(field[2 * k]));
        assert_eq!(table.diagnostic(k, "vd_y"), Some(field[2 * k + 1]));
    }
}

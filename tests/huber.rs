//! The modulation against Huber's own library: the first-order modulated velocity `v_d(t, P)`
//! of `{"kind": "modulation", "variant": "huber"}` equals the golden values computed with
//! `hubernikus/dynamic_obstacle_avoidance` at commit
//! aa747671326d3f7d66dfe10dddf3bd12ae5e86e7 (with `hubernikus/various_tools` at
//! 8163fb95c3a55f9c1521e6fbfb3d7c072a2aba63) by `tests/data/huber/make_golden.py`, to 1e-9
//! relative, at 1,200 points around one static ellipse, one translating and rotating ellipse,
//! three ellipses (one moving), two ellipses with the tail effect and `ρ = 2`, and two
//! ellipsoids in 3D (one translating and rotating). KZB's form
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

/// The rows of a JSON array of vectors, flattened (row-major), and their length.
fn flat(v: &Value) -> (Vec<f64>, usize) {
    let rows = v.as_array().unwrap();
    let d = rows[0].as_array().unwrap().len();
    let data = rows
        .iter()
        .flat_map(|r| r.as_array().unwrap().iter().map(|x| x.as_f64().unwrap()))
        .collect();
    (data, d)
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

/// The largest relative deviation `‖v − v_lib‖ / ‖v_lib‖` of `variant`'s velocity field over
/// the case's points (at rest), with the point where it occurs.
fn deviation(case: &Value, variant: &str) -> (f64, usize) {
    let world = world_of(case, variant);
    let t = case["time"].as_f64().unwrap();
    let (points, d) = flat(&case["points"]);
    let (expected, _) = flat(&case["modulated_velocity"]);
    let table = evaluate_table(&world, t, &points, &vec![0.0; points.len()]).unwrap();
    let field = table.field.expect("the modulation has a velocity field");
    let mut worst = (0.0, 0);
    for (k, (e, g)) in expected.chunks(d).zip(field.chunks(d)).enumerate() {
        let diff: f64 = e
            .iter()
            .zip(g)
            .map(|(a, b)| (a - b).powi(2))
            .sum::<f64>()
            .sqrt();
        let norm: f64 = e.iter().map(|a| a * a).sum::<f64>().sqrt();
        let rel = diff / norm;
        assert!(rel.is_finite(), "{}: point {k}", case["name"]);
        if rel > worst.0 {
            worst = (rel, k);
        }
    }
    worst
}

/// The typed evaluation and the flat table agree (2D case).
#[test]
fn the_typed_evaluation_is_the_table() {
    let case = &golden()["cases"][0];
    let AnyWorld::Two(w) = world_of(case, "huber") else {
        panic!("2D")
    };
    let points = vectors(&case["points"]);
    let states: Vec<_> = points.iter().map(|p| (*p, Vector2::zeros())).collect();
    let typed = evaluate(&w, 0.0, &states).unwrap();
    let (flat_points, _) = flat(&case["points"]);
    let zeros = vec![0.0; flat_points.len()];
    let table = evaluate_table(&AnyWorld::Two(w), 0.0, &flat_points, &zeros).unwrap();
    let field = table.field.unwrap();
    for (k, e) in typed.iter().enumerate() {
        let v = e.field.unwrap();
        assert_eq!([v.x, v.y], [field[2 * k], field[2 * k + 1]]);
        assert_eq!(
            e.output.as_ref().unwrap().u.as_slice(),
            &table.u[2 * k..2 * k + 2]
        );
    }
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
            "two_ellipses_tail",
            "two_ellipsoids_3d"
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

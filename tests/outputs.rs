//! Outputs: trajectory CSV, report JSON, SVG figures, exact projected outlines, and
//! whole-or-nothing writes.

use std::path::Path;

use cavf::geometry::Obstacle;
use cavf::geometry::orientation::{rotation_2d, rotation_3d, skew_2d, skew_3d};
use cavf::output::{
    FieldView, OutputError, Report, Sample, Scene, Verdict, plot_convergence, plot_field_2d,
    plot_path_2d, plot_projections_3d, projected_outline, projected_shape, snapshot_times,
    trajectory_header, write_atomically, write_report, write_trajectory,
};
use nalgebra::{SVector, Vector2, Vector3};
use proptest::prelude::*;

/// A made-up but plausible trajectory: a curve from `a` to `b`.
fn samples<const D: usize>(a: SVector<f64, D>, b: SVector<f64, D>, n: usize) -> Vec<Sample<D>> {
    (0..n)
        .map(|k| {
            let s = k as f64 / (n - 1) as f64;
            let mut bend = SVector::<f64, D>::zeros();
            bend[1] = 0.3 * (std::f64::consts::PI * s).sin();
            Sample {
                t: 0.01 * k as f64,
                position: a + (b - a) * s + bend,
                velocity: (b - a) * (1.0 - s),
                control: (b - a) * (-0.5 + s * s),
                clearance: 0.2 - 0.1 * s,
            }
        })
        .collect()
}

fn files_in(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    v.sort();
    v
}

#[test]
fn trajectory_csv_has_the_exact_header_and_one_row_per_sample() {
    let dir = tempfile::tempdir().unwrap();
    let p2 = dir.path().join("trajectory2.csv");
    let mut s2 = samples(Vector2::new(0.0, 0.25), Vector2::new(1.0, 0.75), 501);
    s2[7].clearance = f64::INFINITY;
    s2[9].position.x = 1.0e-300;
    write_trajectory(&p2, &s2).unwrap();
    let text = std::fs::read_to_string(&p2).unwrap();
    assert_eq!(
        text.lines().next().unwrap(),
        "t,px,py,vx,vy,ux,uy,clearance"
    );
    assert_eq!(text.lines().count(), s2.len() + 1);

    // Every number reads back bit for bit.
    let mut reader = csv::Reader::from_path(&p2).unwrap();
    for (record, s) in reader.records().zip(&s2) {
        let r: Vec<f64> = record.unwrap().iter().map(|x| x.parse().unwrap()).collect();
        let expected = [
            s.t,
            s.position.x,
            s.position.y,
            s.velocity.x,
            s.velocity.y,
            s.control.x,
            s.control.y,
            s.clearance,
        ];
        assert_eq!(r.len(), 8);
        for (a, b) in r.iter().zip(expected) {
            assert_eq!(a.to_bits(), b.to_bits());
        }
    }

    let p3 = dir.path().join("trajectory3.csv");
    let s3 = samples(
        Vector3::new(-10.0, 0.0, 0.0),
        Vector3::new(10.0, 0.0, 0.0),
        37,
    );
    write_trajectory(&p3, &s3).unwrap();
    let text = std::fs::read_to_string(&p3).unwrap();
    assert_eq!(
        text.lines().next().unwrap(),
        "t,px,py,pz,vx,vy,vz,ux,uy,uz,clearance"
    );
    assert_eq!(text.lines().count(), s3.len() + 1);
    assert!(text.lines().skip(1).all(|l| l.split(',').count() == 11));
    assert_eq!(trajectory_header(4), None);
}

#[test]
fn a_nan_sample_is_refused_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("trajectory.csv");
    std::fs::write(&path, "old content\n").unwrap();
    let mut s = samples(Vector2::new(0.0, 0.0), Vector2::new(1.0, 1.0), 20);
    s[13].velocity.y = f64::NAN;
    let err = write_trajectory(&path, &s).unwrap_err();
    assert!(matches!(err, OutputError::NonFinite { .. }), "{err}");
    assert!(
        err.to_string().contains("row 13") && err.to_string().contains("vy"),
        "{err}"
    );
    assert_eq!(
        std::fs::read_to_string(&path).unwrap(),
        "old content\n",
        "the old file was changed"
    );
    assert_eq!(files_in(dir.path()), vec!["trajectory.csv"]);
}

#[test]
fn a_failing_writer_leaves_nothing_behind() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("out.txt");
    let result = write_atomically(&path, |w| {
        w.write_all(b"half of the content").unwrap();
        Err(OutputError::BadInput {
            path: path.clone(),
            message: "the writer failed".into(),
        })
    });
    assert!(result.is_err());
    assert!(
        files_in(dir.path()).is_empty(),
        "left behind: {:?}",
        files_in(dir.path())
    );

    // A directory that does not exist: an error naming the file, nothing created.
    let missing = dir.path().join("no/such/dir/report.json");
    let err = write_report(&missing, &report()).unwrap_err();
    assert!(matches!(err, OutputError::Io { .. }));
    assert!(err.to_string().contains("report.json"));
    assert!(files_in(dir.path()).is_empty());

    // A successful write replaces the file whole and leaves no temporary file.
    std::fs::write(&path, "old").unwrap();
    write_atomically(&path, |w| {
        w.write_all(b"new").map_err(|source| OutputError::Io {
            path: path.clone(),
            source,
        })
    })
    .unwrap();
    assert_eq!(std::fs::read_to_string(&path).unwrap(), "new");
    assert_eq!(files_in(dir.path()), vec!["out.txt"]);
}

fn report() -> Report {
    Report {
        world: "single_ellipse".into(),
        dimension: 2,
        backend: "rapier".into(),
        perception: None,
        steps: 500,
        dt: 0.01,
        duration: 5.0,
        reached_goal: true,
        time_to_goal: Some(4.21),
        final_distance: 0.004,
        final_speed: 0.0,
        final_approach_speed: 0.0,
        min_clearance: Some(0.031),
        min_clearance_obstacle: Some("e1".into()),
        penetration_steps: 0,
        max_penetration_depth: 0.0,
        first_penetration_time: None,
        certified_min_clearance: Some(0.029),
        certified_min_clearance_obstacle: Some("e1".into()),
        certified_path: Some("segment".into()),
        certified_intervals: 500,
        contact_intervals: 0,
        undecided_intervals: 0,
        first_contact: None,
        bounds_intervals: 0,
        certificate_evaluations: 0,
        left_bounds_steps: 0,
        closest_point_max_discrepancy: Some(2.0e-12),
        closest_point_violations: 0,
        rapier_intersection_steps: Some(0),
        rapier_oracle_disagreement_steps: Some(0),
        numerical_failure: None,
        max_input_norm: 2.7,
        saturated_steps: 0,
        path_length: 1.3,
        social: None,
        wall_time_s: 0.05,
        verdict: Verdict::Pass,
        failures: vec![],
    }
}

const REQUIRED_KEYS: [&str; 27] = [
    "world",
    "dimension",
    "backend",
    "steps",
    "dt",
    "reached_goal",
    "time_to_goal",
    "final_distance",
    "min_clearance",
    "min_clearance_obstacle",
    "penetration_steps",
    "max_penetration_depth",
    "first_penetration_time",
    "certified_min_clearance",
    "contact_intervals",
    "undecided_intervals",
    "first_contact",
    "bounds_intervals",
    "left_bounds_steps",
    "closest_point_max_discrepancy",
    "rapier_intersection_steps",
    "max_input_norm",
    "saturated_steps",
    "path_length",
    "wall_time_s",
    "verdict",
    "failures",
];

#[test]
fn report_round_trips_and_has_every_required_key() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("report.json");
    let mut r = report();
    r.judge(1e-9);
    assert_eq!(r.verdict, Verdict::Pass);
    write_report(&path, &r).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    for key in REQUIRED_KEYS {
        assert!(value.get(key).is_some(), "report.json lacks {key}");
    }
    assert_eq!(value["verdict"], "pass");
    assert!(value["first_penetration_time"].is_null());
    let back: Report = serde_json::from_str(&text).unwrap();
    assert_eq!(back, r);
}

#[test]
fn judge_applies_the_pass_criteria() {
    let mut r = report();
    r.reached_goal = false;
    r.time_to_goal = None;
    r.penetration_steps = 3;
    r.max_penetration_depth = 0.002;
    r.first_penetration_time = Some(1.5);
    r.contact_intervals = 2;
    r.first_contact = Some(cavf::output::FirstContact {
        time: 1.495,
        obstacle: "e1".into(),
        depth: 0.001,
        class: Some("active".into()),
        avoidable: "not checked".into(),
    });
    r.undecided_intervals = 1;
    r.bounds_intervals = 1;
    r.left_bounds_steps = 2;
    r.closest_point_max_discrepancy = Some(1e-6);
    r.failures.push("numerical failure".into());
    r.judge(1e-9);
    assert_eq!(r.verdict, Verdict::Fail);
    assert_eq!(r.failures.len(), 8, "{:?}", r.failures);
    assert_eq!(r.failures[0], "numerical failure");
    assert!(r.failures[1].contains("did not reach the goal"));
    assert!(r.failures[2].contains("penetration on 3 steps"));
    assert!(r.failures[3].contains("certified contact on 2 step intervals"));
    assert!(r.failures[3].contains("e1 at t = 1.495"));
    assert!(r.failures[4].contains("1 step intervals undecided"));
    assert!(r.failures[5].contains("not certified inside the bounds"));
    assert!(r.failures[6].contains("outside the bounds on 2 steps"));
    assert!(r.failures[7].contains("closest-point"));
    assert_eq!(serde_json::to_value(r.verdict).unwrap(), "fail");

    // Rapier's own intersection count alone does not fail a run (the oracle judges).
    let mut r = report();
    r.rapier_intersection_steps = Some(4);
    r.judge(1e-9);
    assert_eq!(r.verdict, Verdict::Pass);
}

#[test]
fn a_non_finite_report_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("report.json");
    let mut r = report();
    r.min_clearance = Some(f64::NAN);
    let err = write_report(&path, &r).unwrap_err();
    assert!(err.to_string().contains("min_clearance"), "{err}");
    assert!(files_in(dir.path()).is_empty());
}

/// A minimal well-formedness check: the document is one `<svg>` element, every tag is closed
/// in order, and it contains drawn shapes and text.
fn check_svg(path: &Path) -> String {
    let text = std::fs::read_to_string(path).unwrap();
    assert!(text.len() > 1000, "{} is too small", path.display());
    let body = text.trim_start_matches(|c: char| c != '<');
    let body = if body.starts_with("<?xml") {
        &body[body.find("?>").unwrap() + 2..]
    } else {
        body
    };
    assert!(
        body.trim_start().starts_with("<svg"),
        "does not start with <svg"
    );
    assert!(
        text.trim_end().ends_with("</svg>"),
        "does not end with </svg>"
    );
    let mut stack: Vec<String> = Vec::new();
    let mut rest = body;
    while let Some(open) = rest.find('<') {
        let close = rest[open..].find('>').expect("unterminated tag") + open;
        let tag = &rest[open + 1..close];
        assert!(!tag.contains('<'), "'<' inside a tag: {tag}");
        if let Some(name) = tag.strip_prefix('/') {
            assert_eq!(
                stack.pop().as_deref(),
                Some(name.trim()),
                "mismatched </{name}>"
            );
        } else if !tag.ends_with('/') && !tag.starts_with('!') && !tag.starts_with('?') {
            stack.push(tag.split_whitespace().next().unwrap().to_string());
        }
        rest = &rest[close + 1..];
    }
    assert!(stack.is_empty(), "unclosed tags: {stack:?}");
    let shapes: String = text
        .split("</text>")
        .map(|part| part.split("<text").next().unwrap())
        .collect();
    assert!(
        !shapes.contains("NaN") && !shapes.contains("inf"),
        "non-finite coordinates in the SVG"
    );
    assert!(text.contains("<text"), "no text (axes labels) in the SVG");
    assert!(
        text.contains("<polyline") || text.contains("<path"),
        "no lines in the SVG"
    );
    text
}

/// The trimmed contents of the `<text>` elements.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| Some(t[t.find('>')? + 1..t.find("</text>")?].trim().to_string()))
        .collect()
}

fn ellipse_2d(
    center: [f64; 2],
    semi: [f64; 2],
    theta: f64,
    velocity: [f64; 2],
    rate: [f64; 2],
    t_end: f64,
) -> Obstacle<2> {
    Obstacle::new(
        Vector2::from(center),
        Vector2::from(velocity),
        rotation_2d(theta),
        skew_2d(0.3),
        Vector2::from(semi),
        Vector2::from(rate),
        t_end,
    )
    .unwrap()
}

#[test]
fn figures_are_well_formed_svg_and_deterministic() {
    let dir = tempfile::tempdir().unwrap();
    let goal = Vector2::new(0.8, 0.6);
    let obstacles = [
        ellipse_2d([0.6, 0.2], [0.1, 0.05], 0.0, [0.0, 0.5], [0.06, 0.03], 5.0),
        Obstacle::fixed(
            Vector2::new(0.3, 0.5),
            rotation_2d(1.0),
            Vector2::new(0.05, 0.1),
        )
        .unwrap(),
    ];
    let scene = Scene {
        obstacles: &obstacles,
        goal,
        bounds: Some((Vector2::new(0.0, 0.0), Vector2::new(1.0, 1.0))),
    };
    let s2 = samples(Vector2::new(0.2, 0.2), goal, 500);
    let times = snapshot_times(5.0, 5);
    // Round times for legible labels: steps of 1, 2, 2.5 or 5 × 10ⁿ, then the end.
    assert_eq!(times, vec![0.0, 1.0, 2.0, 3.0, 4.0, 5.0]);
    assert_eq!(snapshot_times(2.99, 5), vec![0.0, 1.0, 2.0, 2.99]);
    assert_eq!(snapshot_times(11.93, 4), vec![0.0, 5.0, 11.93]);
    assert_eq!(snapshot_times(0.0, 5), vec![0.0]);

    let path_svg = dir.path().join("path.svg");
    plot_path_2d(&path_svg, "moving ellipse", &scene, &s2, &times, &[]).unwrap();
    let first = check_svg(&path_svg);
    let texts = svg_texts(&first);
    assert!(
        texts.iter().any(|t| t == "moving ellipse"),
        "no title in {texts:?}"
    );
    assert!(
        texts.iter().any(|t| t == "x [m]") && texts.iter().any(|t| t == "y [m]"),
        "no axis labels in {texts:?}"
    );
    assert!(
        texts.iter().filter(|t| t.parse::<f64>().is_ok()).count() >= 6,
        "no tick labels in {texts:?}"
    );
    assert!(
        first.contains("stroke-dasharray") || first.matches("<polyline").count() > 10,
        "no dashed snapshots"
    );
    plot_path_2d(&path_svg, "moving ellipse", &scene, &s2, &times, &[]).unwrap();
    assert_eq!(
        std::fs::read_to_string(&path_svg).unwrap(),
        first,
        "the figure is not deterministic"
    );

    let field_svg = dir.path().join("field.svg");
    let view = FieldView {
        t: 1.0,
        grid: 25,
        area: None,
    };
    plot_field_2d(
        &field_svg,
        "field at t = 1",
        &scene,
        |p| goal - p,
        &view,
        &s2,
    )
    .unwrap();
    let field = check_svg(&field_svg);
    assert!(field.matches("<polyline").count() > 200, "too few arrows");
    let zoom = FieldView {
        t: 0.0,
        grid: 10,
        area: Some((Vector2::new(0.0, 0.0), Vector2::new(0.5, 0.5))),
    };
    plot_field_2d(&field_svg, "zoom", &scene, |p| goal - p, &zoom, &[]).unwrap();
    check_svg(&field_svg);

    let conv_svg = dir.path().join("convergence.svg");
    plot_convergence(&conv_svg, "convergence", &s2, &goal, Some(1.0)).unwrap();
    check_svg(&conv_svg);

    let s3 = samples(
        Vector3::new(-10.0, 0.0, 0.0),
        Vector3::new(10.0, 0.0, 0.0),
        300,
    );
    let obstacles3 = [Obstacle::new(
        Vector3::new(-2.0, -2.0, -1.0),
        Vector3::new(0.0, 0.0, 1.0),
        rotation_3d([std::f64::consts::FRAC_PI_4, 0.0, 0.0]),
        skew_3d(Vector3::new(0.0, 0.1, 0.0)),
        Vector3::new(2.0, 1.0, 1.0),
        Vector3::new(0.15, 0.35, 0.35),
        15.0,
    )
    .unwrap()];
    let scene3 = Scene {
        obstacles: &obstacles3,
        goal: Vector3::new(10.0, 0.0, 0.0),
        bounds: None,
    };
    let proj_svg = dir.path().join("projections.svg");
    plot_projections_3d(
        &proj_svg,
        "growing ellipsoids",
        &scene3,
        &s3,
        &snapshot_times(15.0, 4),
        &[],
    )
    .unwrap();
    let proj = check_svg(&proj_svg);
    // Each panel is labelled with its two axes: x, y (xy), x, z (xz), y, z (yz).
    let labels: Vec<String> = svg_texts(&proj)
        .into_iter()
        .filter(|t| ["x [m]", "y [m]", "z [m]"].contains(&t.as_str()))
        .collect();
    assert_eq!(labels.len(), 6, "{labels:?}");
    assert_eq!(labels.iter().filter(|l| *l == "x [m]").count(), 2);
    assert_eq!(labels.iter().filter(|l| *l == "y [m]").count(), 2);
    assert_eq!(labels.iter().filter(|l| *l == "z [m]").count(), 2);
    let mut names = files_in(dir.path());
    names.sort();
    assert_eq!(
        names,
        vec![
            "convergence.svg",
            "field.svg",
            "path.svg",
            "projections.svg"
        ]
    );
}

#[test]
fn figures_refuse_bad_data_and_write_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let goal = Vector2::new(1.0, 1.0);
    let scene = Scene {
        obstacles: &[],
        goal,
        bounds: None,
    };
    let mut s = samples(Vector2::new(0.0, 0.0), goal, 10);
    s[4].position.x = f64::INFINITY;
    let p = dir.path().join("path.svg");
    assert!(matches!(
        plot_path_2d(&p, "x", &scene, &s, &[0.0], &[]),
        Err(OutputError::NonFinite { .. })
    ));
    let good = samples(Vector2::new(0.0, 0.0), goal, 10);
    assert!(matches!(
        plot_path_2d(&p, "x", &scene, &good, &[0.0, f64::NAN], &[]),
        Err(OutputError::NonFinite { .. })
    ));
    let c = dir.path().join("conv.svg");
    assert!(plot_convergence::<2>(&c, "x", &[], &goal, None).is_err());
    let f = dir.path().join("field.svg");
    let view = FieldView {
        t: 0.0,
        grid: 1,
        area: None,
    };
    assert!(plot_field_2d(&f, "x", &scene, |p| p, &view, &[]).is_err());
    assert!(files_in(dir.path()).is_empty());
    // A field that is NaN somewhere is simply not drawn there.
    let view = FieldView {
        t: 0.0,
        grid: 8,
        area: Some((Vector2::new(-1.0, -1.0), Vector2::new(1.0, 1.0))),
    };
    plot_field_2d(
        &f,
        "x",
        &scene,
        |p| {
            if p.x > 0.0 {
                Vector2::new(f64::NAN, 0.0)
            } else {
                -p
            }
        },
        &view,
        &[],
    )
    .unwrap();
    check_svg(&f);
}

fn unit(angle: f64) -> Vector2<f64> {
    Vector2::new(angle.cos(), angle.sin())
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    /// Snapshot times start at 0, end at `t_end`, increase, and are about `count` round steps.
    #[test]
    fn snapshot_times_are_round_and_span_the_run(t_end in 1e-3..1e4f64, count in 2usize..9) {
        let times = snapshot_times(t_end, count);
        prop_assert_eq!(times[0], 0.0);
        prop_assert_eq!(*times.last().unwrap(), t_end);
        let step = times[1] - times[0];
        for w in times.windows(2) {
            prop_assert!(w[1] > w[0]);
            prop_assert!(w[1] - w[0] >= 0.5 * step * (1.0 - 1e-12));
        }
        prop_assert!(times.len() + 2 >= count && times.len() <= 2 * count + 1, "{:?}", times);
    }

    /// In 2D the outline is the ellipse itself: every point satisfies Σ (y_k / s_k)² = 1 in body
    /// coordinates.
    #[test]
    fn outline_2d_lies_on_the_ellipse(
        c in prop::array::uniform2(-5.0..5.0f64),
        s in prop::array::uniform2(0.01..3.0f64),
        theta in -4.0..4.0f64,
    ) {
        let state = Obstacle::fixed(Vector2::from(c), rotation_2d(theta), Vector2::from(s)).unwrap().at(0.0);
        let outline = projected_outline(&state, (0, 1), 64);
        prop_assert_eq!(outline.len(), 65);
        prop_assert_eq!(outline[0], outline[64]);
        for (x, y) in outline {
            let local = state.to_local(&Vector2::new(x, y));
            let level = (local.x / s[0]).powi(2) + (local.y / s[1]).powi(2);
            prop_assert!((level - 1.0).abs() < 1e-9, "level {}", level);
        }
    }

    /// In 3D the outline is the exact shadow: the support function of the outline in every
    /// in-plane direction equals the largest projection of the ellipsoid's boundary points
    /// (sampled densely), which never exceeds it.
    #[test]
    fn outline_3d_is_the_exact_shadow(
        c in prop::array::uniform3(-5.0..5.0f64),
        s in prop::array::uniform3(0.05..3.0f64),
        rpy in prop::array::uniform3(-3.2..3.2f64),
        plane in 0usize..3,
        direction in 0.0..std::f64::consts::TAU,
    ) {
        let axes = [(0, 1), (0, 2), (1, 2)][plane];
        let state = Obstacle::fixed(Vector3::from(c), rotation_3d(rpy), Vector3::from(s)).unwrap().at(0.0);
        let n = unit(direction);
        let outline = projected_outline(&state, axes, 4096);
        let support_outline = outline.iter().map(|(x, y)| n.x * x + n.y * y).fold(f64::NEG_INFINITY, f64::max);
        let (b11, b12, b22) = projected_shape(&state, axes);
        let exact = n.x * (state.center[axes.0]) + n.y * (state.center[axes.1])
            + (n.x * n.x * b11 + 2.0 * n.x * n.y * b12 + n.y * n.y * b22).sqrt();
        let scale = s.iter().cloned().fold(0.0, f64::max);
        prop_assert!((support_outline - exact).abs() <= 1e-6 * scale + 1e-12, "{} vs {}", support_outline, exact);
        // Boundary points of the ellipsoid, projected: none beyond the outline's support, and
        // the best of them is close to it.
        let mut best = f64::NEG_INFINITY;
        for a in 0..60 {
            for b in 0..=30 {
                let (phi, psi) = (std::f64::consts::TAU * a as f64 / 60.0, std::f64::consts::PI * b as f64 / 30.0);
                let u = Vector3::new(psi.sin() * phi.cos(), psi.sin() * phi.sin(), psi.cos());
                let p = state.boundary_point(&u);
                let v = n.x * p[axes.0] + n.y * p[axes.1];
                prop_assert!(v <= exact + 1e-9 * scale.max(1.0), "a boundary point sticks out: {} > {}", v, exact);
                best = best.max(v);
            }
        }
        prop_assert!(exact - best <= 0.02 * scale, "no boundary point near the outline: {} vs {}", best, exact);
    }
}

// ---------------------------------------------------------------------------------------------
// Drawn geometry against the data: the SVG is parsed, the axes' mapping recovered from the
// tick labels, and what is drawn mapped back to data coordinates. plotters writes integer
// pixels, so positions are compared to within PX pixels.

use cavf::geometry::ObstacleState;
use cavf::output::{
    Mark, MarkKind, colormap, contact_marks, obstacles_header, plot_clearance, write_obstacles,
};
use cavf::run::{AnyOutcome, RunOptions, RunOutcome};
use cavf::world::{AnyWorld, World, builtin, parse_world};

/// Pixel tolerance of the drawn geometry (rounding to integer pixels, plus antialiasing-free
/// rounding of both ends of the axis mapping).
const PX: f64 = 1.5;

fn typed_world(name: &str) -> AnyWorld {
    parse_world(name, builtin(name).unwrap())
        .unwrap()
        .validate(name)
        .unwrap()
}

fn run_2d(name: &str) -> (World<2>, RunOutcome<2>) {
    let AnyWorld::Two(w) = typed_world(name) else {
        panic!("{name} is 2D")
    };
    let AnyOutcome::Two(o) =
        cavf::run::run(&AnyWorld::Two(w.clone()), &RunOptions::default()).unwrap()
    else {
        panic!("{name} ran in 3D")
    };
    (w, o)
}

/// An attribute of an SVG tag.
fn attr<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let key = format!(" {name}=\"");
    let start = tag.find(&key)? + key.len();
    Some(&tag[start..start + tag[start..].find('"')?])
}

/// Every `<text>` as (its opening tag, its trimmed content).
fn texts_with_tags(svg: &str) -> Vec<(String, String)> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let open = t.find('>')?;
            let close = t.find("</text>")?;
            Some((t[..open].to_string(), t[open + 1..close].trim().to_string()))
        })
        .collect()
}

/// A drawn shape: stroke or fill colour, stroke width, points (pixels).
type Shape = (String, String, Vec<(f64, f64)>);

/// Every `<polyline>` (or `<polygon>` with `polygon`) as a [`Shape`].
fn shapes(svg: &str, polygon: bool) -> Vec<Shape> {
    let name = if polygon { "<polygon" } else { "<polyline" };
    svg.split(name)
        .skip(1)
        .map(|t| {
            let tag = &t[..t.find("/>").unwrap()];
            let color = attr(tag, if polygon { "fill" } else { "stroke" })
                .unwrap_or("")
                .to_string();
            let width = attr(tag, "stroke-width").unwrap_or("").to_string();
            let points = attr(tag, "points")
                .unwrap()
                .split_whitespace()
                .map(|p| {
                    let (x, y) = p.split_once(',').unwrap();
                    (x.parse().unwrap(), y.parse().unwrap())
                })
                .collect();
            (color, width, points)
        })
        .collect()
}

/// A linear map `pixel = a · value + b` fitted (least squares) to tick labels.
#[derive(Clone, Copy, Debug)]
struct Axis {
    a: f64,
    b: f64,
}

impl Axis {
    fn fit(pairs: &[(f64, f64)]) -> Self {
        assert!(pairs.len() >= 2, "too few tick labels: {pairs:?}");
        let n = pairs.len() as f64;
        let (mv, mp) = (
            pairs.iter().map(|p| p.0).sum::<f64>() / n,
            pairs.iter().map(|p| p.1).sum::<f64>() / n,
        );
        let cov: f64 = pairs.iter().map(|p| (p.0 - mv) * (p.1 - mp)).sum();
        let var: f64 = pairs.iter().map(|p| (p.0 - mv).powi(2)).sum();
        let a = cov / var;
        let fitted = Self { a, b: mp - a * mv };
        for &(v, p) in pairs {
            assert!(
                (fitted.px(v) - p).abs() <= 1.0,
                "tick {v} at {p} is off the axis' line"
            );
        }
        fitted
    }
    fn px(&self, v: f64) -> f64 {
        self.a * v + self.b
    }
    fn value(&self, p: f64) -> f64 {
        (p - self.b) / self.a
    }
}

/// The axes' mapping of the chart whose tick labels lie in the pixel box `region`
/// (x0, y0, x1, y1): x ticks are centred under the axis (`text-anchor="middle"`, numeric), y
/// ticks right-aligned left of it (`text-anchor="end"`).
fn axes_in(svg: &str, region: (f64, f64, f64, f64)) -> (Axis, Axis) {
    let inside = |x: f64, y: f64| x >= region.0 && x <= region.2 && y >= region.1 && y <= region.3;
    let (mut xs, mut ys) = (Vec::new(), Vec::new());
    for (tag, content) in texts_with_tags(svg) {
        let (Ok(v), Some(x), Some(y)) = (
            content.parse::<f64>(),
            attr(&tag, "x").and_then(|x| x.parse::<f64>().ok()),
            attr(&tag, "y").and_then(|y| y.parse::<f64>().ok()),
        ) else {
            continue;
        };
        if !inside(x, y) || attr(&tag, "transform").is_some() {
            continue;
        }
        match attr(&tag, "text-anchor") {
            Some("middle") => xs.push((v, x)),
            Some("end") => ys.push((v, y)),
            _ => {}
        }
    }
    (Axis::fit(&xs), Axis::fit(&ys))
}

fn svg_size(svg: &str) -> (f64, f64) {
    let tag = &svg[svg.find("<svg").unwrap()..];
    let tag = &tag[..tag.find('>').unwrap()];
    (
        attr(tag, "width").unwrap().parse().unwrap(),
        attr(tag, "height").unwrap().parse().unwrap(),
    )
}

/// The pixel bounding box (x0, y0, x1, y1) of points.
fn bbox(points: &[(f64, f64)]) -> (f64, f64, f64, f64) {
    points.iter().fold(
        (
            f64::INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NEG_INFINITY,
        ),
        |b, p| (b.0.min(p.0), b.1.min(p.1), b.2.max(p.0), b.3.max(p.1)),
    )
}

/// Asserts that the outline `points` (pixels) is the projection of `state` on `axes`: its
/// bounding box is the projected box `c ± sqrt(B_kk)`, and every point is on the ellipse.
fn assert_outline_of<const D: usize>(
    points: &[(f64, f64)],
    state: &ObstacleState<D>,
    axes: (usize, usize),
    (ax, ay): (Axis, Axis),
) {
    let (a0, a1, b0, b1) = cavf::output::projected_box(state, axes);
    let (x0, y0, x1, y1) = bbox(points);
    let (px0, px1) = (ax.px(a0), ax.px(a1));
    let (py0, py1) = (ay.px(b1), ay.px(b0)); // the y axis points down in pixels
    for (got, want) in [(x0, px0), (x1, px1), (y0, py0), (y1, py1)] {
        assert!(
            (got - want).abs() <= PX,
            "outline box {:?} vs {:?}",
            (x0, y0, x1, y1),
            (px0, py0, px1, py1)
        );
    }
    // Every point, mapped back, is within PX pixels of the ellipse: its level
    // q = (p − c)ᵀ B⁻¹ (p − c) is 1 up to the pixel error (|∇√q| ≤ 1/√λ_min(B)).
    let (b11, b12, b22) = cavf::output::projected_shape(state, axes);
    let det = b11 * b22 - b12 * b12;
    let scale = ax.a.abs().min(ay.a.abs());
    let lambda_min = 0.5 * (b11 + b22 - ((b11 - b22).powi(2) + 4.0 * b12 * b12).sqrt());
    let tol = PX / scale / lambda_min.sqrt();
    for &(x, y) in points {
        let (u, v) = (
            ax.value(x) - state.center[axes.0],
            ay.value(y) - state.center[axes.1],
        );
        let q = (b22 * u * u - 2.0 * b12 * u * v + b11 * v * v) / det;
        assert!(
            (q.sqrt() - 1.0).abs() <= tol,
            "an outline point is off the ellipse: sqrt(q) = {}",
            q.sqrt()
        );
    }
}

/// The smallest font of an SVG printed one column (8.5 cm) wide, pt.
fn smallest_font_pt(svg: &str) -> f64 {
    let (width, _) = svg_size(svg);
    let px = texts_with_tags(svg)
        .iter()
        .map(|(tag, _)| attr(tag, "font-size").unwrap().parse::<f64>().unwrap())
        .fold(f64::INFINITY, f64::min);
    px * 8.5 / width / 2.54 * 72.0
}

#[test]
fn path_figure_draws_the_run_where_the_data_are() {
    let (w, o) = run_2d("moving_ellipse");
    let obstacles: Vec<_> = o.obstacles.iter().map(|(_, ob)| ob.clone()).collect();
    let scene = Scene {
        obstacles: &obstacles,
        goal: w.goal,
        bounds: None,
    };
    let times = snapshot_times(o.samples.last().unwrap().t, 5);
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("path.svg");
    let marks = [Mark {
        t: 1.0,
        position: o.samples[100].position,
        kind: MarkKind::Undecided,
    }];
    plot_path_2d(&file, &w.name, &scene, &o.samples, &times, &marks).unwrap();
    let svg = check_svg(&file);
    let (width, height) = svg_size(&svg);
    let axes = axes_in(&svg, (0.0, 0.0, width, height));

    // The path: the longest blue polyline; its extent is the samples' extent.
    let path = shapes(&svg, false)
        .into_iter()
        .filter(|(c, _, _)| c == "#1E5AC8")
        .max_by_key(|(_, _, p)| p.len())
        .unwrap()
        .2;
    let (x0, y0, x1, y1) = bbox(&path);
    let xs = o.samples.iter().map(|s| s.position.x);
    let ys = o.samples.iter().map(|s| s.position.y);
    let (dx0, dx1) = (
        xs.clone().fold(f64::INFINITY, f64::min),
        xs.fold(f64::NEG_INFINITY, f64::max),
    );
    let (dy0, dy1) = (
        ys.clone().fold(f64::INFINITY, f64::min),
        ys.fold(f64::NEG_INFINITY, f64::max),
    );
    for (got, want) in [
        (x0, axes.0.px(dx0)),
        (x1, axes.0.px(dx1)),
        (y1, axes.1.px(dy0)),
        (y0, axes.1.px(dy1)),
    ] {
        assert!(
            (got - want).abs() <= PX,
            "path extent {got} px, data {want} px"
        );
    }
    // Equal scales: an ellipse looks like itself.
    assert!(
        (axes.0.a + axes.1.a).abs() <= 0.01 * axes.0.a.abs(),
        "{axes:?}"
    );

    // The obstacle at the first time (gray) and at the last (black, width 2).
    let ob = &obstacles[0];
    let gray: Vec<_> = shapes(&svg, false)
        .into_iter()
        .filter(|(c, _, p)| c == "#969696" && p.len() > 20)
        .collect();
    assert_eq!(
        gray.len(),
        1,
        "one outline at the first time: {:?}",
        gray.iter().map(|g| (g.2.len(), g.2[0])).collect::<Vec<_>>()
    );
    assert_outline_of(&gray[0].2, &ob.at(times[0]), (0, 1), axes);
    let black: Vec<_> = shapes(&svg, false)
        .into_iter()
        .filter(|(c, wdt, p)| c == "#000000" && wdt == "2" && p.len() > 20)
        .collect();
    assert_eq!(black.len(), 1, "one outline at the last time");
    assert_outline_of(&black[0].2, &ob.at(*times.last().unwrap()), (0, 1), axes);

    // Legend, time labels, units, the undecided mark's entry.
    let texts = svg_texts(&svg);
    for want in [
        "path",
        "start",
        "goal",
        "x [m]",
        "y [m]",
        "contact (0)",
        "undecided (1)",
    ] {
        assert!(texts.iter().any(|t| t == want), "no {want:?} in {texts:?}");
    }
    assert!(
        texts.iter().any(|t| t.starts_with("obstacle at t = 0 s")),
        "{texts:?}"
    );
    for &t in &times[1..] {
        let label = format!("{} s", cavf::output::format_time(t));
        assert!(
            texts.contains(&label),
            "no time label {label:?} in {texts:?}"
        );
    }
    assert!(
        smallest_font_pt(&svg) >= 8.0,
        "fonts below 8 pt at column width"
    );
}

#[test]
fn a_bounded_world_is_framed_to_its_bounds() {
    let (w, o) = run_2d("walls");
    let obstacles: Vec<_> = o.obstacles.iter().map(|(_, ob)| ob.clone()).collect();
    let (min, max) = (w.bounds.unwrap().min, w.bounds.unwrap().max);
    let scene = Scene {
        obstacles: &obstacles,
        goal: w.goal,
        bounds: Some((min, max)),
    };
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("path.svg");
    let end = o.samples.last().unwrap().t;
    plot_path_2d(
        &file,
        &w.name,
        &scene,
        &o.samples,
        &snapshot_times(end, 5),
        &[],
    )
    .unwrap();
    let svg = check_svg(&file);
    let (width, height) = svg_size(&svg);
    let (ax, ay) = axes_in(&svg, (0.0, 0.0, width, height));
    // The walls are flat ellipses ±10 long; the frame is the unit square, padded 4%.
    let brown: Vec<_> = shapes(&svg, false)
        .into_iter()
        .filter(|(c, _, p)| c == "#785028" && p.len() == 5)
        .collect();
    assert_eq!(brown.len(), 1);
    let (x0, y0, x1, y1) = bbox(&brown[0].2);
    assert!((x0 - ax.px(min.x)).abs() <= PX && (x1 - ax.px(max.x)).abs() <= PX);
    assert!((y1 - ay.px(min.y)).abs() <= PX && (y0 - ay.px(max.y)).abs() <= PX);
    assert!(
        x1 - x0 >= 0.75 * width,
        "the domain fills {} of {} px",
        x1 - x0,
        width
    );
    // Nothing is drawn outside the plotting area's frame (the walls are clipped).
    let (lo, hi) = (ax.value(0.0), ax.value(width));
    assert!(
        lo > min.x - 0.3 && hi < max.x + 0.3,
        "x axis spans {lo}..{hi}"
    );
    for (_, _, points) in shapes(&svg, false).into_iter().chain(shapes(&svg, true)) {
        for (x, _) in points {
            assert!((0.0..=width).contains(&x));
        }
    }
}

#[test]
fn field_figure_draws_the_real_field() {
    let (w, _) = run_2d("walls");
    let setup = cavf::run::setup::setup(&w).unwrap();
    let obstacles: Vec<_> = setup.obstacles.iter().map(|(_, ob)| ob.clone()).collect();
    let bounds = w.bounds.map(|b| (b.min, b.max));
    let scene = Scene {
        obstacles: &obstacles,
        goal: w.goal,
        bounds,
    };
    let t = 0.5;
    let h = |p: &Vector2<f64>| {
        setup
            .controller
            .scene
            .field(t, p, &Vector2::zeros())
            .unwrap()
    };
    let view = FieldView {
        t,
        grid: 16,
        area: None,
    };
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("field.svg");
    plot_field_2d(&file, &w.name, &scene, |p| h(&p), &view, &[]).unwrap();
    let svg = check_svg(&file);
    let texts = svg_texts(&svg);
    assert!(
        texts.contains(&"walls, t = 0.5 s".to_string()),
        "no time in the title: {texts:?}"
    );
    assert!(
        texts.iter().any(|t| t == "‖h‖ [m/s]"),
        "no colour bar label"
    );
    let (width, height) = svg_size(&svg);
    // The colour bar's ticks are right of the chart; the chart's are left of x = 480.
    let axes = axes_in(&svg, (0.0, 0.0, 480.0, height));
    // Arrows: tail, tip, barb, tip, barb; width 2 (the bounds' rectangle is 5 points too, width 3).
    let arrows: Vec<_> = shapes(&svg, false)
        .into_iter()
        .filter(|(_, w, p)| p.len() == 5 && w == "2")
        .collect();
    assert!(arrows.len() > 150, "{} arrows", arrows.len());
    let norms: Vec<f64> = arrows
        .iter()
        .map(|(_, _, p)| {
            let mid = Vector2::new(
                axes.0.value(0.5 * (p[0].0 + p[1].0)),
                axes.1.value(0.5 * (p[0].1 + p[1].1)),
            );
            h(&mid).norm()
        })
        .collect();
    let top = norms.iter().cloned().fold(0.0, f64::max);
    let mut worst_angle = 0.0f64;
    for ((color, _, p), norm) in arrows.iter().zip(&norms) {
        // Direction: tail → tip along h at the arrow's centre (pixel rounding of a short arrow
        // allows ≈ 0.1 rad; the field varies little within it away from the goal).
        let mid = Vector2::new(
            axes.0.value(0.5 * (p[0].0 + p[1].0)),
            axes.1.value(0.5 * (p[0].1 + p[1].1)),
        );
        if (mid - w.goal).norm() < 0.1 {
            continue;
        }
        let drawn = Vector2::new(p[1].0 - p[0].0, -(p[1].1 - p[0].1));
        let field = h(&mid);
        let angle = drawn.angle(&field);
        worst_angle = worst_angle.max(angle);
        // Colour: the colour map at ‖h‖ / max.
        let c = colormap(norm / top);
        let want = format!("#{:02X}{:02X}{:02X}", c.0, c.1, c.2);
        let got = u32::from_str_radix(&color[1..], 16).unwrap();
        let (r, g, b) = (
            (got >> 16) as f64,
            ((got >> 8) & 255) as f64,
            (got & 255) as f64,
        );
        let d =
            ((r - c.0 as f64).powi(2) + (g - c.1 as f64).powi(2) + (b - c.2 as f64).powi(2)).sqrt();
        assert!(
            d <= 12.0,
            "arrow colour {color} for ‖h‖ = {norm} (want about {want})"
        );
    }
    assert!(
        worst_angle < 0.2,
        "an arrow is {worst_angle} rad off the field"
    );
    assert!(width <= 600.0 && smallest_font_pt(&svg) >= 8.0);
}

#[test]
fn clearance_figure_has_its_zero_line_and_marks() {
    let goal = Vector2::new(1.0, 0.0);
    let mut s = samples(Vector2::new(0.0, 0.0), goal, 200);
    for (k, x) in s.iter_mut().enumerate() {
        x.clearance = 0.3 * (k as f64 * 0.05).cos();
    }
    let marks = contact_marks(&s);
    assert!(!marks.is_empty());
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("clearance.svg");
    plot_clearance(&file, "c", &s, &marks).unwrap();
    let svg = check_svg(&file);
    let (width, height) = svg_size(&svg);
    let (at, ac) = axes_in(&svg, (0.0, 0.0, width, height));
    let curve = shapes(&svg, false)
        .into_iter()
        .filter(|(c, _, _)| c == "#1E5AC8")
        .max_by_key(|(_, _, p)| p.len())
        .unwrap()
        .2;
    let (_, y0, _, y1) = bbox(&curve);
    assert!((y0 - ac.px(0.3)).abs() <= PX && (y1 - ac.px(-0.3)).abs() <= PX);
    assert!((bbox(&curve).0 - at.px(0.0)).abs() <= PX);
    // The dashed zero line: black segments at the pixel row of 0.
    let zero = ac.px(0.0);
    let dashes = shapes(&svg, false)
        .into_iter()
        .filter(|(c, _, p)| {
            c == "#000000" && p.len() == 2 && p.iter().all(|q| (q.1 - zero).abs() <= PX)
        })
        .count();
    assert!(dashes > 10, "no dashed zero line ({dashes} dashes)");
    let texts = svg_texts(&svg);
    assert!(texts.contains(&"t [s]".to_string()) && texts.contains(&"clearance [m]".to_string()));
    assert!(texts.contains(&format!("contact ({})", marks.len())));
    // The smallest clearance: a green dot there, its value and time in the legend.
    let low = s
        .iter()
        .min_by(|a, b| a.clearance.total_cmp(&b.clearance))
        .unwrap();
    let want = format!(
        "min {} m at t = {} s",
        cavf::output::format_clearance(low.clearance),
        cavf::output::format_time(low.t)
    );
    assert!(texts.contains(&want), "no {want:?} in {texts:?}");
    let dot = svg
        .split("<circle")
        .skip(1)
        .map(|c| &c[..c.find("/>").unwrap()])
        .find(|c| attr(c, "fill") == Some("#14963C"))
        .expect("no dot at the smallest clearance");
    let (cx, cy): (f64, f64) = (
        attr(dot, "cx").unwrap().parse().unwrap(),
        attr(dot, "cy").unwrap().parse().unwrap(),
    );
    assert!((cx - at.px(low.t)).abs() <= PX && (cy - ac.px(low.clearance)).abs() <= PX);
}

#[test]
fn clearances_are_printed_at_useful_precision() {
    use cavf::output::format_clearance;
    assert_eq!(format_clearance(1.748e-6), "1.748e-6");
    assert_eq!(format_clearance(-9.892547e-2), "-0.09893");
    assert_eq!(format_clearance(0.025134), "0.02513");
    assert_eq!(format_clearance(2.0), "2");
    assert_eq!(format_clearance(0.0), "0");
}

#[test]
fn contact_marks_are_one_per_penetration_at_its_deepest_sample() {
    let mut s = samples(Vector2::new(0.0, 0.0), Vector2::new(1.0, 0.0), 12);
    let c = [
        0.1, -0.01, -0.03, -0.02, 0.0, 0.2, -0.5, 0.1, 0.1, -0.2, -0.2, -0.1,
    ];
    for (x, c) in s.iter_mut().zip(c) {
        x.clearance = c;
    }
    let marks = contact_marks(&s);
    let at: Vec<f64> = marks.iter().map(|m| m.t).collect();
    assert_eq!(at, vec![s[2].t, s[6].t, s[9].t]);
    assert!(marks.iter().all(|m| m.kind == MarkKind::Contact));
    assert_eq!(marks[1].position, s[6].position);
    assert!(contact_marks(&s[..1]).is_empty());
}

#[test]
fn obstacles_csv_rows_are_the_obstacles_at_each_step() {
    let dir = tempfile::tempdir().unwrap();
    let times = [0.0, 0.1, 0.35, 2.0, 7.5];
    let two = vec![
        (
            "moving".to_string(),
            ellipse_2d([0.6, 0.2], [0.1, 0.05], 2.5, [0.0, 0.5], [0.06, 0.03], 5.0),
        ),
        (
            "still".to_string(),
            Obstacle::fixed(
                Vector2::new(0.3, 0.5),
                rotation_2d(-3.0),
                Vector2::new(0.05, 0.1),
            )
            .unwrap(),
        ),
    ];
    let three = vec![(
        "spinning".to_string(),
        Obstacle::new(
            Vector3::new(-2.0, -2.0, -1.0),
            Vector3::new(0.0, 0.0, 1.0),
            rotation_3d([2.9, -1.2, 0.4]),
            skew_3d(Vector3::new(0.3, -0.7, 0.2)),
            Vector3::new(2.0, 1.0, 1.0),
            Vector3::new(0.15, 0.35, 0.35),
            15.0,
        )
        .unwrap(),
    )];
    let p2 = dir.path().join("o2.csv");
    let p3 = dir.path().join("o3.csv");
    write_obstacles(&p2, &times, &two).unwrap();
    write_obstacles(&p3, &times, &three).unwrap();
    for (file, dim, count) in [(&p2, 2usize, two.len()), (&p3, 3, three.len())] {
        let mut reader = csv::Reader::from_path(file).unwrap();
        let header: Vec<String> = reader.headers().unwrap().iter().map(String::from).collect();
        assert_eq!(header, obstacles_header(dim).unwrap());
        let rows: Vec<csv::StringRecord> = reader.records().map(|r| r.unwrap()).collect();
        assert_eq!(rows.len(), times.len() * count);
        for (k, row) in rows.iter().enumerate() {
            let (step, index) = (k / count, k % count);
            let num = |c: usize| row[c].parse::<f64>().unwrap();
            assert_eq!(num(0).to_bits(), times[step].to_bits());
            assert_eq!(row[1].parse::<usize>().unwrap(), index);
            if dim == 2 {
                let (name, o) = &two[index];
                assert_eq!(&row[2], name);
                let s = o.at(times[step]);
                assert_eq!((num(3), num(4)), (s.center.x, s.center.y));
                assert_eq!((num(6), num(7)), (s.semi_axes.x, s.semi_axes.y));
                let angle = num(5);
                assert!(angle > -std::f64::consts::PI && angle <= std::f64::consts::PI);
                assert!((rotation_2d(angle) - s.rotation).abs().max() < 1e-14);
            } else {
                let (name, o) = &three[index];
                assert_eq!(&row[2], name);
                let s = o.at(times[step]);
                assert_eq!(
                    [num(3), num(4), num(5)],
                    [s.center.x, s.center.y, s.center.z]
                );
                assert_eq!(
                    [num(10), num(11), num(12)],
                    [s.semi_axes.x, s.semi_axes.y, s.semi_axes.z]
                );
                let q = nalgebra::Quaternion::new(num(6), num(7), num(8), num(9));
                assert!((q.norm() - 1.0).abs() < 1e-14 && q.w >= 0.0);
                let r = nalgebra::UnitQuaternion::from_quaternion(q).to_rotation_matrix();
                assert!(
                    (r.matrix() - s.rotation).abs().max() < 1e-13,
                    "{}",
                    (r.matrix() - s.rotation).abs().max()
                );
            }
        }
    }
}

/// `cavf run` writes every output; every figure is legible at column width, has a legend and
/// axis units; the replay is one self-contained file holding the run's data.
#[test]
fn run_writes_every_output_with_legible_figures_and_a_self_contained_replay() {
    let dir = tempfile::tempdir().unwrap();
    for (world, figures) in [
        (
            "walls",
            &["path.svg", "field.svg", "convergence.svg", "clearance.svg"][..],
        ),
        (
            "growing_ellipsoids",
            &["projections.svg", "convergence.svg", "clearance.svg"][..],
        ),
    ] {
        let out = dir.path().join(world);
        let status = std::process::Command::new(env!("CARGO_BIN_EXE_cavf"))
            .args(["run", world, "--out"])
            .arg(&out)
            .output()
            .unwrap();
        assert!(
            status.status.code() == Some(0),
            "{world}: {}",
            String::from_utf8_lossy(&status.stderr)
        );
        for f in figures {
            let svg = check_svg(&out.join(f));
            let pt = smallest_font_pt(&svg);
            assert!(pt >= 8.0, "{world}/{f}: smallest font {pt:.2} pt at 8.5 cm");
            let texts = svg_texts(&svg);
            assert!(
                texts.iter().any(|t| t.contains("[m]")),
                "{world}/{f}: no unit in {texts:?}"
            );
        }
        let proj = if world == "walls" {
            "path.svg"
        } else {
            "projections.svg"
        };
        let texts = svg_texts(&std::fs::read_to_string(out.join(proj)).unwrap());
        for want in ["path", "start", "goal"] {
            assert!(
                texts.iter().any(|t| t == want),
                "{world}: no legend entry {want}"
            );
        }
        let html = std::fs::read_to_string(out.join("replay.html")).unwrap();
        for banned in [
            "http://",
            "https://",
            "<script src",
            "<link",
            "@import",
            "url(",
        ] {
            assert!(
                !html.contains(banned),
                "{world}: replay.html refers outside ({banned})"
            );
        }
        assert!(
            !html.contains("/*CAVF_DATA*/null"),
            "{world}: no data in the replay"
        );
        let trajectory = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
        let obstacles = std::fs::read_to_string(out.join("obstacles.csv")).unwrap();
        let steps = trajectory.lines().count() - 1;
        let names = obstacles
            .lines()
            .skip(1)
            .filter(|l| l.starts_with("0.0,"))
            .count();
        assert!(names >= 1);
        assert_eq!(
            obstacles.lines().count() - 1,
            steps * names,
            "{world}: one row per step and obstacle"
        );
        // The replay's data: the last position is the trajectory's, bit for bit.
        let start = html.find("const DATA = ").unwrap() + "const DATA = ".len();
        let end = start + html[start..].find(";\n").unwrap();
        let data: serde_json::Value =
            serde_json::from_str(&html[start..end].replace("<\\/", "</")).unwrap();
        let last: Vec<f64> = trajectory
            .lines()
            .last()
            .unwrap()
            .split(',')
            .map(|x| x.parse().unwrap())
            .collect();
        let dim = data["dim"].as_u64().unwrap() as usize;
        let p: Vec<f64> = data["p"]
            .as_array()
            .unwrap()
            .last()
            .unwrap()
            .as_array()
            .unwrap()
            .iter()
            .map(|x| x.as_f64().unwrap())
            .collect();
        assert_eq!(p, last[1..1 + dim].to_vec());
        assert_eq!(data["t"].as_array().unwrap().len(), steps);
        assert_eq!(data["obstacles"].as_array().unwrap().len(), names);
        if dim == 2 {
            assert!(
                data["field"]["layers"].as_array().unwrap().len() >= 2,
                "{world}: no field overlay"
            );
        }
        // Same input, same output: a second run writes the same bytes (report.json holds the
        // wall time, so it is left out).
        let again = dir.path().join(format!("{world}-again"));
        let status = std::process::Command::new(env!("CARGO_BIN_EXE_cavf"))
            .args(["run", world, "--out"])
            .arg(&again)
            .output()
            .unwrap();
        assert_eq!(status.status.code(), Some(0));
        for f in files_in(&out).iter().filter(|f| *f != "report.json") {
            let (a, b) = (
                std::fs::read(out.join(f)).unwrap(),
                std::fs::read(again.join(f)).unwrap(),
            );
            assert!(a == b, "{world}/{f} differs between two runs");
        }
    }
}

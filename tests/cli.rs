//! The `cavf` binary: every subcommand, exit codes, outputs, and the bad-world corpus
//! (exit 2, message naming the file and the JSON path, no output written).

use std::path::Path;
use std::process::{Command, Output};

fn cavf(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cavf"))
        .args(args)
        .output()
        .expect("cavf runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn worlds_lists_the_twelve_builtins() {
    let o = cavf(&["worlds"]);
    assert_eq!(o.status.code(), Some(0));
    let text = stdout(&o);
    for (name, _) in cavf::world::builtin_worlds() {
        assert!(text.contains(name), "{name} missing from\n{text}");
    }
    assert_eq!(text.lines().count(), 12);
}

#[test]
fn show_prints_a_world_that_parses_back() {
    let o = cavf(&["show", "walls"]);
    assert_eq!(o.status.code(), Some(0));
    let file = cavf::world::parse_world("shown", &stdout(&o)).unwrap();
    assert_eq!(file.name, "walls");
    let o = cavf(&["show", "no_such_world"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no_such_world"));
}

#[test]
fn run_writes_every_output() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let o = cavf(&["run", "single_ellipse", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}{}", stdout(&o), stderr(&o));
    let text = stdout(&o);
    assert!(
        text.contains("PASS") && text.contains("real-time factor"),
        "{text}"
    );
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    assert_eq!(csv.lines().next(), Some("t,px,py,vx,vy,ux,uy,clearance"));
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["verdict"], "pass");
    assert_eq!(report["backend"], "rapier");
    assert_eq!(
        csv.lines().count() as u64,
        report["steps"].as_u64().unwrap() + 2
    );
    for f in ["path.svg", "field.svg", "convergence.svg"] {
        let svg = std::fs::read_to_string(out.join(f)).unwrap();
        assert!(
            svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"),
            "{f}"
        );
    }
}

#[test]
fn run_3d_with_ode_writes_projections() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run3");
    let o = cavf(&[
        "run",
        "ellipsoid",
        "--backend",
        "ode",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}{}", stdout(&o), stderr(&o));
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    assert_eq!(
        csv.lines().next(),
        Some("t,px,py,pz,vx,vy,vz,ux,uy,uz,clearance")
    );
    assert!(out.join("projections.svg").exists());
    let report = std::fs::read_to_string(out.join("report.json")).unwrap();
    assert!(report.contains("\"backend\": \"ode\""));
}

#[test]
fn a_failing_world_exits_1() {
    let o = cavf(&["run", "square_and_ellipse"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(stdout(&o).contains("FAIL"));
}

#[test]
fn validate_some_worlds_as_json() {
    let o = cavf(&["validate", "single_ellipse", "worlds/walls.json", "--json"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let a = v.as_array().unwrap();
    assert_eq!(a.len(), 2);
    assert!(a.iter().all(|r| r["verdict"] == "pass"));
}

#[test]
fn validate_table_and_exit_code() {
    let o = cavf(&[
        "validate",
        "walls",
        "square_and_ellipse",
        "--backend",
        "ode",
    ]);
    assert_eq!(o.status.code(), Some(1));
    let text = stdout(&o);
    assert!(text.contains("walls") && text.contains("pass"));
    assert!(text.contains("square_and_ellipse") && text.contains("FAIL"));
    assert!(text.contains("1 passed, 1 failed"));
}

#[test]
fn field_draws_a_2d_world_and_refuses_3d() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("field.svg");
    let o = cavf(&[
        "field",
        "moving_ellipse",
        "--time",
        "1.5",
        "--out",
        f.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(std::fs::read_to_string(&f).unwrap().contains("<svg"));
    let g = dir.path().join("g.svg");
    let o = cavf(&["field", "ellipsoid", "--out", g.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!g.exists());
}

#[test]
fn bad_arguments_exit_2() {
    assert_eq!(cavf(&["run"]).status.code(), Some(2));
    assert_eq!(
        cavf(&["run", "walls", "--backend", "bullet"]).status.code(),
        Some(2)
    );
    assert_eq!(cavf(&["frobnicate"]).status.code(), Some(2));
    let o = cavf(&["run", "no/such/file.json"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("no/such/file.json"));
}

#[test]
fn help_everywhere_with_examples() {
    for args in [
        vec!["--help"],
        vec!["run", "--help"],
        vec!["validate", "--help"],
        vec!["field", "--help"],
        vec!["show", "--help"],
        vec!["worlds", "--help"],
    ] {
        let o = cavf(&args);
        assert_eq!(o.status.code(), Some(0), "{args:?}");
        assert!(stdout(&o).contains("Example"), "{args:?}: {}", stdout(&o));
    }
}

/// Every bad world of the corpus: exit 2, the file and the JSON path in the message, and no
/// output directory created.
#[test]
fn bad_worlds_exit_2_with_their_json_path_and_write_nothing() {
    let corpus = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/bad_worlds");
    let expected = std::fs::read_to_string(corpus.join("EXPECTED.txt")).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let mut n = 0;
    for line in expected
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty())
    {
        let cols: Vec<&str> = line.split('\t').collect();
        let (file, path) = (cols[0], cols[1]);
        if path == "-" {
            continue;
        }
        let out = dir.path().join(file);
        let world = corpus.join(file);
        let o = cavf(&[
            "run",
            world.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{file}: {}", stderr(&o));
        let err = stderr(&o);
        assert!(
            err.contains(file),
            "{file}: message does not name the file: {err}"
        );
        assert!(
            err.contains(path),
            "{file}: message does not name {path}: {err}"
        );
        assert!(!out.exists(), "{file}: output written for a bad world");
        assert!(stdout(&o).is_empty(), "{file}: printed {}", stdout(&o));
        n += 1;
    }
    assert!(n >= 12, "only {n} bad worlds");
}

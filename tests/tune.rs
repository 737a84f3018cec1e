//! `cavf tune` and `cavf compare --tuned`: the tuning is a function of its seeds, keeps the
//! defaults as incumbent (so the tuned parameters are never worse on the tuning range), reports
//! scores that a re-evaluation reproduces, and bad input is refused with exit code 2 and
//! nothing written.

use std::path::Path;
use std::process::{Command, Output};

use cavf::campaign::tune::{TuneSetup, objective, score, tune};
use cavf::campaign::{CampaignSpec, WorldResult, generate};
use cavf::controllers::{ControllerKind, ControllerParams};
use cavf::run::{FileRun, run_world_file};

fn cavf(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cavf"))
        .args(args)
        .output()
        .unwrap()
}

fn evaluate(spec: &CampaignSpec, seeds: &[u64], params: &ControllerParams) -> Vec<WorldResult> {
    let how = FileRun {
        controller: Some(*params),
        ..FileRun::default()
    };
    seeds
        .iter()
        .map(|&s| {
            let w = generate(spec, s).unwrap();
            match run_world_file(&w, &how) {
                Ok((report, effort)) => WorldResult::from_report(s, &w, &report, effort),
                Err(m) => WorldResult::from_error(s, &w.name, m),
            }
        })
        .collect()
}

#[test]
fn tuning_is_deterministic_keeps_the_incumbent_and_reports_what_a_rerun_gives() {
    let spec = CampaignSpec::default_for(2);
    let seeds: Vec<u64> = (1_000_000..1_000_004).collect();
    let setup = TuneSetup {
        kind: ControllerKind::Cbf,
        spec: spec.clone(),
        first_seed: seeds[0],
        count: seeds.len() as u64,
        trials: 7,
        seed: 3,
    };
    let a = tune(&setup, |p| evaluate(&spec, &seeds, p)).unwrap();
    let b = tune(&setup, |p| evaluate(&spec, &seeds, p)).unwrap();
    assert_eq!(a, b, "the same seeds give the same tuning");
    assert_eq!(a.trials.len(), 7);
    assert_eq!(a.trials[0].controller, ControllerKind::Cbf.defaults());
    // The best is the smallest objective, the defaults included.
    let best = a.best_trial();
    assert!(a.trials.iter().all(|t| best.objective <= t.objective));
    assert!(best.successes >= a.trials[0].successes);
    // Every trial after the first is a distinct CMA-ES proposal.
    assert!(a.trials[1..].iter().all(|t| t.point.is_some()));
    assert_ne!(a.trials[1].controller, a.trials[2].controller);
    // A re-evaluation of the best section gives the reported score.
    let (worlds, successes, effort) = score(&evaluate(&spec, &seeds, &best.controller));
    assert_eq!(
        (worlds, successes, effort),
        (best.worlds, best.successes, best.mean_effort)
    );
    let again = objective(worlds, successes, effort, a.trials[0].mean_effort);
    assert_eq!(again.to_bits(), best.objective.to_bits());
}

fn exists(p: &Path) -> bool {
    p.exists()
}

#[test]
fn the_command_line_tunes_then_compare_tests_on_disjoint_seeds() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("t");
    let d = dir.to_str().unwrap();
    // Bad input: exit 2, nothing written.
    for args in [
        vec![
            "tune",
            "2d",
            "--controller",
            "cbf",
            "--trials",
            "0",
            "--out",
            d,
        ],
        vec![
            "tune",
            "2d",
            "--controller",
            "nope",
            "--trials",
            "2",
            "--out",
            d,
        ],
        vec![
            "tune",
            "2d",
            "--controller",
            "cavf",
            "--trials",
            "2",
            "--out",
            d,
        ],
        vec![
            "tune",
            "2d",
            "--controller",
            "cbf",
            "--count",
            "0",
            "--out",
            d,
        ],
        vec!["tune", "missing.json", "--controller", "cbf", "--out", d],
    ] {
        let o = cavf(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(!String::from_utf8_lossy(&o.stderr).trim().is_empty());
        assert!(!exists(&dir), "{args:?} wrote {d}");
    }
    let o = cavf(&[
        "tune",
        "2d",
        "--controller",
        "apf",
        "--trials",
        "3",
        "--count",
        "3",
        "--out",
        d,
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let section: ControllerParams =
        serde_json::from_str(&std::fs::read_to_string(dir.join("controller.json")).unwrap())
            .unwrap();
    assert_eq!(section.kind(), ControllerKind::Apf);
    let record: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("tune.json")).unwrap()).unwrap();
    assert_eq!(record["first_seed"], 1_000_000);
    assert_eq!(record["trials"].as_array().unwrap().len(), 3);

    let out = tmp.path().join("c");
    let c = out.to_str().unwrap();
    // Overlapping test and tuning seeds of the same spec, or no spec: refused.
    for args in [
        vec![
            "compare",
            "--spec",
            "2d",
            "--seed",
            "999999",
            "--count",
            "2",
            "--controllers",
            "apf",
            "--tuned",
            d,
            "--out",
            c,
        ],
        vec!["compare", "--controllers", "apf", "--tuned", d, "--out", c],
    ] {
        let o = cavf(&args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(String::from_utf8_lossy(&o.stderr).contains("--tuned"));
        assert!(!exists(&out));
    }
    let o = cavf(&[
        "compare",
        "--spec",
        "2d",
        "--seed",
        "0",
        "--count",
        "2",
        "--controllers",
        "apf",
        "--tuned",
        d,
        "--out",
        c,
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let cmp: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("compare.json")).unwrap()).unwrap();
    let names: Vec<&str> = cmp["controllers"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| r["controller"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["apf", "apf-tuned"]);
}

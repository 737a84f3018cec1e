//! `cavf campaign` end to end: a small campaign, resume, shards + merge equal to the unsharded
//! run, and a failing world replayed by `cavf run` to the same verdict.

use std::path::Path;
use std::process::{Command, Output};

fn cavf(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cavf"))
        .args(args)
        .output()
        .expect("cavf runs")
}

fn lines(dir: &Path) -> Vec<serde_json::Value> {
    std::fs::read_to_string(dir.join("results.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect()
}

/// The summary's counts and rates against a recount of `results.jsonl` done here, from the
/// JSON lines alone (not through the crate's `Summary`): passed and failed worlds, and for
/// every failure kind the number of worlds whose `failures` list it.
fn recount_matches_the_summary(results: &[serde_json::Value], summary: &serde_json::Value) {
    let worlds = results.len() as u64;
    let with = |pred: &dyn Fn(&serde_json::Value) -> bool| {
        results.iter().filter(|r| pred(r)).count() as u64
    };
    let passed = with(&|r| r["verdict"] == "pass");
    let failed = with(&|r| r["verdict"] == "fail");
    assert_eq!(passed + failed, worlds, "every line has a verdict");
    assert_eq!(summary["passed"], passed);
    assert_eq!(summary["failed"], failed);
    assert_eq!(summary["success"]["count"], passed);
    let kinds = [
        "collision",
        "timeout",
        "out_of_bounds",
        "undecided",
        "numerical",
        "crosscheck",
        "error",
    ];
    for r in results {
        let failures = r["failures"].as_array().expect("a failures list");
        // A world fails exactly when it has a failure kind, and every kind is a known one.
        assert_eq!(r["verdict"] == "fail", !failures.is_empty(), "{r}");
        for f in failures {
            assert!(kinds.iter().any(|k| f == k), "unknown kind {f}");
        }
    }
    for kind in kinds {
        let count = with(&|r| r["failures"].as_array().unwrap().iter().any(|f| f == kind));
        assert_eq!(summary[kind]["count"], count, "{kind}");
        let rate = summary[kind]["rate"].as_f64().unwrap();
        assert_eq!(rate, count as f64 / worlds as f64, "{kind}");
    }
    // Seeds 0..60 of the default 2D spec hold collisions (30 and 37), so this is not vacuous.
    assert!(summary["collision"]["count"].as_u64().unwrap() > 0);
}

#[test]
fn small_campaign_resume_shards_and_replay() {
    let tmp = tempfile::tempdir().unwrap();
    let whole = tmp.path().join("whole");
    let w = whole.to_str().unwrap();
    let o = cavf(&[
        "campaign", "--count", "60", "--seed", "0", "--jobs", "2", "--out", w,
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let results = lines(&whole);
    assert_eq!(results.len(), 60);
    let summary = std::fs::read_to_string(whole.join("summary.json")).unwrap();
    let s: serde_json::Value = serde_json::from_str(&summary).unwrap();
    assert_eq!(s["worlds"], 60);
    assert!(whole.join("min_clearance.svg").exists());
    recount_matches_the_summary(&results, &s);

    // The end of the output is a short table, not the JSON.
    let text = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(!text.contains('{'), "{text}");
    let passed = s["passed"].as_u64().unwrap();
    let failed = s["failed"].as_u64().unwrap();
    assert!(
        text.starts_with(&format!(
            "60 worlds (seeds 0 to 59): {passed} passed, {failed} failed\n"
        )),
        "{text}"
    );
    for row in [
        "success",
        "collision",
        "timeout",
        "min_clearance [m]",
        "95 % interval",
    ] {
        assert!(text.contains(row), "{row} missing from\n{text}");
    }
    let collisions = s["collision"]["count"].as_u64().unwrap();
    assert!(
        text.lines().any(|l| l.split_whitespace().take(2).eq([
            "collision".to_string(),
            collisions.to_string()
        ]
        .iter()
        .map(String::as_str))),
        "{text}"
    );

    // Re-running resumes: nothing is run again, the summary is the same bytes.
    let o = cavf(&[
        "campaign", "--count", "60", "--seed", "0", "--jobs", "2", "--out", w,
    ]);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(lines(&whole).len(), 60);
    assert_eq!(
        std::fs::read_to_string(whole.join("summary.json")).unwrap(),
        summary
    );

    // Another seed range, a smaller count or another shard in the same directory is refused
    // (exit 2), and nothing in it changes.
    let before = std::fs::read_to_string(whole.join("results.jsonl")).unwrap();
    for args in [
        vec!["--count", "60", "--seed", "5"],
        vec!["--count", "30", "--seed", "0"],
        vec!["--count", "60", "--seed", "0", "--shard", "1/2"],
    ] {
        let mut all = vec!["campaign", "--out", w];
        all.extend(args.iter().copied());
        let o = cavf(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(
            err.contains("holds results of another campaign"),
            "{args:?}: {err}"
        );
        assert!(err.contains("seeds 0 to 59"), "{args:?}: {err}");
        assert_eq!(
            std::fs::read_to_string(whole.join("results.jsonl")).unwrap(),
            before
        );
        assert_eq!(
            std::fs::read_to_string(whole.join("summary.json")).unwrap(),
            summary
        );
    }
    // Another spec too.
    let o = cavf(&["campaign", "--dimension", "3", "--count", "60", "--out", w]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("different spec"));

    // Two shards merged give the unsharded summary, byte for byte.
    let mut dirs = Vec::new();
    for k in 0..2 {
        let d = tmp.path().join(format!("shard{k}"));
        let shard = format!("{k}/2");
        let o = cavf(&[
            "campaign",
            "--count",
            "60",
            "--seed",
            "0",
            "--shard",
            &shard,
            "--out",
            d.to_str().unwrap(),
        ]);
        assert_eq!(
            o.status.code(),
            Some(0),
            "{}",
            String::from_utf8_lossy(&o.stderr)
        );
        dirs.push(d);
    }
    let merged = tmp.path().join("merged");
    let o = cavf(&[
        "campaign-merge",
        dirs[0].to_str().unwrap(),
        dirs[1].to_str().unwrap(),
        "--out",
        merged.to_str().unwrap(),
    ]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(
        std::fs::read_to_string(merged.join("summary.json")).unwrap(),
        summary
    );

    // Every failing world is on disk and replays to the same verdict and clearance (seeds 0..60
    // of the default 2D spec hold failures: 30 and 37 collide, so this is not vacuous).
    let failing: Vec<_> = results.iter().filter(|r| r["verdict"] == "fail").collect();
    assert!(!failing.is_empty());
    for r in failing {
        let seed = r["seed"].as_u64().unwrap();
        let file = whole.join("failures").join(format!("{seed}.json"));
        let out = tmp.path().join(format!("replay{seed}"));
        let o = cavf(&[
            "run",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(1), "seed {seed} did not fail again");
        let report: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap())
                .unwrap();
        assert_eq!(report["verdict"], "fail");
        assert_eq!(report["min_clearance"], r["min_clearance"], "seed {seed}");
    }
}

#[test]
fn a_bad_spec_is_rejected_with_its_path() {
    let tmp = tempfile::tempdir().unwrap();
    let spec = tmp.path().join("spec.json");
    std::fs::write(
        &spec,
        r#"{ "dimension": 2, "obstacles": { "count": [3, "many"] } }"#,
    )
    .unwrap();
    let out = tmp.path().join("out");
    let o = cavf(&[
        "campaign",
        spec.to_str().unwrap(),
        "--count",
        "5",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("spec.json") && err.contains("obstacles.count"),
        "{err}"
    );
    assert!(!out.exists());
    let o = cavf(&[
        "campaign",
        "--shard",
        "3/2",
        "--count",
        "5",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
}

#[test]
fn print_spec_prints_the_default_spec_of_each_dimension() {
    for d in [2usize, 3] {
        let o = cavf(&["campaign", "--print-spec", "--dimension", &d.to_string()]);
        assert_eq!(o.status.code(), Some(0));
        let text = String::from_utf8_lossy(&o.stdout).into_owned();
        let spec = cavf::campaign::parse_spec("printed", &text).unwrap();
        assert_eq!(spec, cavf::campaign::CampaignSpec::default_for(d));
        assert_eq!(text, spec.to_json());
    }
    // Nothing is run or written.
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("none");
    let o = cavf(&["campaign", "--print-spec", "--out", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0));
    assert!(!out.exists());
}

#[test]
fn a_larger_count_extends_a_campaign() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("grow");
    let d = dir.to_str().unwrap();
    let o = cavf(&["campaign", "--count", "6", "--seed", "100", "--out", d]);
    assert_eq!(o.status.code(), Some(0));
    let o = cavf(&["campaign", "--count", "9", "--seed", "100", "--out", d]);
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(lines(&dir).len(), 9);
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["worlds"], 9);
    assert_eq!(s["last_seed"], 108);
}

/// Two runs of one campaign on several threads give the same `results.jsonl`, byte for byte,
/// in seed order (the lines are appended as worlds finish, in an order that varies with the
/// threads), and so does a campaign that grows by resuming.
#[test]
fn the_results_file_is_the_same_bytes_in_seed_order() {
    let tmp = tempfile::tempdir().unwrap();
    let run = |name: &str, counts: &[&str]| {
        let dir = tmp.path().join(name);
        for count in counts {
            let args = ["campaign", "--count", count, "--seed", "7", "--jobs", "4"];
            let o = cavf(&[&args[..], &["--out", dir.to_str().unwrap()]].concat());
            assert_eq!(
                o.status.code(),
                Some(0),
                "{}",
                String::from_utf8_lossy(&o.stderr)
            );
        }
        std::fs::read_to_string(dir.join("results.jsonl")).unwrap()
    };
    let a = run("a", &["48"]);
    let b = run("b", &["48"]);
    let c = run("c", &["20", "48"]);
    assert!(
        a == b,
        "two runs of one campaign wrote different results files"
    );
    assert!(
        a == c,
        "a grown campaign wrote another results file than a whole one"
    );
    let seeds: Vec<u64> = a
        .lines()
        .map(|l| {
            serde_json::from_str::<serde_json::Value>(l).unwrap()["seed"]
                .as_u64()
                .unwrap()
        })
        .collect();
    assert_eq!(seeds, (7..7 + 48).collect::<Vec<u64>>());
}

//! The recording readers (`cavf::world::recording`, docs/recordings.md): each layout read back
//! to the positions written, each rejection with its line and column, and `cavf track import`.

use std::process::Command;

use cavf::world::recording::{RecordingFormat, parse_recording};
use cavf::world::track::parse_track;

/// Two pedestrians: id 1 walks +x at y = 2, id 2 walks -y at x = 5, frames 6 apart.
fn positions() -> Vec<(u32, i64, f64, f64)> {
    let mut rows = Vec::new();
    for k in 0..4u32 {
        let frame = 780 + 6 * k;
        rows.push((frame, 1, 0.5 * k as f64, 2.0));
        if k > 0 {
            rows.push((frame, 2, 5.0, 3.0 - 0.25 * k as f64));
        }
    }
    rows
}

/// The ETH obsmat layout, in its scientific notation, with velocities.
fn obsmat() -> String {
    positions()
        .iter()
        .map(|(f, id, x, y)| {
            format!(
                "   {:.7e}   {:.7e}   {:.7e}   {:.7e}   {:.7e}   {:.7e}   {:.7e}   {:.7e}\n",
                *f as f64, *id as f64, x, 0.0, y, 1.25, 0.0, -0.6
            )
        })
        .collect()
}

fn frame_id_x_y() -> String {
    positions()
        .iter()
        .map(|(f, id, x, y)| format!("{f},{id},{x},{y}\n"))
        .collect()
}

fn trajnet() -> String {
    let mut s =
        String::from("{\"scene\": {\"id\": 0, \"p\": 1, \"s\": 780, \"e\": 798, \"fps\": 2.5}}\n");
    for (f, id, x, y) in positions() {
        s.push_str(&format!(
            "{{\"track\": {{\"f\": {f}, \"p\": {id}, \"x\": {x}, \"y\": {y}}}}}\n"
        ));
    }
    s
}

#[test]
fn every_layout_reads_the_positions_written() {
    for (format, text) in [
        (RecordingFormat::EthObsmat, obsmat()),
        (RecordingFormat::FrameIdXY, frame_id_x_y()),
        (RecordingFormat::Trajnet, trajnet()),
    ] {
        let recording = parse_recording("rec", &text, format).unwrap();
        let read: Vec<(u32, i64, f64, f64)> = recording
            .samples
            .iter()
            .map(|s| (s.frame as u32, s.id, s.x, s.y))
            .collect();
        assert_eq!(read, positions(), "{format:?}");
        assert_eq!(recording.ids(), vec![1, 2]);
        let tracks = recording.tracks(15.0, [0.3, 0.2]).unwrap();
        let two = &tracks[&2];
        // Pedestrian 2 starts at frame 786: its time starts at 0, 6 frames = 0.4 s apart.
        assert_eq!(two[0].t, 0.0);
        assert!((two[1].t - 0.4).abs() < 1e-15);
        assert_eq!(two[2].center, vec![5.0, 2.25]);
        assert!((two[1].rotation[0] + std::f64::consts::FRAC_PI_2).abs() < 1e-15);
        assert_eq!(tracks[&1][3].center, vec![1.5, 2.0]);
        assert_eq!(tracks[&1][0].rotation[0], 0.0);
    }
}

/// The error of reading `text` as `format`.
fn error(text: &str, format: RecordingFormat) -> String {
    parse_recording("rec.txt", text, format)
        .unwrap_err()
        .to_string()
}

#[test]
fn a_file_that_does_not_fit_its_layout_is_rejected_at_its_line_and_column() {
    use RecordingFormat::*;
    // The case: a frame-id-x-y file is not an obsmat file, nor the reverse.
    let e = error(&frame_id_x_y(), EthObsmat);
    assert!(
        e.starts_with("rec.txt: line 1: 4 fields, expected 8"),
        "{e}"
    );
    let e = error(&obsmat(), FrameIdXY);
    assert!(
        e.starts_with("rec.txt: line 1: 8 fields, expected 4"),
        "{e}"
    );
    // A non-numeric cell, named by line and column.
    let mut bad = frame_id_x_y();
    bad = bad.replacen("792,1,1,2", "792,1,1,two", 1);
    let e = error(&bad, FrameIdXY);
    assert!(
        e.contains("line 4, column 4 (y): `two` is not a finite number"),
        "{e}"
    );
    // A header row is not data.
    let e = error(&format!("frame id x y\n{}", frame_id_x_y()), FrameIdXY);
    assert!(
        e.contains("line 1, column 1 (frame): `frame` is not a finite number"),
        "{e}"
    );
    // pos_z is 0 in an obsmat file: reading x, z, y in another order is refused.
    let swapped: String = positions()
        .iter()
        .map(|(f, id, x, y)| format!("{f} {id} {x} {y} 0 0 0 0\n"))
        .collect();
    let e = error(&swapped, EthObsmat);
    assert!(e.contains("line 1, column 4 (pos_z): pos_z is 2"), "{e}");
    // A constant coordinate: y read from a column of zeros.
    let zeros: String = positions()
        .iter()
        .map(|(f, id, x, _)| format!("{f} {id} {x} 0\n"))
        .collect();
    let e = error(&zeros, FrameIdXY);
    assert!(
        e.contains("line 7, column 4 (y): this coordinate is 0 on all 7 rows"),
        "{e}"
    );
    // A repeated frame of one pedestrian.
    let e = error("1 3 0 0\n2 3 1 1\n2 3 2 2\n", FrameIdXY);
    assert!(
        e.contains("line 3, column 1 (frame): frames of pedestrian 3"),
        "{e}"
    );
    // A fractional id.
    let e = error("1 3.5 0 0\n", FrameIdXY);
    assert!(
        e.contains("line 1, column 2 (id): the pedestrian id 3.5"),
        "{e}"
    );
    // TrajNet++: a missing key, a string, a line that is not JSON.
    let e = error("{\"track\": {\"f\": 1, \"p\": 2, \"x\": 0.5}}\n", Trajnet);
    assert!(e.contains("line 1, column track.y: missing"), "{e}");
    let e = error(&trajnet().replace("\"x\": 1,", "\"x\": \"1\","), Trajnet);
    assert!(
        e.contains("line 5, column track.x: `\"1\"` is not a number"),
        "{e}"
    );
    let e = error(&frame_id_x_y(), Trajnet);
    assert!(e.contains("line 1: "), "{e}");
    // An empty file.
    let e = error("# nothing\n\n", EthObsmat);
    assert!(e.contains("no rows"), "{e}");
}

fn cavf(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_cavf"))
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn track_import_writes_one_track_per_pedestrian_or_nothing() {
    let dir = std::env::temp_dir().join(format!("cavf-recordings-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let input = dir.join("obsmat.txt");
    std::fs::write(&input, obsmat()).unwrap();
    let out = dir.join("tracks");
    let args = |format: &str| {
        vec![
            "track".to_string(),
            "import".into(),
            input.display().to_string(),
            "--format".into(),
            format.into(),
            "--fps".into(),
            "15".into(),
            "--semi-axes".into(),
            "0.3,0.2".into(),
            "-o".into(),
            out.display().to_string(),
        ]
    };
    let run = |a: Vec<String>| cavf(&a.iter().map(String::as_str).collect::<Vec<_>>());
    // The wrong layout: exit 2, the line named, nothing written.
    let o = run(args("frame-id-x-y"));
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("obsmat.txt: line 1: 8 fields, expected 4"),
        "{err}"
    );
    assert!(!out.exists());
    // An unknown layout is refused by name.
    let o = run(args("obsmat"));
    assert_eq!(o.status.code(), Some(2));
    assert!(!out.exists());
    // The right one: ped1.csv and ped2.csv, valid tracks at the recorded positions.
    let o = run(args("eth-obsmat"));
    assert_eq!(
        o.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    let mut names: Vec<String> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["ped1.csv", "ped2.csv"]);
    let track = parse_track(
        "ped2.csv",
        &std::fs::read_to_string(out.join("ped2.csv")).unwrap(),
    )
    .unwrap();
    let expected: Vec<Vec<f64>> = positions()
        .iter()
        .filter(|p| p.1 == 2)
        .map(|p| vec![p.2, p.3])
        .collect();
    let read: Vec<Vec<f64>> = track.rows.iter().map(|r| r.center.clone()).collect();
    assert_eq!(read, expected);
    // `track convert` with the same format gives the same file for one pedestrian.
    let one = dir.join("one.csv");
    let o = cavf(&[
        "track",
        "convert",
        &input.display().to_string(),
        "--format",
        "eth-obsmat",
        "--fps",
        "15",
        "--id",
        "2",
        "--semi-axes",
        "0.3,0.2",
        "-o",
        &one.display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(0));
    assert_eq!(
        std::fs::read(&one).unwrap(),
        std::fs::read(out.join("ped2.csv")).unwrap()
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// The first certified contact's class in `report.json` (docs/contacts.md).
fn first_contact(args: &[&str], out: &std::path::Path) -> serde_json::Value {
    let mut all: Vec<&str> = args.to_vec();
    let o = out.display().to_string();
    all.extend(["--out", &o]);
    cavf(&all);
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    report["first_contact"].clone()
}

#[test]
fn contacts_are_classified_passive_when_hit_from_behind_and_active_when_driven_into() {
    let dir = std::env::temp_dir().join(format!("cavf-contacts-{}", std::process::id()));
    // A pedestrian walking the same way catches up with the agent from behind.
    let c = first_contact(&["run", "crowd_corridor"], &dir.join("a"));
    assert_eq!(c["class"], "passive", "{c}");
    assert_eq!(c["avoidable"], "not checked");
    // The PD controller drives straight into the static ellipse.
    let c = first_contact(
        &["run", "single_ellipse", "--controller", "nominal"],
        &dir.join("b"),
    );
    assert_eq!(c["class"], "active", "{c}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// A scene: pedestrians 1–3 walk +y at 1.25 m/s at x = 2, 4, 6, recorded at frames 0–60
/// (every 6, at 15 frames per second: 0 to 4 s); pedestrian 9 walks −y at x = 8 from frame 24
/// on (1.6 s), so it is recorded in only part of the window [0.8, 3.2] s.
fn scene_positions() -> Vec<(u32, i64, f64, f64)> {
    let mut rows = Vec::new();
    for frame in (0..=60u32).step_by(6) {
        let t = frame as f64 / 15.0;
        for id in 1..=3i64 {
            rows.push((frame, id, 2.0 * id as f64, -3.0 + 1.25 * t));
        }
        if frame >= 24 {
            rows.push((frame, 9, 8.0, 3.0 - 1.1 * (t - 1.6)));
        }
    }
    rows
}

fn layout(format: &str, rows: &[(u32, i64, f64, f64)]) -> String {
    let mut s = String::new();
    if format == "trajnet" {
        s.push_str("{\"scene\": {\"id\": 0, \"p\": 1, \"s\": 0, \"e\": 60, \"fps\": 2.5}}\n");
    }
    for (f, id, x, y) in rows {
        s.push_str(&match format {
            "eth-obsmat" => format!(
                "   {:.7e}   {:.7e}   {:.7e}   {:.7e}   {:.7e}   {:.7e}   {:.7e}   {:.7e}\n",
                *f as f64, *id as f64, x, 0.0, y, 0.0, 0.0, 1.25
            ),
            "frame-id-x-y" => format!("{f} {id} {x} {y}\n"),
            _ => format!("{{\"track\": {{\"f\": {f}, \"p\": {id}, \"x\": {x}, \"y\": {y}}}}}\n"),
        });
    }
    s
}

/// `obstacles.csv` as (t, name, cx, cy) rows.
fn obstacle_rows(path: &std::path::Path) -> Vec<(f64, String, f64, f64)> {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("t,obstacle,name,cx,cy,angle,sx,sy"));
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (
                f[0].parse().unwrap(),
                f[2].to_string(),
                f[3].parse().unwrap(),
                f[4].parse().unwrap(),
            )
        })
        .collect()
}

#[test]
fn a_scene_world_reproduces_the_recorded_positions_at_the_recorded_frames() {
    let dir = tempfile::tempdir().unwrap();
    let rows = scene_positions();
    let (t0, t1) = (0.8, 3.2);
    for format in ["eth-obsmat", "frame-id-x-y", "trajnet"] {
        let input = dir.path().join(format!("{format}.txt"));
        std::fs::write(&input, layout(format, &rows)).unwrap();
        let world = dir.path().join(format!("{format}-scene.json"));
        let (w, i) = (world.to_str().unwrap(), input.to_str().unwrap());
        let scene = |extra: &[&str]| {
            let mut args = vec![
                "track",
                "scene",
                i,
                "--format",
                format,
                "--fps",
                "15",
                "--window",
                "0.8,3.2",
                "--start",
                "0,-5",
                "--goal",
                "10,5",
                "--semi-axes",
                "0.3,0.2",
                "-o",
                w,
            ];
            args.extend_from_slice(extra);
            cavf(&args)
        };
        // Pedestrian 9 enters mid-window: refused with --partial refuse, and nothing is written.
        let out = scene(&["--partial", "refuse"]);
        assert_eq!(out.status.code(), Some(2), "{format}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(
            err.contains("ids 9") && err.contains("part of the window"),
            "{err}"
        );
        assert!(!world.exists() && !dir.path().join(format!("{format}-scene.tracks")).exists());
        // Dropped: the three present throughout.
        let out = scene(&["--partial", "drop"]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let file: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&world).unwrap()).unwrap();
        let names: Vec<&str> = file["obstacles"]
            .as_array()
            .unwrap()
            .iter()
            .map(|o| o["name"].as_str().unwrap())
            .collect();
        assert_eq!(names, ["ped1", "ped2", "ped3"]);
        assert_eq!(file["time"]["duration"], t1 - t0);
        // The world runs; its obstacles.csv has each pedestrian at its recorded position at
        // every recorded frame of the window (world time frame/15 − 0.8).
        let run = dir.path().join(format!("{format}-run"));
        let out = cavf(&["run", w, "--out", run.to_str().unwrap()]);
        assert!(
            run.join("report.json").exists(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let csv = obstacle_rows(&run.join("obstacles.csv"));
        let mut checked = 0;
        for (frame, id, x, y) in rows.iter().filter(|r| r.1 != 9) {
            let t = *frame as f64 / 15.0 - t0;
            if !(-1e-9..=t1 - t0 + 1e-9).contains(&t) {
                continue;
            }
            let name = format!("ped{id}");
            let row = csv
                .iter()
                .find(|r| r.1 == name && (r.0 - t).abs() < 1e-9)
                .unwrap_or_else(|| panic!("{format}: no row of {name} at t = {t}"));
            assert!(
                (row.2 - x).abs() < 1e-9 && (row.3 - y).abs() < 1e-9,
                "{format}: {name} at t = {t}: ({}, {}) vs ({x}, {y})",
                row.2,
                row.3
            );
            checked += 1;
        }
        assert_eq!(checked, 3 * 7, "{format}");
        // Held: pedestrian 9 is in the world, standing at its first recorded position before
        // it was recorded (the documented limitation), and at its recorded ones after.
        let out = scene(&["--partial", "hold"]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let run = dir.path().join(format!("{format}-held"));
        cavf(&["run", w, "--out", run.to_str().unwrap()]);
        let csv = obstacle_rows(&run.join("obstacles.csv"));
        let ped9: Vec<_> = csv.iter().filter(|r| r.1 == "ped9").collect();
        assert!(
            ped9.iter()
                .all(|r| r.0 > 0.8 - 1e-9 || (r.3 - 3.0).abs() < 1e-12)
        );
        let at = ped9.iter().find(|r| (r.0 - 1.6).abs() < 1e-9).unwrap();
        assert!((at.3 - (3.0 - 1.1 * 0.8)).abs() < 1e-9, "{at:?}");
        // By default pedestrian 9 is absent before it enters (recording time 1.6 s, world time
        // 0.8 s): no row of obstacles.csv before then, and a row at its recorded position at
        // every recorded frame from then on.
        let out = scene(&[]);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let file: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&world).unwrap()).unwrap();
        let motions: Vec<&serde_json::Value> = file["obstacles"]
            .as_array()
            .unwrap()
            .iter()
            .map(|o| &o["motion"])
            .collect();
        assert_eq!(motions.len(), 4);
        assert_eq!(motions[3]["presence"], "keyframes", "{format}");
        assert!(motions[..3].iter().all(|m| m.get("presence").is_none()));
        let run = dir.path().join(format!("{format}-absent"));
        cavf(&["run", w, "--out", run.to_str().unwrap()]);
        let csv = obstacle_rows(&run.join("obstacles.csv"));
        let ped9: Vec<_> = csv.iter().filter(|r| r.1 == "ped9").collect();
        let entry = 24.0 / 15.0 - t0;
        assert!(
            ped9.iter().all(|r| r.0 >= entry),
            "{format}: ped9 before it entered"
        );
        let steps = csv.iter().filter(|r| r.1 == "ped1").count();
        assert!(
            ped9.len() > steps / 3 && ped9.len() < steps,
            "{}",
            ped9.len()
        );
        let mut checked = 0;
        for (frame, _, x, y) in rows.iter().filter(|r| r.1 == 9) {
            let t = *frame as f64 / 15.0 - t0;
            if t > t1 - t0 + 1e-9 {
                continue;
            }
            let row = ped9
                .iter()
                .find(|r| (r.0 - t).abs() < 1e-9)
                .unwrap_or_else(|| panic!("{format}: no row of ped9 at t = {t}"));
            assert!(
                (row.2 - x).abs() < 1e-9 && (row.3 - y).abs() < 1e-9,
                "{row:?}"
            );
            checked += 1;
        }
        assert_eq!(checked, 5, "{format}");
    }
}

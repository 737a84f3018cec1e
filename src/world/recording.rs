//! Pedestrian recordings: the readers of three dataset layouts (docs/recordings.md), each
//! checked against its layout, and the conversion of every pedestrian to a 2D track.
//!
//! - [`RecordingFormat::EthObsmat`]: the ETH walking-pedestrians annotation `obsmat.txt`
//!   (Pellegrini, Ess, Schindler & Van Gool, *You'll never walk alone*, ICCV 2009), eight
//!   whitespace-separated columns `frame id pos_x pos_z pos_y v_x v_z v_y` in metres and m/s,
//!   `pos_z = 0`: the planar position is `(pos_x, pos_y)`, columns 3 and 5.
//! - [`RecordingFormat::FrameIdXY`]: four columns `frame id x y` (comma or whitespace
//!   separated), metres.
//! - [`RecordingFormat::Trajnet`]: TrajNet++ ndjson (Kothari, Kreiss & Alahi, *Human Trajectory
//!   Forecasting in Crowds: A Deep Learning Perspective*, IEEE T-ITS 2021): one JSON object a
//!   line, `{"scene": {...}}` (skipped) or `{"track": {"f": F, "p": ID, "x": X, "y": Y}}`.
//!
//! A reader never guesses: a line with the wrong number of fields, a cell that is not a finite
//! number, an id that is not an integer, a repeated or decreasing frame of one pedestrian, a
//! non-zero `pos_z` (ETH), or a coordinate column that holds one value on every row is an
//! error naming the file, the line (1-based) and the column. Time is
//! `t = (frame − the pedestrian's first frame)/fps` with `fps` the rate of the frame numbers,
//! which none of the three layouts states, so it is always given.

use std::collections::BTreeMap;
use std::str::FromStr;

use super::track::{TrackError, TrackRow};

/// The layout of a recording.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RecordingFormat {
    /// `frame id pos_x pos_z pos_y v_x v_z v_y` (ETH `obsmat.txt`).
    EthObsmat,
    /// `frame id x y`.
    FrameIdXY,
    /// TrajNet++ ndjson `track` lines.
    Trajnet,
}

impl RecordingFormat {
    /// Every format's command-line name.
    pub const NAMES: [&'static str; 3] = ["eth-obsmat", "frame-id-x-y", "trajnet"];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            Self::EthObsmat => Self::NAMES[0],
            Self::FrameIdXY => Self::NAMES[1],
            Self::Trajnet => Self::NAMES[2],
        }
    }

    /// The columns of a line, as named in messages, and the indices of frame, id, x, y.
    fn columns(self) -> (&'static [&'static str], [usize; 4]) {
        match self {
            Self::EthObsmat => (
                &[
                    "1 (frame)",
                    "2 (id)",
                    "3 (pos_x)",
                    "4 (pos_z)",
                    "5 (pos_y)",
                    "6 (v_x)",
                    "7 (v_z)",
                    "8 (v_y)",
                ],
                [0, 1, 2, 4],
            ),
            Self::FrameIdXY => (&["1 (frame)", "2 (id)", "3 (x)", "4 (y)"], [0, 1, 2, 3]),
            Self::Trajnet => (&["track.f", "track.p", "track.x", "track.y"], [0, 1, 2, 3]),
        }
    }
}

impl FromStr for RecordingFormat {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "eth-obsmat" => Ok(Self::EthObsmat),
            "frame-id-x-y" => Ok(Self::FrameIdXY),
            "trajnet" => Ok(Self::Trajnet),
            other => Err(format!(
                "unknown recording format `{other}`: one of {}",
                Self::NAMES.join(", ")
            )),
        }
    }
}

/// One annotated position.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Frame number.
    pub frame: f64,
    /// Pedestrian id.
    pub id: i64,
    /// Position, m.
    pub x: f64,
    /// Position, m.
    pub y: f64,
    /// The line it came from (1-based).
    pub line: usize,
}

/// A whole recording: every pedestrian's samples, in file order.
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    /// The file as named in messages.
    pub file: String,
    /// Its layout.
    pub format: RecordingFormat,
    /// The samples in file order.
    pub samples: Vec<Sample>,
}

/// The fields of one line of a text layout, split at commas and whitespace.
fn split_fields(line: &str) -> Vec<&str> {
    line.split(|c: char| c == ',' || c.is_whitespace())
        .filter(|f| !f.is_empty())
        .collect()
}

/// The number in `field`, or an error at `line`, `column`.
fn number(name: &str, line: usize, column: &str, field: &str) -> Result<f64, TrackError> {
    field
        .parse::<f64>()
        .ok()
        .filter(|x| x.is_finite())
        .ok_or_else(|| {
            TrackError::new(
                name,
                Some(line),
                Some(column),
                format!("`{field}` is not a finite number"),
            )
        })
}

/// The values of a TrajNet++ `track` line, in the order f, p, x, y; `None` for a `scene` line.
fn trajnet_values(name: &str, line: usize, text: &str) -> Result<Option<[f64; 4]>, TrackError> {
    let value: serde_json::Value = serde_json::from_str(text)
        .map_err(|e| TrackError::new(name, Some(line), None, format!("not JSON: {e}")))?;
    let Some(object) = value.as_object().filter(|o| o.len() == 1) else {
        return Err(TrackError::new(
            name,
            Some(line),
            None,
            "expected an object with one key, `scene` or `track`",
        ));
    };
    if object.contains_key("scene") {
        return Ok(None);
    }
    let Some(track) = object.get("track").and_then(|t| t.as_object()) else {
        return Err(TrackError::new(
            name,
            Some(line),
            None,
            "expected `{\"scene\": {...}}` or `{\"track\": {\"f\", \"p\", \"x\", \"y\"}}`",
        ));
    };
    let mut v = [0.0; 4];
    for (k, key) in ["f", "p", "x", "y"].iter().enumerate() {
        let column = format!("track.{key}");
        v[k] = match track.get(*key) {
            None => {
                return Err(TrackError::new(name, Some(line), Some(&column), "missing"));
            }
            Some(x) => x.as_f64().ok_or_else(|| {
                TrackError::new(
                    name,
                    Some(line),
                    Some(&column),
                    format!("`{x}` is not a number"),
                )
            })?,
        };
    }
    Ok(Some(v))
}

/// Reads the text of a recording in `format` (module docs). Blank lines are skipped, and so are
/// lines starting with `#` in the text layouts.
pub fn parse_recording(
    name: &str,
    text: &str,
    format: RecordingFormat,
) -> Result<Recording, TrackError> {
    let (columns, [fi, ii, xi, yi]) = format.columns();
    let mut samples: Vec<Sample> = Vec::new();
    let mut last_frame: BTreeMap<i64, f64> = BTreeMap::new();
    for (index, raw) in text.lines().enumerate() {
        let line = index + 1;
        let trimmed = raw.trim();
        if trimmed.is_empty() || (format != RecordingFormat::Trajnet && trimmed.starts_with('#')) {
            continue;
        }
        let values: Vec<f64> = if format == RecordingFormat::Trajnet {
            match trajnet_values(name, line, trimmed)? {
                None => continue,
                Some(v) => v.to_vec(),
            }
        } else {
            let fields = split_fields(trimmed);
            if fields.len() != columns.len() {
                return Err(TrackError::new(
                    name,
                    Some(line),
                    None,
                    format!(
                        "{} fields, expected {} for the {} layout ({})",
                        fields.len(),
                        columns.len(),
                        format.name(),
                        columns.join(", ")
                    ),
                ));
            }
            fields
                .iter()
                .zip(columns)
                .map(|(f, c)| number(name, line, c, f))
                .collect::<Result<_, _>>()?
        };
        if format == RecordingFormat::EthObsmat && values[3] != 0.0 {
            return Err(TrackError::new(
                name,
                Some(line),
                Some(columns[3]),
                format!(
                    "pos_z is {}, but it is 0 on every row of an ETH obsmat file",
                    values[3]
                ),
            ));
        }
        let id = values[ii];
        if id.fract() != 0.0 || id.abs() > 2f64.powi(53) {
            return Err(TrackError::new(
                name,
                Some(line),
                Some(columns[ii]),
                format!("the pedestrian id {id} is not an integer"),
            ));
        }
        let id = id as i64;
        let frame = values[fi];
        if let Some(&prev) = last_frame.get(&id)
            && !(frame > prev)
        {
            return Err(TrackError::new(
                name,
                Some(line),
                Some(columns[fi]),
                format!(
                    "frames of pedestrian {id} must be increasing: {frame} does not follow {prev}"
                ),
            ));
        }
        last_frame.insert(id, frame);
        samples.push(Sample {
            frame,
            id,
            x: values[xi],
            y: values[yi],
            line,
        });
    }
    let Some(last) = samples.last() else {
        return Err(TrackError::new(
            name,
            None,
            None,
            format!("no rows: not a {} recording", format.name()),
        ));
    };
    if samples.len() > 1 {
        for (k, column) in [columns[xi], columns[yi]].into_iter().enumerate() {
            let value = |s: &Sample| if k == 0 { s.x } else { s.y };
            let first = value(&samples[0]);
            if samples.iter().all(|s| value(s) == first) {
                return Err(TrackError::new(
                    name,
                    Some(last.line),
                    Some(column),
                    format!(
                        "this coordinate is {first} on all {} rows (lines {} to {}): a constant \
                         coordinate means the file is not in the {} layout",
                        samples.len(),
                        samples[0].line,
                        last.line,
                        format.name()
                    ),
                ));
            }
        }
    }
    Ok(Recording {
        file: name.to_string(),
        format,
        samples,
    })
}

impl Recording {
    /// The pedestrians' ids, ascending.
    pub fn ids(&self) -> Vec<i64> {
        let mut ids: Vec<i64> = self.samples.iter().map(|s| s.id).collect();
        ids.sort_unstable();
        ids.dedup();
        ids
    }

    /// The 2D track of pedestrian `id` ([`track_rows`]), or an error if it has no rows.
    pub fn track(
        &self,
        id: i64,
        fps: f64,
        semi_axes: [f64; 2],
    ) -> Result<Vec<TrackRow>, TrackError> {
        check_options(&self.file, fps, semi_axes)?;
        let points: Vec<(f64, f64, f64)> = self
            .samples
            .iter()
            .filter(|s| s.id == id)
            .map(|s| (s.frame, s.x, s.y))
            .collect();
        if points.is_empty() {
            return Err(TrackError::new(
                &self.file,
                None,
                None,
                format!("no rows of pedestrian {id}"),
            ));
        }
        Ok(track_rows(&points, fps, semi_axes))
    }

    /// Every pedestrian's 2D track, by id.
    pub fn tracks(
        &self,
        fps: f64,
        semi_axes: [f64; 2],
    ) -> Result<BTreeMap<i64, Vec<TrackRow>>, TrackError> {
        self.ids()
            .into_iter()
            .map(|id| Ok((id, self.track(id, fps, semi_axes)?)))
            .collect()
    }
}

/// Checks the frame rate and the semi-axes.
fn check_options(name: &str, fps: f64, semi_axes: [f64; 2]) -> Result<(), TrackError> {
    if !(fps.is_finite() && fps > 0.0) {
        return Err(TrackError::new(
            name,
            None,
            None,
            format!("the frame rate {fps} is not a positive number"),
        ));
    }
    if !semi_axes.iter().all(|s| s.is_finite() && *s > 0.0) {
        return Err(TrackError::new(
            name,
            None,
            None,
            "the semi-axes must be positive numbers",
        ));
    }
    Ok(())
}

/// A 2D track from one pedestrian's `(frame, x, y)` points in increasing frame order:
/// `t = (frame − first frame)/fps`; the heading along the velocity (the central difference of
/// the neighbouring positions, one-sided at the ends; while the pedestrian stands still the
/// previous heading is kept, and a pedestrian who never moves faces +x), unwrapped so that it
/// never jumps by 2π; the given semi-axes.
pub fn track_rows(points: &[(f64, f64, f64)], fps: f64, semi_axes: [f64; 2]) -> Vec<TrackRow> {
    let Some(first) = points.first().map(|p| p.0) else {
        return Vec::new();
    };
    let n = points.len();
    let mut heading = 0.0f64;
    let mut rows = Vec::with_capacity(n);
    for k in 0..n {
        let (a, b) = (k.saturating_sub(1), (k + 1).min(n - 1));
        let (dx, dy) = (points[b].1 - points[a].1, points[b].2 - points[a].2);
        if dx != 0.0 || dy != 0.0 {
            let raw = dy.atan2(dx);
            // Unwrap: the representative of raw nearest the previous heading.
            let turns = ((heading - raw) / std::f64::consts::TAU).round();
            heading = if k == 0 {
                raw
            } else {
                raw + turns * std::f64::consts::TAU
            };
        }
        rows.push(TrackRow {
            t: (points[k].0 - first) / fps,
            center: vec![points[k].1, points[k].2],
            rotation: vec![heading],
            semi_axes: semi_axes.to_vec(),
        });
    }
    rows
}

/// What a scene does with a pedestrian recorded in only part of its window.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Partial {
    /// Keep the pedestrian, present over its recorded span only and absent outside it (the
    /// default; the track's `"presence": "keyframes"`).
    #[default]
    Absent,
    /// Refuse the window.
    Refuse,
    /// Keep the pedestrian: outside its recorded span it stands at its first or last recorded
    /// pose (the track model's hold).
    Hold,
    /// Leave the pedestrian out of the world.
    Drop,
}

impl FromStr for Partial {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "absent" => Ok(Self::Absent),
            "refuse" => Ok(Self::Refuse),
            "hold" => Ok(Self::Hold),
            "drop" => Ok(Self::Drop),
            _ => Err(format!("`{s}`: expected absent, refuse, hold or drop")),
        }
    }
}

/// How [`build_scene`] makes a world of a recording.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneOptions {
    /// The world's name.
    pub name: String,
    /// Frames per second of the frame numbers: the recording's time is `frame / fps`.
    pub fps: f64,
    /// The window `[T0, T1]` of recording time, s; the world's time is `t = frame/fps − T0`
    /// and its duration `T1 − T0`.
    pub window: [f64; 2],
    /// The agent's start and goal, m (the recording's coordinates).
    pub start: [f64; 2],
    /// The goal.
    pub goal: [f64; 2],
    /// The agent's radius, m.
    pub radius: f64,
    /// The world's time step, s.
    pub dt: f64,
    /// Every pedestrian's semi-axes `[a, b]`, a along the heading, m.
    pub semi_axes: [f64; 2],
    /// Pedestrians recorded in only part of the window.
    pub partial: Partial,
    /// The directory of the track files, relative to the world file.
    pub tracks_dir: String,
}

/// A recorded scene: the world (its `track` motions already read) and the track files it
/// names, each `(path relative to the world file, rows)`.
#[derive(Clone, Debug)]
pub struct Scene {
    /// The world.
    pub world: super::WorldFile,
    /// The track files.
    pub tracks: Vec<(String, Vec<TrackRow>)>,
    /// The pedestrians recorded in only part of the window (held or dropped).
    pub partial: Vec<i64>,
}

impl Recording {
    /// The world of the window `options.window` (see [`build_scene`]).
    pub fn scene(&self, options: &SceneOptions) -> Result<Scene, TrackError> {
        build_scene(self, options)
    }
}

/// The rows of one pedestrian in the window (world time), with whether it is recorded in only
/// part of it; `None` when it is not recorded in the window at all. The rows run from the last
/// frame at or before `T0` to the first at or after `T1` (when there are such frames), so that
/// the linear interpolation between frames covers the whole window wherever the pedestrian is
/// recorded; the headings are those of the whole recording ([`track_rows`]).
fn window_rows(points: &[(f64, f64, f64)], o: &SceneOptions) -> Option<(Vec<TrackRow>, bool)> {
    let [t0, t1] = o.window;
    let times: Vec<f64> = points.iter().map(|p| p.0 / o.fps).collect();
    let (first, last) = (times[0], times[times.len() - 1]);
    if first > t1 || last < t0 {
        return None;
    }
    let lo = times.iter().rposition(|&t| t <= t0).unwrap_or(0);
    let hi = times
        .iter()
        .position(|&t| t >= t1)
        .unwrap_or(times.len() - 1);
    let rows = track_rows(points, o.fps, o.semi_axes);
    let kept = (lo..=hi)
        .map(|k| TrackRow {
            t: times[k] - t0,
            ..rows[k].clone()
        })
        .collect();
    Some((kept, first > t0 || last < t1))
}

/// Builds the world of a recorded scene: every pedestrian recorded in the window is a `track`
/// obstacle `ped<ID>` (file `tracks_dir/ped<ID>.csv`, linear interpolation between frames, so
/// that at a recorded frame it is exactly at its recorded position), the agent goes from
/// `start` to `goal`, and the world has no bounds. A pedestrian recorded in only part of the
/// window is present over its recorded span only (absent before it enters and after it
/// leaves), or refused, held or dropped, as `options.partial` says (docs/recordings.md,
/// "Scenes"). The world is validated (the agent and its goal clear of every
/// pedestrian at t = 0) before it is returned.
pub fn build_scene(rec: &Recording, o: &SceneOptions) -> Result<Scene, TrackError> {
    let file = rec.file.as_str();
    let fail = |m: String| Err(TrackError::new(file, None, None, m));
    check_options(file, o.fps, o.semi_axes)?;
    let [t0, t1] = o.window;
    if !(t0.is_finite() && t1.is_finite() && t1 > t0) {
        return fail(format!("the window [{t0}, {t1}] s must have T0 < T1"));
    }
    if !(o.dt > 0.0 && o.dt <= t1 - t0 && o.radius >= 0.0 && o.radius.is_finite()) {
        return fail(format!(
            "the time step {} must be in (0, T1 − T0] and the radius {} ≥ 0",
            o.dt, o.radius
        ));
    }
    let mut tracks = Vec::new();
    let mut partial = Vec::new();
    let mut obstacles = Vec::new();
    for id in rec.ids() {
        let points: Vec<(f64, f64, f64)> = rec
            .samples
            .iter()
            .filter(|s| s.id == id)
            .map(|s| (s.frame, s.x, s.y))
            .collect();
        let Some((rows, part)) = window_rows(&points, o) else {
            continue;
        };
        if part {
            partial.push(id);
            if o.partial == Partial::Drop {
                continue;
            }
        }
        let path = format!("{}/ped{id}.csv", o.tracks_dir);
        let mut motion =
            serde_json::json!({ "model": "track", "file": path, "interpolation": "linear" });
        if part && o.partial == Partial::Absent {
            motion["presence"] = serde_json::json!("keyframes");
        }
        obstacles.push(serde_json::json!({ "name": format!("ped{id}"), "motion": motion }));
        tracks.push((path, rows));
    }
    if o.partial == Partial::Refuse && !partial.is_empty() {
        let list: Vec<String> = partial.iter().take(10).map(|i| i.to_string()).collect();
        return fail(format!(
            "{} pedestrians (ids {}{}) are recorded in only part of the window [{t0}, {t1}] s (--partial refuse): choose a window in which every pedestrian present is present throughout, or pass --partial absent, hold or drop",
            partial.len(),
            list.join(", "),
            if partial.len() > 10 { ", ..." } else { "" }
        ));
    }
    let json = serde_json::json!({
        "name": o.name,
        "description": format!(
            "Recorded scene: {file}, window [{t0}, {t1}] s at {} frames/s, {} pedestrians", o.fps, tracks.len()
        ),
        "time": { "dt": o.dt, "duration": t1 - t0 },
        "agent": { "position": o.start, "radius": o.radius },
        "goal": o.goal,
        "goal_tolerance": 0.05,
        "field": { "d_i": 1.0, "a_i": 0.1 },
        "obstacles": obstacles,
    });
    let mut world: super::WorldFile = serde_json::from_value(json)
        .map_err(|e| TrackError::new(file, None, None, e.to_string()))?;
    for (obstacle, (path, rows)) in world.obstacles.iter_mut().zip(&tracks) {
        let text = super::track::write_track(rows);
        let track = super::track::parse_track(path, &text)?;
        if let Some(super::motion::MotionSpec::Track(m)) = obstacle.motion.as_mut() {
            m.track = Some(std::sync::Arc::new(track));
        }
    }
    world
        .validate(&o.name)
        .map_err(|e| TrackError::new(file, None, None, format!("the scene's world: {e}")))?;
    Ok(Scene {
        world,
        tracks,
        partial,
    })
}

//! Recorded trajectories (`track` CSV files, docs/world-format.md, "Motion models") and the
//! converter of one pedestrian of a recording (`super::recording`, docs/recordings.md).
//!
//! A track file is a CSV file with exactly this header (2D, then 3D):
//!
//! `t,x,y,heading,a,b` — time (s), center (m), heading θ (rad), semi-axes (m);
//!
//! `t,x,y,z,rx,ry,rz,a,b,c` — time, center, rotation vector (axis·angle, rad), semi-axes;
//!
//! one keyframe per row, times strictly increasing, every number finite and every semi-axis
//! positive. Errors name the file, the line (1-based, the header is line 1) and the column.

use std::fmt::Write as _;
use std::path::Path;

use super::limits::Limits;
#[cfg(doc)]
use super::recording::track_rows;
use super::recording::{RecordingFormat, parse_recording};

/// The header of a 2D track file.
pub const HEADER_2D: &str = "t,x,y,heading,a,b";
/// The header of a 3D track file.
pub const HEADER_3D: &str = "t,x,y,z,rx,ry,rz,a,b,c";

/// One row of a track: a keyframe.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackRow {
    /// Time, s.
    pub t: f64,
    /// Center (2 or 3 components).
    pub center: Vec<f64>,
    /// Heading `[θ]` (2D) or rotation vector (3D).
    pub rotation: Vec<f64>,
    /// Semi-axes.
    pub semi_axes: Vec<f64>,
}

/// A track file's rows with the line each came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Track {
    /// The file as named in messages.
    pub file: String,
    /// 2 or 3.
    pub dimension: usize,
    /// The rows, in file order.
    pub rows: Vec<TrackRow>,
    /// The line of each row (1-based; the header is line 1).
    pub lines: Vec<usize>,
}

/// A track file that cannot be read or accepted.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{file}: {place}{message}")]
pub struct TrackError {
    file: String,
    place: String,
    message: String,
}

impl TrackError {
    /// An error in `file`, at `line` and `column` when known.
    pub(crate) fn new(
        file: &str,
        line: Option<usize>,
        column: Option<&str>,
        message: impl Into<String>,
    ) -> Self {
        let place = match (line, column) {
            (Some(l), Some(c)) => format!("line {l}, column {c}: "),
            (Some(l), None) => format!("line {l}: "),
            _ => String::new(),
        };
        Self {
            file: file.to_string(),
            place,
            message: message.into(),
        }
    }
}

/// Reads and checks the track file at `path`, named `name` in messages (a file named on the
/// command line; a file a world names is read through [`super::files::FileRoots`]).
pub fn read_track(path: &Path, name: &str) -> Result<Track, TrackError> {
    let text = std::fs::read_to_string(path)
        .map_err(|e| TrackError::new(name, None, None, format!("cannot read the file: {e}")))?;
    parse_track(name, &text)
}

/// Parses and checks the text of a track file (module docs), with the default limits.
pub fn parse_track(name: &str, text: &str) -> Result<Track, TrackError> {
    parse_track_limited(name, text, &Limits::default())
}

/// The longest cell quoted in an error, in characters.
const QUOTE: usize = 40;

/// A cell of a track file as quoted in an error: at most [`QUOTE`] characters.
fn quote(cell: &str) -> String {
    if cell.chars().count() <= QUOTE {
        cell.to_string()
    } else {
        let head: String = cell.chars().take(QUOTE).collect();
        format!("{head}…")
    }
}

/// The numbers of one row of a track file (line `line`), each finite; an error names its
/// column (`header`'s name).
fn cell_values(
    name: &str,
    line: usize,
    record: &csv::StringRecord,
    header: &[&str],
) -> Result<Vec<f64>, TrackError> {
    let mut values = Vec::with_capacity(record.len());
    for (k, field) in record.iter().enumerate() {
        let v: f64 = field.parse().map_err(|_| {
            TrackError::new(
                name,
                Some(line),
                Some(header[k]),
                format!("`{}` is not a number", quote(field)),
            )
        })?;
        if !v.is_finite() {
            return Err(TrackError::new(
                name,
                Some(line),
                Some(header[k]),
                format!("{v} is not finite"),
            ));
        }
        values.push(v);
    }
    Ok(values)
}

/// As [`parse_track`], refusing more than `limits.track_rows` rows. Errors describe what is
/// wrong; they quote no part of a file whose header is not a track header, and at most
/// 40 characters of a cell of a track file.
pub fn parse_track_limited(name: &str, text: &str, limits: &Limits) -> Result<Track, TrackError> {
    let mut reader = csv::ReaderBuilder::new()
        .has_headers(false)
        .trim(csv::Trim::All)
        .flexible(true)
        .from_reader(text.as_bytes());
    let mut records = reader.records();
    let header = match records.next() {
        None => {
            return Err(TrackError::new(
                name,
                Some(1),
                None,
                format!("empty file: expected the header `{HEADER_2D}` or `{HEADER_3D}`"),
            ));
        }
        Some(r) => r.map_err(|e| TrackError::new(name, Some(1), None, e.to_string()))?,
    };
    let header: Vec<&str> = header.iter().collect();
    let dimension = match header.join(",").as_str() {
        HEADER_2D => 2,
        HEADER_3D => 3,
        _ => {
            return Err(TrackError::new(
                name,
                Some(1),
                None,
                format!(
                    "not a track file: the header does not match `{HEADER_2D}` (2D) or `{HEADER_3D}` (3D)"
                ),
            ));
        }
    };
    let columns = header.len();
    let mut rows = Vec::new();
    let mut lines = Vec::new();
    for record in records {
        let record = record.map_err(|e| {
            let line = e.position().map(|p| p.line() as usize);
            TrackError::new(name, line, None, e.to_string())
        })?;
        let line = record
            .position()
            .map_or(rows.len() + 2, |p| p.line() as usize);
        if record.len() == 1 && record.get(0) == Some("") {
            continue;
        }
        if record.len() != columns {
            return Err(TrackError::new(
                name,
                Some(line),
                None,
                format!("{} fields, expected {columns} (the header's)", record.len()),
            ));
        }
        let values = cell_values(name, line, &record, &header)?;
        let k = if dimension == 2 { 1 } else { 3 };
        let row = TrackRow {
            t: values[0],
            center: values[1..1 + dimension].to_vec(),
            rotation: values[1 + dimension..1 + dimension + k].to_vec(),
            semi_axes: values[1 + dimension + k..].to_vec(),
        };
        if let Some(prev) = rows.last().map(|r: &TrackRow| r.t)
            && !(row.t > prev)
        {
            return Err(TrackError::new(
                name,
                Some(line),
                Some("t"),
                format!(
                    "times must be strictly increasing: {} does not follow {prev}",
                    row.t
                ),
            ));
        }
        if let Some(j) = row.semi_axes.iter().position(|s| !(*s > 0.0)) {
            let col = header[1 + dimension + k + j];
            return Err(TrackError::new(
                name,
                Some(line),
                Some(col),
                format!("semi-axis {} is not positive", row.semi_axes[j]),
            ));
        }
        limits
            .check_track_rows(rows.len() + 1)
            .map_err(|e| TrackError::new(name, Some(line), None, e.to_string()))?;
        rows.push(row);
        lines.push(line);
    }
    if rows.is_empty() {
        return Err(TrackError::new(
            name,
            None,
            None,
            "no rows: a track needs at least one",
        ));
    }
    Ok(Track {
        file: name.to_string(),
        dimension,
        rows,
        lines,
    })
}

/// The text of a track file holding `rows` (shortest round-trip formatting of every number).
pub fn write_track(rows: &[TrackRow]) -> String {
    let dimension = rows.first().map_or(2, |r| r.center.len());
    let mut out = String::new();
    out.push_str(if dimension == 3 { HEADER_3D } else { HEADER_2D });
    out.push('\n');
    for r in rows {
        let values = std::iter::once(r.t)
            .chain(r.center.iter().copied())
            .chain(r.rotation.iter().copied())
            .chain(r.semi_axes.iter().copied());
        let fields: Vec<String> = values.map(|v| format!("{v:?}")).collect();
        let _ = writeln!(out, "{}", fields.join(","));
    }
    out
}

/// How [`convert_pedestrians`] reads a recording.
#[derive(Clone, Debug, PartialEq)]
pub struct ConvertOptions {
    /// The recording's layout.
    pub format: RecordingFormat,
    /// Frames per second: `t = (frame − first frame of the pedestrian) / fps`.
    pub fps: f64,
    /// The pedestrian to extract.
    pub id: i64,
    /// The semi-axes `[a, b]` of the pedestrian's ellipse (a along the heading).
    pub semi_axes: [f64; 2],
}

/// Converts the rows of one pedestrian of a recording in `options.format` (checked as
/// [`parse_recording`] does) to a 2D track ([`track_rows`]).
pub fn convert_pedestrians(
    name: &str,
    text: &str,
    options: &ConvertOptions,
) -> Result<Vec<TrackRow>, TrackError> {
    parse_recording(name, text, options.format)?.track(options.id, options.fps, options.semi_axes)
}

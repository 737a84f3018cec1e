//! `cavf track convert` (one pedestrian of a recording to a track CSV file) and `cavf track
//! import` (every pedestrian of a recording, one track file each). The readers are
//! [`crate::world::recording`]; the layouts are in docs/recordings.md.

use std::path::PathBuf;

use clap::{Args, Subcommand};

use super::CliError;
use crate::output::atomic::write_bytes_atomically;
use crate::world::recording::{
    Partial, RecordingFormat, SceneOptions, build_scene, parse_recording,
};
use crate::world::track::{ConvertOptions, convert_pedestrians, write_track};

/// `cavf track ...`.
#[derive(Debug, Args)]
pub struct TrackArgs {
    /// What to do.
    #[command(subcommand)]
    pub command: TrackCommand,
}

/// The `track` subcommands.
#[derive(Debug, Subcommand)]
pub enum TrackCommand {
    /// Convert one pedestrian of a recording to a 2D track file `t,x,y,heading,a,b`:
    /// t = (frame - first frame)/fps, heading along the velocity.
    #[command(
        after_help = "Formats (docs/recordings.md):\n  eth-obsmat    frame id pos_x pos_z pos_y v_x v_z v_y (ETH obsmat.txt; y is column 5)\n  frame-id-x-y  frame id x y (comma or whitespace separated)\n  trajnet       TrajNet++ ndjson: {\"track\": {\"f\": F, \"p\": ID, \"x\": X, \"y\": Y}} lines\n\nExample (ETH seq_eth: frames numbered at 15 per second):\n  cavf track convert obsmat.txt --format eth-obsmat --fps 15 --id 2 --semi-axes 0.3,0.2 -o ped2.csv\n\nExit codes: 0 written; 2 bad input (the message names the file, line and column; nothing written)."
    )]
    Convert(ConvertArgs),
    /// Convert every pedestrian of a recording to a 2D track file `DIR/ped<ID>.csv`.
    #[command(
        after_help = "Formats: as for `cavf track convert` (docs/recordings.md).\n\nExample:\n  cavf track import obsmat.txt --format eth-obsmat --fps 15 --semi-axes 0.3,0.2 -o eth-tracks\n\nExit codes: 0 written; 2 bad input (the message names the file, line and column; nothing written)."
    )]
    Import(ImportArgs),
    /// Make a world of a recorded scene: every pedestrian recorded in a time window is a
    /// `track` obstacle `ped<ID>`, and the agent crosses from --start to --goal.
    #[command(
        after_help = "Writes WORLD.json and its track files WORLD.tracks/ped<ID>.csv (docs/recordings.md, \"Scenes\"). The recording's time is frame/fps; the world's time is t = frame/fps - T0. A pedestrian recorded in only part of the window is present from its first to its last recorded frame and absent outside (--partial absent, the default: the track's \"presence\": \"keyframes\"); --partial refuse refuses the window, hold keeps it standing at its first/last recorded pose, drop leaves it out.\n\nExample (ETH seq_eth):\n  cavf track scene obsmat.txt --format eth-obsmat --fps 15 --window 100,120 --start 2,4 --goal 12,4 --semi-axes 0.3,0.2 -o eth-scene.json\n  cavf run eth-scene.json --out eth-run\n\nExit codes: 0 written; 2 bad input (nothing written)."
    )]
    Scene(SceneArgs),
}

/// `cavf track scene IN --format F --fps F --window T0,T1 --start X,Y --goal X,Y --semi-axes
/// A,B -o WORLD.json`.
#[derive(Debug, Args)]
pub struct SceneArgs {
    /// The recording and how to read it.
    #[command(flatten)]
    pub recording: RecordingArgs,
    /// The window `T0,T1` of recording time (s, time = frame/fps).
    #[arg(long, value_delimiter = ',', required = true)]
    pub window: Vec<f64>,
    /// The agent's start `x,y` (m, the recording's coordinates).
    #[arg(
        long,
        value_delimiter = ',',
        required = true,
        allow_negative_numbers = true
    )]
    pub start: Vec<f64>,
    /// The agent's goal `x,y`.
    #[arg(
        long,
        value_delimiter = ',',
        required = true,
        allow_negative_numbers = true
    )]
    pub goal: Vec<f64>,
    /// The agent's radius, m.
    #[arg(long, default_value_t = 0.2)]
    pub radius: f64,
    /// The world's time step, s.
    #[arg(long, default_value_t = 0.01)]
    pub dt: f64,
    /// Pedestrians recorded in only part of the window: absent (outside their recorded span),
    /// refuse, hold or drop.
    #[arg(long, default_value = "absent")]
    pub partial: String,
    /// The world file to write (its track files go to `<stem>.tracks/` beside it).
    #[arg(short, long)]
    pub out: PathBuf,
}

/// The recording options shared by `convert` and `import`.
#[derive(Debug, Args)]
pub struct RecordingArgs {
    /// The recording file.
    pub input: PathBuf,
    /// Its layout: eth-obsmat, frame-id-x-y or trajnet.
    #[arg(long, value_parser = RecordingFormat::from_str_arg)]
    pub format: RecordingFormat,
    /// Frames per second of the recording's frame numbers (none of the layouts states it).
    #[arg(long)]
    pub fps: f64,
    /// The pedestrians' semi-axes `a,b` (m; a along the heading).
    #[arg(long, value_delimiter = ',', required = true)]
    pub semi_axes: Vec<f64>,
}

/// `cavf track convert IN --format F --fps F --id N --semi-axes A,B -o OUT`.
#[derive(Debug, Args)]
pub struct ConvertArgs {
    /// The recording and how to read it.
    #[command(flatten)]
    pub recording: RecordingArgs,
    /// The pedestrian's id.
    #[arg(long)]
    pub id: i64,
    /// The track file to write.
    #[arg(short, long)]
    pub out: PathBuf,
}

/// `cavf track import IN --format F --fps F --semi-axes A,B -o DIR`.
#[derive(Debug, Args)]
pub struct ImportArgs {
    /// The recording and how to read it.
    #[command(flatten)]
    pub recording: RecordingArgs,
    /// The directory to write `ped<ID>.csv` files into (created if absent).
    #[arg(short, long)]
    pub out: PathBuf,
}

impl RecordingFormat {
    /// clap's parser for `--format`.
    fn from_str_arg(s: &str) -> Result<Self, String> {
        s.parse()
    }
}

/// The file's name in messages, its text and the semi-axes.
fn read(a: &RecordingArgs) -> Result<(String, String, [f64; 2]), CliError> {
    let name = a.input.display().to_string();
    let text = std::fs::read_to_string(&a.input)
        .map_err(|e| CliError::input(format!("{name}: cannot read the file: {e}")))?;
    let [sa, sb] = a.semi_axes[..] else {
        return Err(CliError::input("--semi-axes takes two numbers: a,b"));
    };
    Ok((name, text, [sa, sb]))
}

/// Two numbers `x,y` of a flag.
fn pair(flag: &str, v: &[f64]) -> Result<[f64; 2], CliError> {
    match v {
        [a, b] => Ok([*a, *b]),
        _ => Err(CliError::input(format!("--{flag} takes two numbers: x,y"))),
    }
}

/// `cavf track scene`: builds and checks the world, then writes the track files and the world.
fn scene(a: &SceneArgs) -> Result<i32, CliError> {
    let (name, text, semi_axes) = read(&a.recording)?;
    let input = |e: String| CliError::input(e);
    let partial: Partial = a
        .partial
        .parse()
        .map_err(|e| input(format!("--partial {e}")))?;
    let stem = a
        .out
        .file_stem()
        .map_or("scene".to_string(), |s| s.to_string_lossy().into_owned());
    let options = SceneOptions {
        name: stem.clone(),
        fps: a.recording.fps,
        window: pair("window", &a.window)?,
        start: pair("start", &a.start)?,
        goal: pair("goal", &a.goal)?,
        radius: a.radius,
        dt: a.dt,
        semi_axes,
        partial,
        tracks_dir: format!("{stem}.tracks"),
    };
    let recording =
        parse_recording(&name, &text, a.recording.format).map_err(|e| input(e.to_string()))?;
    let scene = build_scene(&recording, &options).map_err(|e| input(e.to_string()))?;
    let dir = a
        .out
        .parent()
        .map_or_else(|| PathBuf::from("."), PathBuf::from);
    let tracks = dir.join(&options.tracks_dir);
    std::fs::create_dir_all(&tracks).map_err(|e| {
        input(format!(
            "{}: cannot create the directory: {e}",
            tracks.display()
        ))
    })?;
    for (path, rows) in &scene.tracks {
        write_bytes_atomically(&dir.join(path), write_track(rows).as_bytes())
            .map_err(|e| input(e.to_string()))?;
    }
    let mut json = serde_json::to_string_pretty(&scene.world).map_err(|e| input(e.to_string()))?;
    json.push('\n');
    write_bytes_atomically(&a.out, json.as_bytes()).map_err(|e| input(e.to_string()))?;
    println!(
        "{name}: {} pedestrians in the window ({} recorded in only part of it, {}) -> {}",
        scene.tracks.len(),
        scene.partial.len(),
        match partial {
            Partial::Absent => "absent outside their recorded span",
            Partial::Refuse => "none",
            Partial::Hold => "held",
            Partial::Drop => "dropped",
        },
        a.out.display()
    );
    Ok(0)
}

/// Runs a `track` subcommand.
pub fn track(args: &TrackArgs) -> Result<i32, CliError> {
    match &args.command {
        TrackCommand::Scene(a) => scene(a),
        TrackCommand::Convert(a) => {
            let (name, text, semi_axes) = read(&a.recording)?;
            let options = ConvertOptions {
                format: a.recording.format,
                fps: a.recording.fps,
                id: a.id,
                semi_axes,
            };
            let rows = convert_pedestrians(&name, &text, &options)
                .map_err(|e| CliError::input(e.to_string()))?;
            write_bytes_atomically(&a.out, write_track(&rows).as_bytes())
                .map_err(|e| CliError::input(e.to_string()))?;
            Ok(0)
        }
        TrackCommand::Import(a) => {
            let (name, text, semi_axes) = read(&a.recording)?;
            let recording = parse_recording(&name, &text, a.recording.format)
                .map_err(|e| CliError::input(e.to_string()))?;
            let tracks = recording
                .tracks(a.recording.fps, semi_axes)
                .map_err(|e| CliError::input(e.to_string()))?;
            std::fs::create_dir_all(&a.out).map_err(|e| {
                CliError::input(format!(
                    "{}: cannot create the directory: {e}",
                    a.out.display()
                ))
            })?;
            for (id, rows) in &tracks {
                let path = a.out.join(format!("ped{id}.csv"));
                write_bytes_atomically(&path, write_track(rows).as_bytes())
                    .map_err(|e| CliError::input(e.to_string()))?;
            }
            println!(
                "{}: {} pedestrians, {} samples -> {}/ped<ID>.csv",
                name,
                tracks.len(),
                recording.samples.len(),
                a.out.display()
            );
            Ok(0)
        }
    }
}

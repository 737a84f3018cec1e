//! `cavf field WORLD --time T [--out FILE.svg] [--controller KIND --csv FILE.csv]`: the field
//! of a 2D world as arrows, and a controller's numbers on a grid (`run::evaluate`, the same
//! function as Python's `cavf.evaluate`).

use std::io::Write;

use nalgebra::Vector2;

use super::args::FieldArgs;
use super::resolve::resolve_with;
use super::{CliError, emit};
use crate::controllers::{ControllerKind, ControllerParams};
use crate::output::{FieldView, OutputError, Scene, plot_field_2d, write_atomically};
use crate::run::evaluate::{Table, evaluate_table, grid_2d};
use crate::run::setup::{controller_for, setup};
use crate::sim::Controller;
use crate::world::{AnyWorld, World};

/// Draws the field `h(P, t)` (agent at rest, so no inflation) of a 2D world at `--time`, or
/// the velocity field of `--controller`; writes the controller's numbers on the grid to
/// `--csv`.
pub fn field(args: &FieldArgs) -> Result<i32, CliError> {
    let world = resolve_with(&args.world, &args.load.options())?;
    let AnyWorld::Two(mut w) = world else {
        return Err(CliError::input(format!(
            "{}: `cavf field` draws 2D worlds only",
            args.world
        )));
    };
    if !args.time.is_finite() {
        return Err(CliError::input(format!(
            "--time {}: not a finite time",
            args.time
        )));
    }
    if args.grid < 2 {
        return Err(CliError::input(format!(
            "--grid {}: at least 2 points per side",
            args.grid
        )));
    }
    if let Some(c) = &args.controller {
        w.controller = parse_controller_arg(c)?;
    }
    // Parse every argument before writing anything.
    let velocity = match &args.velocity {
        Some(s) => Vector2::from_column_slice(&numbers("--velocity", s, 2)?),
        None => Vector2::zeros(),
    };
    let area = match &args.area {
        Some(s) => Some(parse_area(s)?),
        None => None,
    };
    let table = match &args.csv {
        Some(_) => Some(grid_table(&w, args, velocity, area)?),
        None => None,
    };
    if let Some(out) = &args.out {
        draw(&w, args, out)?;
        emit(&format!("wrote {}\n", out.display()))?;
    }
    if let (Some(path), Some((points, table))) = (&args.csv, &table) {
        write_atomically(path, |out| write_csv(out, path, points, velocity, table))
            .map_err(|e| CliError::input(e.to_string()))?;
        emit(&format!("wrote {}\n", path.display()))?;
    }
    Ok(0)
}

/// `--controller`: a kind's name (its defaults) or a `controller` section as JSON, checked.
fn parse_controller_arg(arg: &str) -> Result<ControllerParams, CliError> {
    let params = if arg.trim_start().starts_with('{') {
        serde_json::from_str(arg)
            .map_err(|e| CliError::input(format!("--controller {arg}: {e}")))?
    } else {
        ControllerKind::parse(arg)
            .map(ControllerKind::defaults)
            .ok_or_else(|| {
                CliError::input(format!(
                    "--controller {arg:?}: not a controller (one of {}, or a JSON section)",
                    ControllerKind::names()
                ))
            })?
    };
    params
        .validate()
        .map_err(|e| CliError::input(format!("--controller {arg}: {e}")))?;
    Ok(params)
}

/// `n` finite comma-separated numbers.
fn numbers(flag: &str, s: &str, n: usize) -> Result<Vec<f64>, CliError> {
    let v: Result<Vec<f64>, _> = s.split(',').map(|x| x.trim().parse::<f64>()).collect();
    match v {
        Ok(v) if v.len() == n && v.iter().all(|x| x.is_finite()) => Ok(v),
        _ => Err(CliError::input(format!(
            "{flag} {s}: expected {n} finite numbers separated by commas"
        ))),
    }
}

fn parse_area(s: &str) -> Result<(Vector2<f64>, Vector2<f64>), CliError> {
    let v = numbers("--area", s, 4)?;
    if !(v[0] < v[2] && v[1] < v[3]) {
        return Err(CliError::input(format!(
            "--area {s}: expected xmin < xmax and ymin < ymax"
        )));
    }
    Ok((Vector2::new(v[0], v[1]), Vector2::new(v[2], v[3])))
}

/// The grid and the controller's numbers there.
fn grid_table(
    w: &World<2>,
    args: &FieldArgs,
    velocity: Vector2<f64>,
    area: Option<(Vector2<f64>, Vector2<f64>)>,
) -> Result<(Vec<Vector2<f64>>, Table), CliError> {
    let points = grid_2d(w, args.time, args.grid, area);
    let positions: Vec<f64> = points.iter().flat_map(|p| [p.x, p.y]).collect();
    let velocities: Vec<f64> = points
        .iter()
        .flat_map(|_| [velocity.x, velocity.y])
        .collect();
    let table = evaluate_table(
        &AnyWorld::Two(w.clone()),
        args.time,
        &positions,
        &velocities,
    )
    .map_err(|e| CliError::input(e.to_string()))?;
    Ok((points, table))
}

/// The SVG of the CAVF's field (without `--controller`) or of the controller's velocity field.
fn draw(w: &World<2>, args: &FieldArgs, out: &std::path::Path) -> Result<(), CliError> {
    let s = setup(w).map_err(|e| CliError::input(e.to_string()))?;
    let obstacles: Vec<_> = s.obstacles.iter().map(|(_, o)| o.clone()).collect();
    let scene = Scene {
        obstacles: &obstacles,
        goal: w.goal,
        bounds: w.bounds.map(|b| (b.min, b.max)),
    };
    let view = FieldView {
        t: args.time,
        grid: args.grid,
        area: None,
    };
    let t = args.time;
    let result = if args.controller.is_some() {
        let (c, _, _) = controller_for(w).map_err(|e| CliError::input(e.to_string()))?;
        if c.velocity_field(t, &w.goal).is_none()
            && c.velocity_field(t, &w.agent.position).is_none()
        {
            return Err(CliError::input(format!(
                "--controller {}: this controller has no velocity field to draw (use --csv)",
                w.controller.kind()
            )));
        }
        let h = |p: Vector2<f64>| c.velocity_field(t, &p).unwrap_or_default();
        plot_field_2d(out, &w.name, &scene, h, &view, &[])
    } else {
        let h = |p: Vector2<f64>| {
            s.controller
                .scene
                .field(t, &p, &Vector2::zeros())
                .unwrap_or_default()
        };
        plot_field_2d(out, &w.name, &scene, h, &view, &[])
    };
    result.map_err(|e| CliError::input(e.to_string()))
}

/// The CSV of docs/usage.md: `x,y,vx,vy,ux,uy,saturated`, then `field_x,field_y` when the
/// controller has a field, then one column per diagnostic, then `error`. Numbers are written
/// in Rust's shortest round-trip form (`{:?}`), so that they read back to the same bits.
fn write_csv(
    out: &mut dyn Write,
    path: &std::path::Path,
    points: &[Vector2<f64>],
    velocity: Vector2<f64>,
    t: &Table,
) -> Result<(), OutputError> {
    let mut w = csv::Writer::from_writer(out);
    let mut header: Vec<String> = ["x", "y", "vx", "vy", "ux", "uy", "saturated"]
        .map(String::from)
        .to_vec();
    if t.field.is_some() {
        header.extend(["field_x".to_string(), "field_y".to_string()]);
    }
    header.extend(t.names.iter().map(|n| n.to_string()));
    header.push("error".to_string());
    let csv_error = |e: csv::Error| OutputError::Io {
        path: path.to_path_buf(),
        source: std::io::Error::other(e.to_string()),
    };
    w.write_record(&header).map_err(csv_error)?;
    let k = t.names.len();
    for (i, p) in points.iter().enumerate() {
        let mut row: Vec<String> = [p.x, p.y, velocity.x, velocity.y, t.u[2 * i], t.u[2 * i + 1]]
            .iter()
            .map(|x| format!("{x:?}"))
            .collect();
        row.push(u8::from(t.saturated[i]).to_string());
        if let Some(f) = &t.field {
            row.extend([format!("{:?}", f[2 * i]), format!("{:?}", f[2 * i + 1])]);
        }
        row.extend(
            t.diagnostics[i * k..(i + 1) * k]
                .iter()
                .map(|x| format!("{x:?}")),
        );
        row.push(t.errors[i].clone().unwrap_or_default());
        w.write_record(&row).map_err(csv_error)?;
    }
    w.flush().map_err(|e| csv_error(e.into()))
}

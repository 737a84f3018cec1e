//! Reading world files: JSON text → [`WorldFile`] (with JSON paths in errors) → validation.

use std::path::Path;

use super::error::{Problem, TOP_LEVEL, WorldError, readable_path};
use super::file::WorldFile;
use super::files::{LoadOptions, read_limited};

/// Reads, parses and validates the world file at `path` with the default [`LoadOptions`];
/// errors name `path` as the file.
pub fn load_world(path: &Path) -> Result<WorldFile, WorldError> {
    load_world_with(path, &LoadOptions::default())
}

/// As [`load_world`], with `options`: the data directories its files may also come from, and
/// the resource limits (the file's size is checked before it is read).
pub fn load_world_with(path: &Path, options: &LoadOptions) -> Result<WorldFile, WorldError> {
    let name = path.display().to_string();
    let text = read_limited(path, &name, &options.limits)?;
    let base = path.parent().unwrap_or(Path::new("."));
    parse_world_with(&name, &text, base, options)
}

/// Parses and validates a world from JSON `text`; `name_for_messages` names the source in
/// error messages (a file name, or e.g. `builtin:walls`).
///
/// The returned world has every defaulted vector filled in (see [`WorldFile`]), so that
/// serialising it shows every value in use. The CSV files of `track` motions are read relative
/// to (and confined to) the working directory. It is known to convert with
/// [`WorldFile::into_typed`].
pub fn parse_world(name_for_messages: &str, text: &str) -> Result<WorldFile, WorldError> {
    parse_world_in(name_for_messages, text, Path::new("."))
}

/// As [`parse_world`], with the CSV files of `track` motions read relative to `base` (the world
/// file's directory).
pub fn parse_world_in(
    name_for_messages: &str,
    text: &str,
    base: &Path,
) -> Result<WorldFile, WorldError> {
    parse_world_with(name_for_messages, text, base, &LoadOptions::default())
}

/// As [`parse_world_in`], with `options`: the files a world names are confined to `base` and
/// `options.data_dirs` ([`super::files`]), and the limits are checked after parsing, before
/// anything else ([`super::limits`]). This is the function every command and the Python
/// binding load worlds through.
pub fn parse_world_with(
    name_for_messages: &str,
    text: &str,
    base: &Path,
    options: &LoadOptions,
) -> Result<WorldFile, WorldError> {
    let limits = &options.limits;
    limits
        .check_file(text.len() as u64)
        .map_err(|e| WorldError::new(name_for_messages, TOP_LEVEL, Problem::Limit(e)))?;
    let mut deserializer = serde_json::Deserializer::from_str(text);
    let mut world: WorldFile =
        serde_path_to_error::deserialize(&mut deserializer).map_err(|e| {
            let located = e.path().clone();
            let inner = e.into_inner();
            let message = inner.to_string();
            let path = readable_path(&located, &message);
            // An error below a `motion` section names its own path there.
            match super::motion::split_motion_path(&message) {
                Some((below, rest)) => WorldError::new(
                    name_for_messages,
                    format!("{path}.{below}"),
                    Problem::Motion(rest.to_string()),
                ),
                None => WorldError::new(name_for_messages, path, Problem::Json(inner)),
            }
        })?;
    // Trailing characters after the document are an error too.
    deserializer
        .end()
        .map_err(|e| WorldError::new(name_for_messages, TOP_LEVEL, Problem::Json(e)))?;
    limits.check_world(&world, name_for_messages)?;
    super::motion::resolve_tracks(&mut world, name_for_messages, base, options)?;
    let typed = world.validate(name_for_messages)?;
    world.fill_defaults(typed.dimension());
    Ok(world)
}

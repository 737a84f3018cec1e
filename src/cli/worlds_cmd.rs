//! `cavf worlds` and `cavf show NAME`.

use super::CliError;
use crate::world::{builtin, builtin_worlds, parse_world};

/// Lists the built-in worlds with their descriptions.
pub fn list() -> Result<i32, CliError> {
    for (name, text) in builtin_worlds() {
        let file = parse_world(name, text).map_err(|e| CliError::input(e.to_string()))?;
        println!("{name:<22} {}D  {}", file.dimension(), file.description);
    }
    Ok(0)
}

/// Prints a built-in world's JSON.
pub fn show(name: &str) -> Result<i32, CliError> {
    match builtin(name) {
        Some(text) => {
            print!("{text}");
            Ok(0)
        }
        None => Err(CliError::input(format!(
            "{name}: no built-in world of that name (see `cavf worlds`)"
        ))),
    }
}

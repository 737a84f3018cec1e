//! Whole-or-nothing file writes: write a temporary file in the target's directory, then rename
//! it over the target.
//!
//! The rename is atomic on POSIX file systems, so a reader sees either the old file or the
//! complete new one; if the content callback fails, the temporary file is removed and the
//! target is left untouched. (No `fsync`: the guarantee is about visibility, not durability
//! across a power failure.)

use std::io::{BufWriter, Write};
use std::path::Path;

use super::error::OutputError;

/// Writes the file `path` with the bytes produced by `content`, atomically.
///
/// `content` writes into a buffered temporary file in the same directory; on success the file
/// is renamed to `path`, on any error (from `content`, from writing, or from the rename) nothing
/// is left behind and the error is returned.
pub fn write_atomically<F>(path: &Path, content: F) -> Result<(), OutputError>
where
    F: FnOnce(&mut dyn Write) -> Result<(), OutputError>,
{
    let io = |source: std::io::Error| OutputError::Io {
        path: path.to_path_buf(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let file_name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    // Hidden, recognisable temporary name: `.report.json.XXXXXX.tmp`.
    let prefix = format!(".{file_name}.");
    let mut builder = tempfile::Builder::new();
    builder.prefix(&prefix).suffix(".tmp");
    #[cfg(unix)]
    {
        // Like an ordinary new file: 0o666 less the umask (tempfile's default is 0o600).
        use std::os::unix::fs::PermissionsExt;
        builder.permissions(std::fs::Permissions::from_mode(0o666));
    }
    let mut temp = builder.tempfile_in(dir).map_err(io)?;
    {
        let mut writer = BufWriter::new(temp.as_file_mut());
        content(&mut writer)?;
        writer.flush().map_err(io)?;
    }
    temp.persist(path).map_err(|e| io(e.error))?;
    Ok(())
}

/// Writes `bytes` to `path` atomically (see [`write_atomically`]).
pub fn write_bytes_atomically(path: &Path, bytes: &[u8]) -> Result<(), OutputError> {
    write_atomically(path, |w| {
        w.write_all(bytes).map_err(|source| OutputError::Io {
            path: path.to_path_buf(),
            source,
        })
    })
}

/// Removes the temporary files that [`write_atomically`] leaves in `dir` when the process is
/// killed mid-write (hidden `.NAME.*.tmp` files); a missing directory is not an error.
pub fn remove_stale_temporaries(dir: &Path) -> std::io::Result<usize> {
    let entries = match std::fs::read_dir(dir) {
        Ok(e) => e,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(0),
        Err(e) => return Err(e),
    };
    let mut removed = 0;
    for entry in entries {
        let entry = entry?;
        let name = entry.file_name();
        let name = name.to_string_lossy();
        if name.starts_with('.') && name.ends_with(".tmp") && entry.file_type()?.is_file() {
            std::fs::remove_file(entry.path())?;
            removed += 1;
        }
    }
    Ok(removed)
}

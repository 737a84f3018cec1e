//! `results.jsonl`: one [`WorldResult`] per line, appended as worlds finish.
//!
//! A line counts when it ends with a newline. Each result is written with one `write_all`
//! of the line and its newline, straight to the file (no user-space buffer), so an
//! interrupted campaign (Ctrl-C) leaves every finished line intact and at most one partial
//! last line, without newline. Readers ignore such a partial last line; [`ResultsWriter::open`]
//! cuts it off before appending, so resuming rewrites it. A complete line that is not a result
//! is an error (the file is not one this program wrote).

use std::fs::{File, OpenOptions};
use std::io::{Read, Seek, SeekFrom, Write};
use std::path::{Path, PathBuf};

use super::error::CampaignError;
use super::results::WorldResult;

/// The results file's name in a campaign directory.
pub const RESULTS_FILE: &str = "results.jsonl";

/// What a results file holds.
#[derive(Clone, Debug, PartialEq)]
pub struct ResultsContent {
    /// The results of the complete lines, in file order (duplicates kept).
    pub results: Vec<WorldResult>,
    /// Length in bytes of the complete lines (where appending resumes).
    pub valid_len: u64,
    /// Whether a partial last line was found (and ignored).
    pub truncated: bool,
}

/// Reads the results file at `path`; a missing file holds nothing.
pub fn read_results(path: &Path) -> Result<ResultsContent, CampaignError> {
    let bytes = match std::fs::read(path) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Vec::new(),
        Err(e) => return Err(CampaignError::io(path, e)),
    };
    parse_results(path, &bytes)
}

/// Parses the bytes of a results file (`path` names it in errors).
pub fn parse_results(path: &Path, bytes: &[u8]) -> Result<ResultsContent, CampaignError> {
    let mut results = Vec::new();
    let mut pos = 0usize;
    let mut line_no = 0usize;
    while let Some(end) = bytes[pos..].iter().position(|&b| b == b'\n') {
        line_no += 1;
        let line = &bytes[pos..pos + end];
        pos += end + 1;
        if line.iter().all(|b| b.is_ascii_whitespace()) {
            continue;
        }
        let result: WorldResult =
            serde_json::from_slice(line).map_err(|e| CampaignError::Results {
                path: path.to_path_buf(),
                line: line_no,
                message: e.to_string(),
            })?;
        results.push(result);
    }
    Ok(ResultsContent {
        results,
        valid_len: pos as u64,
        truncated: pos < bytes.len(),
    })
}

/// Appends results to a results file, one line per write.
#[derive(Debug)]
pub struct ResultsWriter {
    file: File,
    path: PathBuf,
}

impl ResultsWriter {
    /// Opens (or creates) the results file at `path` for appending: reads its complete lines,
    /// cuts off a partial last line, and positions at the end. Returns the writer and what the
    /// file held.
    pub fn open(path: &Path) -> Result<(Self, ResultsContent), CampaignError> {
        let io = |e| CampaignError::io(path, e);
        let mut file = OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(path)
            .map_err(io)?;
        let mut bytes = Vec::new();
        file.read_to_end(&mut bytes).map_err(io)?;
        let content = parse_results(path, &bytes)?;
        if content.truncated {
            file.set_len(content.valid_len).map_err(io)?;
        }
        file.seek(SeekFrom::Start(content.valid_len)).map_err(io)?;
        Ok((
            Self {
                file,
                path: path.to_path_buf(),
            },
            content,
        ))
    }

    /// Appends one result line and flushes it to the operating system.
    pub fn append(&mut self, result: &WorldResult) -> Result<(), CampaignError> {
        let line = result.to_line();
        let io = |e| CampaignError::io(&self.path, e);
        self.file.write_all(line.as_bytes()).map_err(io)?;
        self.file.flush().map_err(io)
    }
}

/// Writes `results` as a whole results file at `path`, atomically (used by merges).
pub fn write_results(path: &Path, results: &[WorldResult]) -> Result<(), CampaignError> {
    let text: String = results.iter().map(WorldResult::to_line).collect();
    crate::output::write_bytes_atomically(path, text.as_bytes())?;
    Ok(())
}

//! `cavf campaign-merge DIR...`: one campaign from the outputs of its shards.

use std::path::{Path, PathBuf};

use super::error::CampaignError;
use super::jsonl::{RESULTS_FILE, read_results, write_results};
use super::results::WorldResult;
use super::run::{FAILURES_DIR, SPEC_FILE, write_summary_files};
use super::spec::{CampaignSpec, parse_spec};
use super::summary::{Summary, canonical_results};

/// The spec recorded in `dir/spec.json`, if there is one.
pub fn recorded_spec(dir: &Path) -> Result<Option<CampaignSpec>, CampaignError> {
    let path = dir.join(SPEC_FILE);
    match std::fs::read_to_string(&path) {
        Ok(text) => parse_spec(&path.display().to_string(), &text).map(Some),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(None),
        Err(e) => Err(CampaignError::io(path, e)),
    }
}

/// The results of every `DIR/results.jsonl`, sorted by seed, each seed once, and the spec the
/// directories record in `spec.json` (if any does). Errors: a
/// directory without results file, a corrupt line, two different results for one seed, or
/// directories whose `spec.json` differ. A partial last line (an interrupted shard) is ignored.
pub fn merge_results(
    dirs: &[PathBuf],
) -> Result<(Vec<WorldResult>, Option<CampaignSpec>), CampaignError> {
    let mut all = Vec::new();
    let mut origins: Vec<usize> = Vec::new();
    let mut spec: Option<CampaignSpec> = None;
    for (d, dir) in dirs.iter().enumerate() {
        let path = dir.join(RESULTS_FILE);
        if !path.is_file() {
            return Err(CampaignError::io(
                &path,
                std::io::Error::new(std::io::ErrorKind::NotFound, "no results file"),
            ));
        }
        if let Some(s) = recorded_spec(dir)? {
            match &spec {
                Some(first) if *first != s => {
                    return Err(CampaignError::SpecMismatch {
                        path: dir.join(SPEC_FILE),
                    });
                }
                Some(_) => {}
                None => spec = Some(s),
            }
        }
        let content = read_results(&path)?;
        origins.extend(std::iter::repeat_n(d, content.results.len()));
        all.extend(content.results);
    }
    let merged = canonical_results(all, |i| {
        dirs[origins[i]].join(RESULTS_FILE).display().to_string()
    })?;
    Ok((merged, spec))
}

/// Merges the shard directories `dirs` into `out_dir` (which may be one of them): writes the
/// merged `results.jsonl` (sorted by seed), `summary.json`, the clearance histogram, the common
/// `spec.json` and a copy of every failing world's `failures/<seed>.json`. Returns the summary,
/// which is byte for byte the one of an unsharded run over the same seeds.
pub fn merge_dirs(dirs: &[PathBuf], out_dir: &Path) -> Result<Summary, CampaignError> {
    let (results, spec) = merge_results(dirs)?;
    let failures = out_dir.join(FAILURES_DIR);
    std::fs::create_dir_all(&failures).map_err(|e| CampaignError::io(&failures, e))?;
    if let Some(spec) = &spec {
        crate::output::write_bytes_atomically(&out_dir.join(SPEC_FILE), spec.to_json().as_bytes())?;
    }
    for r in results.iter().filter(|r| !r.passed()) {
        let name = format!("{}.json", r.seed);
        let target = failures.join(&name);
        let source = dirs
            .iter()
            .map(|d| d.join(FAILURES_DIR).join(&name))
            .find(|p| p.is_file());
        if let Some(source) = source {
            let same = match (source.canonicalize(), target.canonicalize()) {
                (Ok(a), Ok(b)) => a == b,
                _ => false,
            };
            if !same {
                let bytes = std::fs::read(&source).map_err(|e| CampaignError::io(&source, e))?;
                crate::output::write_bytes_atomically(&target, &bytes)?;
            }
        }
    }
    write_results(&out_dir.join(RESULTS_FILE), &results)?;
    write_summary_files(out_dir, &results)
}

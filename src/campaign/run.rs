//! Running a campaign: generate each world, run it through a caller-supplied simulator in
//! parallel, record one line per world, and summarise.
//!
//! The output directory holds `spec.json` (the full spec: a resumed or merged campaign must
//! have the same), `results.jsonl` (one line per finished world, appended in completion order
//! while the campaign runs, so that an interrupted campaign resumes, and rewritten atomically
//! in seed order at its end, so that the same campaign gives the same file bit for bit),
//! `failures/<seed>.json` (the world file of every failing world, written before its result
//! line, so that `cavf run` replays it), `summary.json` and `min_clearance.svg` (written
//! atomically at the end).

use std::collections::BTreeSet;
use std::path::Path;
use std::sync::Mutex;
use std::sync::atomic::{AtomicU64, Ordering};

use rayon::prelude::*;

use crate::output::Report;
use crate::world::WorldFile;

use super::error::CampaignError;
use super::generate::generate;
use super::histogram::{HISTOGRAM_FILE, plot_clearance_histogram};
use super::jsonl::{RESULTS_FILE, ResultsWriter, read_results, write_results};
use super::merge::recorded_spec;
use super::progress::Progress;
use super::results::WorldResult;
use super::resume::not_in;
use super::spec::CampaignSpec;
use super::summary::{SUMMARY_FILE, Summary, canonical_results};

/// The spec's file name in a campaign directory.
pub const SPEC_FILE: &str = "spec.json";
/// The directory of failing worlds in a campaign directory.
pub const FAILURES_DIR: &str = "failures";

/// Runs the campaign of `spec` over `seeds` in `out_dir` with `jobs` worker threads (0: one
/// per core), showing progress on stderr if `progress`.
///
/// `run_one` simulates one world and returns its report and control effort `∫‖u‖² dt`, or an
/// error message (recorded as a failure of kind `error`); [`crate::run::run_world_file`] is
/// such a function (it turns a panic of the run into an error).
///
/// Resumes: seeds that already have a line in `out_dir/results.jsonl` are not run again
/// (a partial last line left by an interruption is cut off and its world rerun); `out_dir`
/// must not hold a campaign of another spec ([`CampaignError::SpecMismatch`]) nor results of
/// seeds outside `seeds` ([`CampaignError::OtherSeeds`]: another seed range or shard), so that
/// `results.jsonl` and `summary.json` always count the same worlds; both are checked before
/// anything is written. Each finished
/// world's line is appended and flushed at once, so interrupting keeps every finished line.
/// A seed for which the spec is infeasible stops the campaign with that error (lines already
/// written are kept).
///
/// Returns the summary of the results for `seeds`, which is also written to `summary.json`
/// with the histogram.
pub fn run_campaign<F>(
    spec: &CampaignSpec,
    seeds: &[u64],
    out_dir: &Path,
    jobs: usize,
    progress: bool,
    run_one: F,
) -> Result<Summary, CampaignError>
where
    F: Fn(&WorldFile) -> Result<(Report, f64), String> + Sync,
{
    spec.check("campaign spec")?;
    let requested: BTreeSet<u64> = seeds.iter().copied().collect();
    check_spec(spec, out_dir)?;
    check_seeds(&requested, out_dir)?;
    prepare_dir(spec, out_dir)?;
    let (writer, content) = ResultsWriter::open(&out_dir.join(RESULTS_FILE))?;
    let done: BTreeSet<u64> = content.results.iter().map(|r| r.seed).collect();
    let pending = not_in(seeds, &done);
    let already = requested.len() - pending.len();

    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| CampaignError::Pool {
            jobs,
            message: e.to_string(),
        })?;
    let writer = Mutex::new(writer);
    let failed = AtomicU64::new(0);
    let bar = Progress::new(progress, requested.len() as u64, already as u64);
    let failures = out_dir.join(FAILURES_DIR);
    // A campaign killed while writing a failure leaves a hidden temporary behind: drop them.
    for dir in [out_dir, failures.as_path()] {
        crate::output::remove_stale_temporaries(dir).map_err(|source| CampaignError::Io {
            path: dir.to_path_buf(),
            source,
        })?;
    }
    let outcome = pool.install(|| {
        pending.par_iter().try_for_each(|&seed| {
            let world = generate(spec, seed)?;
            let result = match crate::run::catch_panic(|| run_one(&world)) {
                Ok((report, effort)) => WorldResult::from_report(seed, &world, &report, effort),
                Err(message) => WorldResult::from_error(seed, &world.name, message),
            };
            if !result.passed() {
                crate::output::write_bytes_atomically(
                    &failures.join(format!("{seed}.json")),
                    world.to_json().as_bytes(),
                )?;
            }
            writer
                .lock()
                .unwrap_or_else(|e| e.into_inner())
                .append(&result)?;
            let so_far = if result.passed() {
                failed.load(Ordering::Relaxed)
            } else {
                failed.fetch_add(1, Ordering::Relaxed) + 1
            };
            bar.tick(!result.passed(), so_far);
            Ok::<(), CampaignError>(())
        })
    });
    bar.finish();
    outcome?;
    drop(writer);

    let content = read_results(&out_dir.join(RESULTS_FILE))?;
    let ours: Vec<WorldResult> = content
        .results
        .into_iter()
        .filter(|r| requested.contains(&r.seed))
        .collect();
    let path = out_dir.join(RESULTS_FILE).display().to_string();
    let ours = canonical_results(ours, |i| format!("{path} (result #{})", i + 1))?;
    write_results(&out_dir.join(RESULTS_FILE), &ours)?;
    write_summary_files(out_dir, &ours)
}

/// Refuses an `out_dir` whose `spec.json` differs from `spec`.
fn check_spec(spec: &CampaignSpec, out_dir: &Path) -> Result<(), CampaignError> {
    match recorded_spec(out_dir)? {
        Some(recorded) if recorded != *spec => Err(CampaignError::SpecMismatch {
            path: out_dir.join(SPEC_FILE),
        }),
        _ => Ok(()),
    }
}

/// Refuses an `out_dir` whose `results.jsonl` holds a seed that is not `requested`.
fn check_seeds(requested: &BTreeSet<u64>, out_dir: &Path) -> Result<(), CampaignError> {
    let recorded: BTreeSet<u64> = read_results(&out_dir.join(RESULTS_FILE))?
        .results
        .iter()
        .map(|r| r.seed)
        .collect();
    let outside: Vec<u64> = recorded.difference(requested).copied().collect();
    match (outside.first(), recorded.first(), recorded.last()) {
        (Some(&example), Some(&first), Some(&last)) => Err(CampaignError::OtherSeeds {
            dir: out_dir.to_path_buf(),
            outside: outside.len(),
            recorded: recorded.len(),
            requested: requested.len(),
            example,
            first,
            last,
        }),
        _ => Ok(()),
    }
}

/// Creates `out_dir` and `failures/`, and records the spec in `spec.json` if none is recorded
/// (a recorded one was checked by [`check_spec`]).
fn prepare_dir(spec: &CampaignSpec, out_dir: &Path) -> Result<(), CampaignError> {
    let failures = out_dir.join(FAILURES_DIR);
    std::fs::create_dir_all(&failures).map_err(|e| CampaignError::io(&failures, e))?;
    match recorded_spec(out_dir)? {
        Some(_) => Ok(()),
        None => {
            crate::output::write_bytes_atomically(
                &out_dir.join(SPEC_FILE),
                spec.to_json().as_bytes(),
            )?;
            Ok(())
        }
    }
}

/// Writes `summary.json` and the clearance histogram of `results` into `dir`, atomically, and
/// returns the summary.
pub fn write_summary_files(dir: &Path, results: &[WorldResult]) -> Result<Summary, CampaignError> {
    let summary = Summary::from_results(results)?;
    summary.write(&dir.join(SUMMARY_FILE))?;
    let mut clearances: Vec<(u64, f64)> = results
        .iter()
        .filter_map(|r| r.min_clearance.map(|c| (r.seed, c)))
        .collect();
    clearances.sort_by_key(|(seed, _)| *seed);
    let values: Vec<f64> = clearances.into_iter().map(|(_, c)| c).collect();
    plot_clearance_histogram(&dir.join(HISTOGRAM_FILE), &values)?;
    Ok(summary)
}

//! Campaigns (issue 5): many random worlds, generated from seeds, run and summarised.
//!
//! - [`spec`]: [`CampaignSpec`], the generator's knobs (JSON, defaults per dimension).
//! - [`rng`]: the portable PRNG (xoshiro256** seeded by splitmix64).
//! - [`sphere`]: exact separation tests of moving, growing bounding spheres.
//! - [`generate`](mod@generate): `(spec, seed) → WorldFile`, respecting the paper's assumptions.
//! - [`results`]: [`WorldResult`], one line of `results.jsonl`, and [`FailureKind`].
//! - [`jsonl`]: reading and appending `results.jsonl` (a partial last line is tolerated).
//! - [`summary`]: [`Summary`] with Wilson intervals and quantiles.
//! - [`histogram`]: the SVG histogram of the minimum clearance.
//! - [`shard`]: `--shard K/N` and `auto/N`, and the seeds of a shard.
//! - [`resume`]: the seeds of a list that have no result yet.
//! - [`merge`]: the merge of shard directories.
//! - [`oscillation`]: the optional sinusoids of the "accelerating obstacles" family.
//! - [`uniforms`]: [`uniforms::Uniforms`], the source of the generator's draws (a seed or a
//!   point of the search space).
//! - [`waypoints`]: the optional keyframes of the "keyframed obstacles" family.
//! - [`run`]: [`run_campaign`], the parallel runner around a caller's simulator.
//! - [`compare`](mod@compare), [`compare_figure`]: controllers compared on the same worlds
//!   (`cavf compare`).
//! - [`crowd`](mod@crowd): the `crowd` knobs of the crowd family and the sections they draw.
//! - [`tune`](mod@tune): a baseline's parameters tuned on a seed range (`cavf tune`).
//! - [`crowdnav`]: the CrowdNav circle-crossing protocol as a family.
//! - [`error`]: the campaign errors, [`CampaignError`].

pub mod compare;
pub mod compare_figure;
pub mod crowd;
pub mod crowdnav;
pub mod error;
pub mod generate;
pub mod histogram;
pub mod jsonl;
pub mod merge;
pub mod oscillation;
pub mod paired;
mod progress;
pub mod results;
pub mod resume;
pub mod rng;
pub mod run;
pub mod shard;
pub mod spec;
pub mod sphere;
pub mod summary;
pub mod tune;
pub mod uniforms;
pub mod waypoints;

pub use error::CampaignError;
pub use generate::{generate, world_name};
pub use histogram::plot_clearance_histogram;
pub use jsonl::{RESULTS_FILE, ResultsContent, ResultsWriter, read_results, write_results};
pub use merge::{merge_dirs, merge_results};
pub use results::{FailureKind, TimeoutKind, WorldResult};
pub use resume::pending_seeds;
pub use run::{FAILURES_DIR, SPEC_FILE, run_campaign, write_summary_files};
pub use shard::{Shard, seed_range};
pub use spec::{CampaignSpec, Placement, load_spec, parse_spec};
pub use summary::{Quantiles, Rate, SUMMARY_FILE, Summary, wilson_interval};

//! Runs a study's runs in parallel, with a progress bar, CSV logs, the configs used,
//! and resume.
//!
//! Output of one run, in `<out>/<run dir>/`:
//! - `run.json`: the exact [`RunSpec`](crate::spec::RunSpec) (variant, scenario, seed, episodes);
//! - `variant.toml` and `scenario.toml`: the configs used, readable by the loaders;
//! - `episodes.csv`: one line per training episode, flushed as it finishes;
//! - `eval.csv`: the evaluation protocol's rows ([`crate::eval`]): the deterministic
//!   policy on the held-out episodes every `eval.every` episodes and at the end;
//! - `trajectory.csv`: one deterministic evaluation episode of the final policy;
//! - `done.json`: written last, with the wall time and the evaluation returns.
//!
//! - `checkpoint/`: the learner checkpoint of an unfinished run (any algorithm).
//!
//! Resume: a run with `done.json` is skipped. An unfinished run with a checkpoint
//! continues from it, exactly (see [`run_one`]); an unfinished run without one
//! restarts from scratch, its CSV rewritten.
//! Shards: `--shard i/k` keeps the runs whose index in the study is `i mod k`; the
//! plotting step reads whatever run directories exist, so the union of shards'
//! outputs plots as one study.

mod marks;
mod pool;
mod run;
pub mod stop;

pub use crate::folder::RunDone;
pub use pool::run_study;
pub use run::{RunMode, run_one};
use std::path::PathBuf;

/// Options of a study run.
#[derive(Debug, Clone)]
pub struct RunOptions {
    /// Output directory of the study.
    pub out: PathBuf,
    /// Parallel runs.
    pub jobs: usize,
    /// `(i, k)`: run only the runs with index `i mod k`.
    pub shard: (usize, usize),
    /// Show progress bars.
    pub progress: bool,
    /// Save a run's learner checkpoint every this many iterations (PPO updates, or
    /// `steps_per_iteration` off-policy steps; 0: never), so an interrupted run
    /// resumes where it was.
    pub checkpoint_every: usize,
    /// Retrain every run of this shard from scratch, finished or not, whatever its
    /// folder holds.
    pub fresh: bool,
}

/// The git commit of the code this binary was built from, as [`RunDone::commit`]
/// records it, with `-dirty` when tracked files differed from it: fixed at build time
/// by the build script (`build.rs`), so neither the working directory of the run nor
/// commits made while a long study runs change it. `None` for a build outside a git
/// checkout (e.g. from crates.io, whose version then names the code).
pub fn source_commit() -> Option<String> {
    option_env!("AIRIS_BUILD_COMMIT").filter(|c| !c.is_empty()).map(str::to_string)
}

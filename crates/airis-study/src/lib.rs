#![doc = include_str!("../README.md")]
//!
//! The examples in the repository's `examples/` folder (`single_user`, `ablation`,
//! `multi_user`, `irs_elements`, `user_count`) are thin wrappers over [`run_cli`].
//!
//! Modules:
//! - [`spec`] — variants, runs and grids;
//! - [`runner`] — parallel execution, resume and shards;
//! - [`log`] — CSV logs;
//! - [`plot`] — figures;
//! - [`summary`] — tables;
//! - [`cli`] — the examples' command line; [`study`] — a study's definition;
//! - [`results`] — finished runs read back; [`mod@report`] — figures, `summary.md`
//!   and the export of committed results.

pub mod cli;
pub mod error;
pub mod eval;
pub mod folder;
pub mod log;
pub mod map;
pub mod planners;
pub mod plot;
pub mod progress;
pub mod report;
pub mod results;
pub mod runner;
pub mod spec;
pub mod stats;
pub mod study;
pub mod summary;
pub mod teacher;

pub use cli::{MAX_SEEDS, StudyArgs, manifest, parse_shard, planned_runs, run_cli};
pub use error::StudyError;
pub use report::{export, report, summary_markdown};
pub use results::{LoadedRun, load_runs};
pub use runner::stop::STOPPED_EXIT_CODE;
pub use runner::{RunDone, RunMode, RunOptions, run_one, run_study};
pub use spec::{RunSpec, Variant, grid, slug};
pub use study::{FULL_EPISODES, StudyDef};

//! The study's runs of this shard on a pool of threads, with progress bars; a
//! run already finished is kept.

use super::RunOptions;
use super::run::{RunMode, run_one};
use crate::error::{StudyError, file_err};
use crate::folder::RunDone;
use crate::progress::Phase;
use crate::spec::RunSpec;
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use std::path::Path;
use std::sync::Mutex;

/// Runs every spec of this shard that has no `done.json` yet, `jobs` at a time.
/// Returns `(run index, spec, result)` for the runs this call executed or found done.
pub fn run_study(runs: &[RunSpec], opts: &RunOptions) -> Result<Vec<(RunSpec, RunDone)>, StudyError> {
    let (i, k) = opts.shard;
    if opts.jobs == 0 {
        return Err(crate::error::invalid("jobs", 0, "at least 1"));
    }
    if k == 0 || i >= k {
        return Err(crate::error::invalid("shard", format!("{i}/{k}"), "i/k with k >= 1 and i < k"));
    }
    // The configs of this shard's runs (those it writes) are checked before the
    // study folder is touched.
    let mine: Vec<&RunSpec> = runs.iter().enumerate().filter(|(n, _)| n % k == i).map(|(_, r)| r).collect();
    for r in &mine {
        r.validate()?;
    }
    std::fs::create_dir_all(&opts.out).map_err(|e| file_err(&opts.out, e))?;
    check_other_runs(runs, opts)?;
    let mine = mine.into_iter();
    let (finished, todo) = split_finished(mine, &opts.out, opts.fresh)?;
    // On a terminal, bars (the study's, then one per running run); without one, a line
    // every 30 s (`crate::progress`); nothing with `progress: false`.
    let multi = if opts.progress { crate::progress::group() } else { hidden_group() };
    let total = todo.iter().map(|r| r.episodes as u64).sum();
    let phase = if opts.progress { Phase::new(Some(&multi), "study", total, "episodes") } else { Phase::hidden(total) };
    // The pool outlives the phase's end below (its results are read after): a handle.
    let overall = phase.bar().clone();
    let pool = Pool {
        queue: Mutex::new(todo),
        results: Mutex::new(finished),
        first_err: Mutex::new(None),
        multi: &multi,
        overall: &overall,
        opts,
    };
    let workers = opts.jobs.min(pool.queue.lock().map_or(0, |q| q.len()));
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| pool.work());
        }
    });
    phase.finish();
    if let Some(e) = pool.first_err.into_inner().map_err(|_| poisoned())? {
        return Err(e);
    }
    pool.results.into_inner().map_err(|_| poisoned())
}

/// Checks that every run folder already in the study folder belongs to this
/// command's whole grid (all shards) with the same spec, so that shards run with
/// another `--episodes`, `--seeds` or protocol cannot mix into one study (whose
/// summary would average them). This shard's own folders are checked later (with
/// `fresh` they are retrained); a folder without `run.json` is not a run.
fn check_other_runs(runs: &[RunSpec], opts: &RunOptions) -> Result<(), StudyError> {
    let (i, k) = opts.shard;
    let by_name: std::collections::HashMap<String, (usize, &RunSpec)> =
        runs.iter().enumerate().map(|(n, r)| (r.dir_name(), (n, r))).collect();
    let Ok(entries) = std::fs::read_dir(&opts.out) else { return Ok(()) };
    let mut names: Vec<String> = entries
        .filter_map(|e| e.ok())
        .filter(|e| e.path().join("run.json").is_file())
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    let mut bad = Vec::new();
    for name in names {
        let dir = opts.out.join(&name);
        match by_name.get(&name) {
            None => bad.push(format!(
                "{}: a run of another grid (another --seeds, variant or scenario) than this command's {} runs",
                dir.display(),
                runs.len()
            )),
            Some((n, _)) if n % k == i => {}
            Some((_, r)) => match crate::folder::check_identity(&dir, r) {
                Err(e @ StudyError::Identity { .. }) => bad.push(format!("another shard's run: {e}")),
                Err(e) => return Err(e),
                Ok(_) => {}
            },
        }
    }
    if bad.is_empty() { Ok(()) } else { Err(StudyError::Mismatch { runs: bad }) }
}

/// A finished run and its `done.json`.
type Finished = (RunSpec, RunDone);

/// Splits runs into those already finished under `out` (with their `done.json`) and
/// those still to run, after checking every existing folder's identity: a study
/// rerun with another budget (or scenario, or variant) stops here with
/// [`StudyError::Mismatch`] naming the folders, and changes nothing. With `fresh`,
/// everything is to run.
fn split_finished<'a>(
    runs: impl Iterator<Item = &'a RunSpec>,
    out: &Path,
    fresh: bool,
) -> Result<(Vec<Finished>, Vec<RunSpec>), StudyError> {
    let (mut finished, mut todo, mut bad) = (Vec::new(), Vec::new(), Vec::new());
    for r in runs {
        let dir = out.join(r.dir_name());
        if fresh {
            todo.push(r.clone());
            continue;
        }
        match crate::folder::check_identity(&dir, r) {
            Err(e @ StudyError::Identity { .. }) => {
                bad.push(e.to_string());
                continue;
            }
            Err(e) => return Err(e),
            Ok(_) => {}
        }
        let done = std::fs::read_to_string(dir.join("done.json")).ok();
        match done.and_then(|t| serde_json::from_str::<RunDone>(&t).ok()) {
            Some(done) => finished.push((r.clone(), done)),
            None => todo.push(r.clone()),
        }
    }
    if !bad.is_empty() {
        return Err(StudyError::Mismatch { runs: bad });
    }
    Ok((finished, todo))
}

/// The shared state of a study's worker threads.
struct Pool<'a> {
    queue: Mutex<Vec<RunSpec>>,
    results: Mutex<Vec<(RunSpec, RunDone)>>,
    first_err: Mutex<Option<StudyError>>,
    multi: &'a MultiProgress,
    overall: &'a ProgressBar,
    opts: &'a RunOptions,
}

impl Pool<'_> {
    /// Takes runs off the queue until it is empty; keeps each result, or the first error.
    fn work(&self) {
        loop {
            // After a stop signal no new run starts (the running ones checkpoint).
            if super::stop::requested() {
                break;
            }
            let next = self.queue.lock().ok().and_then(|mut q| if q.is_empty() { None } else { Some(q.remove(0)) });
            let Some(r) = next else { break };
            let bar = self.multi.add(ProgressBar::new(r.episodes as u64));
            bar.set_style(
                ProgressStyle::with_template("{prefix:>24} [{bar:20}] {pos}/{len}  {msg}")
                    .unwrap_or_else(|_| ProgressStyle::default_bar()),
            );
            bar.set_prefix(r.dir_name());
            let dir = self.opts.out.join(r.dir_name());
            let mode = RunMode { checkpoint_every: self.opts.checkpoint_every, fresh: self.opts.fresh };
            let res = run_one(&r, &dir, &bar, Some(self.overall), mode);
            bar.finish_and_clear();
            match res {
                Ok(done) => {
                    self.overall.set_message(format!("{} eval {:.2}", r.dir_name(), done.eval_return));
                    if let Ok(mut v) = self.results.lock() {
                        v.push((r, done));
                    }
                }
                Err(e) => {
                    if let Ok(mut f) = self.first_err.lock() {
                        f.get_or_insert(e);
                    }
                }
            }
        }
    }
}

fn hidden_group() -> MultiProgress {
    let m = MultiProgress::new();
    m.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    m
}

fn poisoned() -> StudyError {
    StudyError::Worker
}

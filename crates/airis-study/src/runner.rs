//! Runs a study's runs in parallel, with a progress bar, CSV logs, the configs used,
//! and resume.
//!
//! Output of one run, in `<out>/<run dir>/`:
//! - `run.json`: the exact [`RunSpec`] (variant, scenario, seed, episodes);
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

use crate::error::{StudyError, file_err};
pub use crate::folder::RunDone;
use crate::folder::{FolderState, RunFolder, write_atomic};
use crate::log::{EpisodeRow, TrajectoryRow, write_trajectory};
use crate::spec::RunSpec;
use airis_env::{StepInfo, UavIrsConfig, UavIrsEnv};
use airis_rl::learner::policy_episode;
use airis_rl::{Callback, Control, EpisodeLog, Learner, Policy};
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::Mutex;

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

struct CsvLogger<'a> {
    out: std::io::BufWriter<std::fs::File>,
    target: usize,
    written: usize,
    penalty: f64,
    bar: &'a ProgressBar,
    overall: Option<&'a ProgressBar>,
    err: Option<std::io::Error>,
}

impl Callback for CsvLogger<'_> {
    fn on_episode(&mut self, ep: &EpisodeLog, names: &[String]) -> Control {
        if self.written < self.target {
            // A non-finite value never reaches the log: the run stops, naming it.
            let bad = (!ep.ret.is_finite()).then(|| "return".to_string()).or_else(|| {
                ep.metrics.iter().position(|m| !m.is_finite()).map(|i| names.get(i).cloned().unwrap_or_default())
            });
            if let Some(what) = bad {
                let msg = format!("episode {}: non-finite `{what}`; nothing of it was written", ep.episode);
                self.err = Some(std::io::Error::new(std::io::ErrorKind::InvalidData, msg));
                return Control::Stop;
            }
            let row = EpisodeRow::from_log(ep, names, self.penalty);
            if let Err(e) = row.write(&mut self.out).and_then(|_| self.out.flush()) {
                self.err = Some(e);
                return Control::Stop;
            }
            self.written += 1;
            self.bar.inc(1);
            self.bar.set_message(format!("return {:.2}", ep.ret));
            if let Some(o) = self.overall {
                o.inc(1);
            }
        }
        if self.written >= self.target { Control::Stop } else { Control::Continue }
    }
}

/// The caller data a run stores in its trainer checkpoint: how much of
/// `episodes.csv` the checkpoint covers.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct CsvMark {
    rows: usize,
    bytes: u64,
    /// Training wall time before this checkpoint, in seconds (over all attempts).
    wall_s: f64,
    /// FNV-1a 64 of the first `bytes` bytes (absent in checkpoints written before it
    /// was recorded).
    #[serde(default)]
    fnv: Option<u64>,
    /// Length of `eval.csv` at the checkpoint, in bytes.
    #[serde(default)]
    eval_bytes: Option<u64>,
}

use airis_validate::fnv1a;

/// The mark of `episodes.csv` as it is now, holding `rows` rows, and of `eval.csv`.
fn csv_mark(path: &Path, eval: &Path, rows: usize, wall_s: f64) -> Result<CsvMark, StudyError> {
    let bytes = std::fs::read(path).map_err(|e| file_err(path, e))?;
    let eval_bytes = std::fs::metadata(eval).map_err(|e| file_err(eval, e))?.len();
    Ok(CsvMark { rows, bytes: bytes.len() as u64, wall_s, fnv: Some(fnv1a(&bytes)), eval_bytes: Some(eval_bytes) })
}

/// Opens `eval.csv` for appending: new, with its header, for a fresh run; cut back to
/// the `mark`'s length for a resumed one (evaluations after the checkpoint are run
/// again, identically).
fn open_eval(path: &Path, mark: Option<CsvMark>) -> Result<std::fs::File, StudyError> {
    crate::folder::refuse_symlink(path)?;
    let Some(mark) = mark else {
        let mut f = std::fs::File::create(path).map_err(|e| file_err(path, e))?;
        writeln!(f, "{}", crate::eval::EVAL_HEADER).map_err(|e| file_err(path, e))?;
        return Ok(f);
    };
    let file = std::fs::OpenOptions::new().write(true).open(path).map_err(|e| file_err(path, e))?;
    let len = file.metadata().map_err(|e| file_err(path, e))?.len();
    let want = mark.eval_bytes.unwrap_or(0);
    if mark.eval_bytes.is_none() || len < want {
        return Err(file_err(
            path,
            format!("{len} bytes, its checkpoint covers {want}: delete the run folder to restart"),
        ));
    }
    file.set_len(want).map_err(|e| file_err(path, e))?;
    drop(file);
    std::fs::OpenOptions::new().append(true).open(path).map_err(|e| file_err(path, e))
}

/// Opens `episodes.csv` for a resumed run: cuts it back to the `mark` the
/// checkpoint covers (rows logged after the checkpoint are logged again, identically,
/// by the resumed run) and opens it for appending.
fn reopen_csv(path: &Path, mark: CsvMark) -> Result<std::fs::File, StudyError> {
    let file = std::fs::OpenOptions::new().read(true).write(true).open(path).map_err(|e| file_err(path, e))?;
    let len = file.metadata().map_err(|e| file_err(path, e))?.len();
    if len < mark.bytes {
        return Err(file_err(
            path,
            format!(
                "{len} bytes, shorter than the {} its checkpoint covers: delete the run folder to restart",
                mark.bytes
            ),
        ));
    }
    // The cut point must fall on the checkpoint's own rows: a header and `rows` lines,
    // ending in a newline, with the bytes it hashed.
    let mut prefix = vec![0u8; mark.bytes as usize];
    std::io::Read::read_exact(&mut &file, &mut prefix).map_err(|e| file_err(path, e))?;
    let lines = prefix.iter().filter(|b| **b == b'\n').count();
    let hash_ok = mark.fnv.is_none_or(|h| h == fnv1a(&prefix));
    if lines != mark.rows + 1 || prefix.last() != Some(&b'\n') || !hash_ok {
        return Err(file_err(
            path,
            format!(
                "its first {} bytes are not the header and {} rows its checkpoint covers (the file was edited or replaced)",
                mark.bytes, mark.rows
            ),
        ));
    }
    file.set_len(mark.bytes).map_err(|e| file_err(path, e))?;
    drop(file);
    std::fs::OpenOptions::new().append(true).open(path).map_err(|e| file_err(path, e))
}

/// A run's learner and its open logs.
struct Opened {
    learner: Box<dyn Learner>,
    csv: std::fs::File,
    eval: std::fs::File,
    /// Rows `episodes.csv` already holds.
    written: usize,
    /// Training wall time before this attempt, in seconds.
    wall_before: f64,
}

/// The run's learner, resumed from `ckpt` when `resume`, else fresh (with new
/// logs); with the logs open for appending.
fn open_learner(
    spec: &RunSpec,
    env_cfg: &UavIrsConfig,
    (csv_path, eval_path): (&Path, &Path),
    ckpt: &Path,
    resume: bool,
) -> Result<Opened, StudyError> {
    let algo = spec.learner_config()?;
    let envs = (0..algo.n_envs()).map(|_| UavIrsEnv::new(env_cfg.clone())).collect::<Result<Vec<_>, _>>()?;
    if resume {
        let (learner, user) = algo.resume(envs, ckpt)?;
        let mark: CsvMark = serde_json::from_value(user).map_err(|e| file_err(ckpt, e))?;
        let logged = learner.log().episodes.len();
        if logged != mark.rows || mark.rows > spec.episodes {
            let why = format!(
                "its learner logged {logged} episodes, its mark says {} rows were written (budget {})",
                mark.rows, spec.episodes
            );
            return Err(file_err(ckpt, why));
        }
        let eval = open_eval(eval_path, Some(mark))?;
        let csv = reopen_csv(csv_path, mark)?;
        return Ok(Opened { learner, csv, eval, written: mark.rows, wall_before: mark.wall_s });
    }
    let _ = std::fs::remove_dir_all(ckpt);
    let mut csv = std::fs::File::create(csv_path).map_err(|e| file_err(csv_path, e))?;
    EpisodeRow::write_header(&mut csv, env_cfg.users_m.len()).map_err(|e| file_err(csv_path, e))?;
    let eval = open_eval(eval_path, None)?;
    let mut learner = algo.build(envs)?;
    if let Some(teacher) = &spec.variant.teacher {
        warm_start(learner.as_mut(), spec, env_cfg, teacher, &ckpt.with_file_name("teacher.json"))?;
    }
    Ok(Opened { learner, csv, eval, written: 0, wall_before: 0.0 })
}

/// Warm-starts a fresh `learner` on its teacher's demonstrations and writes what
/// they were to `report` (`teacher.json`).
fn warm_start(
    learner: &mut dyn Learner,
    spec: &RunSpec,
    env_cfg: &UavIrsConfig,
    teacher: &crate::teacher::TeacherConfig,
    report: &Path,
) -> Result<(), StudyError> {
    let r = crate::teacher::warm_start(learner, env_cfg, teacher, spec.seed)?;
    write_atomic(report, &crate::folder::to_json_text(report, &r)?)
}

/// Where a run's training writes: its CSV, its evaluations, its checkpoint, and how
/// often.
struct TrainTarget<'a> {
    csv_path: &'a Path,
    eval_path: &'a Path,
    ckpt: &'a Path,
    checkpoint_every: usize,
    /// Training wall time before this attempt, in seconds.
    wall_before: f64,
    t0: std::time::Instant,
}

/// The protocol's evaluation of `learner`'s current policy, appended to `eval.csv`.
/// Returns the mean held-out return.
fn evaluate_into(learner: &dyn Learner, ev: &mut Evaluator<'_>, written: usize) -> Result<f64, StudyError> {
    let rows = crate::eval::evaluate_policy(learner.policy()?.as_mut(), ev.env_cfg, ev.protocol.episodes, written)?;
    for r in &rows {
        r.write(&mut ev.out).map_err(|e| file_err(ev.path, e))?;
    }
    ev.out.flush().map_err(|e| file_err(ev.path, e))?;
    ev.done = written.checked_div(ev.protocol.every).unwrap_or(0);
    Ok(rows.iter().map(|r| r.m.ret).sum::<f64>() / rows.len().max(1) as f64)
}

/// The evaluation protocol's state in a run.
struct Evaluator<'a> {
    protocol: crate::eval::EvalProtocol,
    env_cfg: &'a UavIrsConfig,
    out: std::io::BufWriter<std::fs::File>,
    path: &'a Path,
    /// Multiples of `every` evaluated so far.
    done: usize,
}

/// Iterates `learner` until the logger has its episodes or the budget is spent,
/// evaluating by the protocol and saving a checkpoint every `checkpoint_every`
/// iterations.
fn train(
    learner: &mut dyn Learner,
    logger: &mut CsvLogger<'_>,
    ev: &mut Evaluator<'_>,
    t: &TrainTarget<'_>,
) -> Result<(), StudyError> {
    while logger.written < logger.target && learner.iterations() < learner.total_iterations() {
        let control = learner.iterate(logger)?;
        if let Some(e) = logger.err.take() {
            return Err(file_err(t.csv_path, e));
        }
        if control == Control::Stop {
            break;
        }
        let every = ev.protocol.every;
        if every > 0 && logger.written < logger.target && logger.written / every > ev.done {
            evaluate_into(learner, ev, logger.written)?;
        }
        if t.checkpoint_every > 0 && learner.iterations().is_multiple_of(t.checkpoint_every) {
            let wall_s = t.wall_before + t.t0.elapsed().as_secs_f64();
            let mark = csv_mark(t.csv_path, t.eval_path, logger.written, wall_s)?;
            learner.save_checkpoint(t.ckpt, serde_json::to_value(mark).map_err(|e| file_err(t.ckpt, e))?)?;
            let marker = t.ckpt.with_file_name(crate::folder::CHECKPOINTED);
            if !marker.exists() {
                std::fs::write(&marker, "").map_err(|e| file_err(&marker, e))?;
            }
        }
    }
    match logger.err.take() {
        Some(e) => Err(file_err(t.csv_path, e)),
        None => Ok(()),
    }
}

/// One deterministic evaluation episode of `policy`, reset with
/// `child_seed(seed, Evaluation, 0)` and written step by step to `trajectory.csv`;
/// returns its return.
fn evaluation_trajectory(
    policy: &mut dyn Policy,
    env_cfg: &UavIrsConfig,
    seed: u64,
    dir: &Path,
) -> Result<f64, StudyError> {
    let mut env = UavIrsEnv::new(env_cfg.clone())?;
    let mut rows = Vec::new();
    let mut scalars = Vec::new();
    let reset = airis_env::child_seed(seed, airis_env::SeedPurpose::Evaluation, 0);
    let out = policy_episode(policy, &mut env, Some(reset), |reward, info| {
        scalars.resize(info.scalar_names().len(), 0.0);
        info.scalars(&mut scalars);
        if let Some(i) = scalars.iter().position(|v| !v.is_finite()) {
            return Err(StudyError::NonFinite { what: info.scalar_names()[i].clone() });
        }
        if reward.is_some_and(|r| !r.is_finite()) {
            return Err(StudyError::NonFinite { what: "reward".into() });
        }
        rows.push(TrajectoryRow::from_info(rows.len(), reward.unwrap_or(0.0), info));
        Ok(())
    })?;
    let tpath = dir.join("trajectory.csv");
    crate::folder::refuse_symlink(&tpath)?;
    write_trajectory(&tpath, &rows).map_err(|e| file_err(&tpath, e))?;
    Ok(out.ret)
}

/// How [`run_one`] treats its folder.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct RunMode {
    /// Save a learner checkpoint every this many iterations (0: never).
    pub checkpoint_every: usize,
    /// Remove the folder's outputs and train from scratch, even a finished run.
    pub fresh: bool,
}

/// Runs one spec into `dir`; `bar` counts its episodes, `overall` (if any) too.
///
/// The folder is a unit ([`crate::folder`]): `run_one` takes its lock, checks its
/// identity against `spec` before touching anything, and returns a finished run's
/// `done.json` unchanged (unless `mode.fresh`).
///
/// Every algorithm runs through the same path: [`airis_rl::AlgoConfig::build`] (or
/// `resume`), [`Learner::iterate`] until the budget, a checkpoint in
/// `dir/checkpoint` every `mode.checkpoint_every` iterations, then one deterministic
/// evaluation episode of [`Learner::policy`]. An interrupted run resumes from its
/// checkpoint: `episodes.csv` is cut back to the rows the checkpoint covers (checked
/// against the bytes it hashed) and training continues exactly, so the finished run
/// has every episode once and the same result as an uninterrupted one. A checkpoint
/// that fails its checks, or a missing piece, is an error that names it; the run is
/// never silently restarted.
pub fn run_one(
    spec: &RunSpec,
    dir: &Path,
    bar: &ProgressBar,
    overall: Option<&ProgressBar>,
    mode: RunMode,
) -> Result<RunDone, StudyError> {
    let folder = RunFolder::lock(dir)?;
    let state = folder.open(spec, mode.fresh)?;
    if let FolderState::Finished(done) = state {
        bar.inc(done.episodes as u64);
        return Ok(done);
    }
    spec.eval.validate()?;
    let env_cfg = spec.env_config();
    let t0 = std::time::Instant::now();
    let (csv_path, eval_path, ckpt) = (dir.join("episodes.csv"), dir.join("eval.csv"), dir.join("checkpoint"));
    let resume = state == FolderState::Resume;
    let o = open_learner(spec, &env_cfg, (&csv_path, &eval_path), &ckpt, resume)?;
    let (mut learner, written, wall_before) = (o.learner, o.written, o.wall_before);
    bar.inc(written as u64);
    if let Some(o) = overall {
        o.inc(written as u64);
    }
    let out = std::io::BufWriter::new(o.csv);
    let mut logger =
        CsvLogger { out, target: spec.episodes, written, penalty: env_cfg.penalty, bar, overall, err: None };
    let done_evals = written.checked_div(spec.eval.every).unwrap_or(0);
    let mut ev = Evaluator {
        protocol: spec.eval,
        env_cfg: &env_cfg,
        out: std::io::BufWriter::new(o.eval),
        path: &eval_path,
        done: done_evals,
    };
    let checkpoint_every = mode.checkpoint_every;
    let target =
        TrainTarget { csv_path: &csv_path, eval_path: &eval_path, ckpt: &ckpt, checkpoint_every, wall_before, t0 };
    train(learner.as_mut(), &mut logger, &mut ev, &target)?;
    let wall_s = wall_before + t0.elapsed().as_secs_f64();
    let held_out_return = Some(evaluate_into(learner.as_ref(), &mut ev, logger.written)?);
    let eval_return = evaluation_trajectory(learner.policy()?.as_mut(), &env_cfg, spec.seed, dir)?;
    let steps = learner.steps();
    let commit = source_commit();
    let done = RunDone { wall_s, episodes: logger.written, steps, eval_return, held_out_return, commit };
    write_atomic(&dir.join("updates.csv"), &crate::log::updates_csv(learner.log()))?;
    let done_path = dir.join("done.json");
    write_atomic(&done_path, &crate::folder::to_json_text(&done_path, &done)?)?;
    let _ = std::fs::remove_dir_all(&ckpt);
    let _ = std::fs::remove_file(dir.join(crate::folder::CHECKPOINTED));
    Ok(done)
}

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
    std::fs::create_dir_all(&opts.out).map_err(|e| file_err(&opts.out, e))?;
    check_other_runs(runs, opts)?;
    let mine = runs.iter().enumerate().filter(|(n, _)| n % k == i).map(|(_, r)| r);
    let (finished, todo) = split_finished(mine, &opts.out, opts.fresh)?;
    let multi = MultiProgress::new();
    if !opts.progress {
        multi.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let overall = multi.add(ProgressBar::new(todo.iter().map(|r| r.episodes as u64).sum()));
    overall.set_style(
        ProgressStyle::with_template(
            "{prefix:>10} [{bar:30}] {pos}/{len} episodes  {elapsed_precise} ETA {eta_precise}  {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    overall.set_prefix("study");
    let pool = Pool {
        queue: Mutex::new(todo),
        results: Mutex::new(finished),
        first_err: Mutex::new(None),
        multi: &multi,
        overall: &overall,
        opts,
    };
    std::thread::scope(|scope| {
        for _ in 0..opts.jobs {
            scope.spawn(|| pool.work());
        }
    });
    overall.finish_and_clear();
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

fn poisoned() -> StudyError {
    StudyError::Worker
}

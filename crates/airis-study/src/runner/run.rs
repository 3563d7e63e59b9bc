//! One run: its learner opened (fresh, resumed or warm-started), trained with its
//! CSV logs and checkpoints, evaluated by the protocol, and its folder finished.

use super::marks::{CsvMark, check_teacher, csv_mark, open_eval, reopen_csv};
use super::source_commit;
use crate::error::{StudyError, file_err};
use crate::folder::RunDone;
use crate::folder::{FolderState, RunFolder, write_atomic};
use crate::log::{EpisodeRow, TrajectoryRow, write_trajectory};
use crate::spec::RunSpec;
use airis_env::{StepInfo, UavIrsConfig, UavIrsEnv};
use airis_rl::learner::policy_episode;
use airis_rl::{Callback, Control, EpisodeLog, Learner, Policy};
use indicatif::ProgressBar;
use std::io::Write;
use std::path::Path;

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
                o.set_message(format!("last return {:.2}", ep.ret));
            }
        }
        if self.written >= self.target { Control::Stop } else { Control::Continue }
    }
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
    note: &dyn Fn(String),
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
        if spec.variant.teacher.is_some() {
            check_teacher(&ckpt.with_file_name("teacher.json"), mark)?;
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
        warm_start(learner.as_mut(), spec, env_cfg, teacher, &ckpt.with_file_name("teacher.json"), note)?;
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
    note: &dyn Fn(String),
) -> Result<(), StudyError> {
    let name = spec.dir_name();
    let mut progress = |done: usize, total: usize| note(format!("{name}: teacher, {done}/{total} episodes"));
    let r = crate::teacher::warm_start_observed(learner, env_cfg, teacher, spec.seed, &mut progress)?;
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
    /// Whether the run was warm-started by a teacher (its `teacher.json` is marked).
    teacher: bool,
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
        // A stop signal (after this iteration's evaluations, so the checkpoint covers
        // them): checkpoint now, whatever `checkpoint_every` says, and stop.
        let stop = super::stop::requested() && logger.written < logger.target;
        if stop || (t.checkpoint_every > 0 && learner.iterations().is_multiple_of(t.checkpoint_every)) {
            let wall_s = t.wall_before + t.t0.elapsed().as_secs_f64();
            let teacher = t.teacher.then(|| t.ckpt.with_file_name("teacher.json"));
            let mark = csv_mark(t.csv_path, t.eval_path, teacher.as_deref(), logger.written, wall_s)?;
            learner.save_checkpoint(t.ckpt, serde_json::to_value(mark).map_err(|e| file_err(t.ckpt, e))?)?;
            let marker = t.ckpt.with_file_name(crate::folder::CHECKPOINTED);
            if !marker.exists() {
                std::fs::write(&marker, "").map_err(|e| file_err(&marker, e))?;
            }
        }
        if stop {
            let dir = t.ckpt.parent().map(|p| p.display().to_string()).unwrap_or_default();
            return Err(StudyError::Stopped { dir, episodes: logger.written });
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

/// The `done.json` of a finished run in `dir` whose identity matches `spec`, read
/// without writing anything; `None` when it is not finished or `fresh` asks for a
/// new run.
fn finished_without_lock(dir: &Path, spec: &RunSpec, fresh: bool) -> Result<Option<RunDone>, StudyError> {
    if fresh || !crate::folder::check_identity(dir, spec)? {
        return Ok(None);
    }
    let path = dir.join("done.json");
    match airis_validate::read_input_file(&path) {
        Ok(text) => Ok(Some(serde_json::from_str(&text).map_err(|e| file_err(&path, e))?)),
        Err(_) => Ok(None),
    }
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
    // Nothing is written before the config is accepted.
    spec.validate()?;
    super::stop::flag()?;
    let folder = match RunFolder::lock(dir) {
        Ok(f) => f,
        // A finished run needs no lock to be read (on a read-only file system, say):
        // its `done.json` is returned as it is, and nothing is written.
        Err(e) => match finished_without_lock(dir, spec, mode.fresh)? {
            Some(done) => {
                bar.inc(done.episodes as u64);
                return Ok(done);
            }
            None => return Err(e),
        },
    };
    let state = folder.open(spec, mode.fresh)?;
    if let FolderState::Finished(done) = state {
        bar.inc(done.episodes as u64);
        return Ok(done);
    }
    let env_cfg = spec.env_config();
    let t0 = std::time::Instant::now();
    let (csv_path, eval_path, ckpt) = (dir.join("episodes.csv"), dir.join("eval.csv"), dir.join("checkpoint"));
    let resume = state == FolderState::Resume;
    // The phases before and after training show on the run's bar and the study's.
    let note = |m: String| {
        bar.set_message(m.clone());
        if let Some(o) = overall {
            o.set_message(m);
        }
    };
    let o = open_learner(spec, &env_cfg, (&csv_path, &eval_path), &ckpt, resume, &note)?;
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
    let teacher = spec.variant.teacher.is_some();
    let target = TrainTarget {
        csv_path: &csv_path,
        eval_path: &eval_path,
        ckpt: &ckpt,
        checkpoint_every,
        wall_before,
        t0,
        teacher,
    };
    train(learner.as_mut(), &mut logger, &mut ev, &target)?;
    let wall_s = wall_before + t0.elapsed().as_secs_f64();
    note(format!("{}: held-out evaluation, {} episodes", spec.dir_name(), spec.eval.episodes));
    let held_out_return = Some(evaluate_into(learner.as_ref(), &mut ev, logger.written)?);
    let eval_return = evaluation_trajectory(learner.policy()?.as_mut(), &env_cfg, spec.seed, dir)?;
    let steps = learner.steps();
    let commit = source_commit();
    let logger_written = logger.written;
    write_atomic(&dir.join("updates.csv"), &crate::log::updates_csv(learner.log()))?;
    // The log and the evaluations are flushed and complete here.
    drop(logger);
    drop(ev);
    let files = crate::folder::finished_hashes(dir)?;
    let done = RunDone { wall_s, episodes: logger_written, steps, eval_return, held_out_return, commit, files };
    let done_path = dir.join("done.json");
    write_atomic(&done_path, &crate::folder::to_json_text(&done_path, &done)?)?;
    let _ = std::fs::remove_dir_all(&ckpt);
    let _ = std::fs::remove_file(dir.join(crate::folder::CHECKPOINTED));
    Ok(done)
}

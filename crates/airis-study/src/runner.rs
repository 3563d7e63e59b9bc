//! Runs a study's runs in parallel, with a progress bar, CSV logs, the configs used,
//! and resume.
//!
//! Output of one run, in `<out>/<run dir>/`:
//! - `run.json`: the exact [`RunSpec`] (variant, scenario, seed, episodes);
//! - `variant.toml` and `scenario.toml`: the configs used, readable by the loaders;
//! - `episodes.csv`: one line per training episode, flushed as it finishes;
//! - `trajectory.csv`: one deterministic evaluation episode of the final policy;
//! - `done.json`: written last, with the wall time and the evaluation return.
//!
//! - `checkpoint/`: the trainer checkpoint of an unfinished PPO-family run.
//!
//! Resume: a run with `done.json` is skipped. An unfinished PPO-family run with a
//! checkpoint continues from it, exactly (see [`run_one`]); other unfinished runs
//! restart from scratch, their CSV rewritten.
//! Shards: `--shard i/k` keeps the runs whose index in the study is `i mod k`; the
//! plotting step reads whatever run directories exist, so the union of shards'
//! outputs plots as one study.

use crate::error::{StudyError, file_err};
use crate::log::{EpisodeRow, TrajectoryRow, write_trajectory};
use crate::spec::RunSpec;
use airis_env::{Env, StepInfo, UavIrsEnv};
use airis_rl::{Callback, Control, EpisodeLog, OffPolicy, Trainer};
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
    /// Save a PPO run's trainer checkpoint every this many updates (0: never), so
    /// an interrupted run resumes where it was.
    pub checkpoint_every: usize,
}

/// What `done.json` records.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RunDone {
    /// Wall time of training, in seconds.
    pub wall_s: f64,
    /// Episodes logged.
    pub episodes: usize,
    /// Env steps trained.
    pub steps: usize,
    /// Return of the deterministic evaluation episode.
    pub eval_return: f64,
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

fn write_file(path: &Path, text: &str) -> Result<(), StudyError> {
    std::fs::write(path, text).map_err(|e| file_err(path, e))
}

/// The caller data a run stores in its trainer checkpoint: how much of
/// `episodes.csv` the checkpoint covers.
#[derive(Debug, Clone, Copy, Serialize, Deserialize)]
struct CsvMark {
    rows: usize,
    bytes: u64,
    /// Training wall time before this checkpoint, in seconds (over all attempts).
    wall_s: f64,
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
    file.set_len(mark.bytes).map_err(|e| file_err(path, e))?;
    drop(file);
    std::fs::OpenOptions::new().append(true).open(path).map_err(|e| file_err(path, e))
}

/// Runs one spec into `dir`; `bar` counts its episodes, `overall` (if any) too.
///
/// PPO-family runs save a trainer checkpoint in `dir/checkpoint` every
/// `checkpoint_every` updates (0: never). When `dir` holds a checkpoint (and no
/// `done.json`), the run resumes from it: `episodes.csv` is cut back to the rows the
/// checkpoint covers and training continues exactly, so the finished run has every
/// episode once and the same result as an uninterrupted one. A checkpoint that
/// fails its checks is an error that names it; the run is not silently restarted.
/// Off-policy runs restart from scratch (their replay buffer is not checkpointed).
pub fn run_one(
    spec: &RunSpec,
    dir: &Path,
    bar: &ProgressBar,
    overall: Option<&ProgressBar>,
    checkpoint_every: usize,
) -> Result<RunDone, StudyError> {
    std::fs::create_dir_all(dir).map_err(|e| file_err(dir, e))?;
    let _ = std::fs::remove_file(dir.join("done.json"));
    write_file(&dir.join("run.json"), &serde_json::to_string_pretty(spec).unwrap_or_default())?;
    write_file(&dir.join("variant.toml"), &toml::to_string_pretty(&spec.variant).unwrap_or_default())?;
    let env_cfg = spec.env_config();
    write_file(&dir.join("scenario.toml"), &env_cfg.to_toml())?;
    let t0 = std::time::Instant::now();
    let csv_path = dir.join("episodes.csv");
    let ckpt = dir.join("checkpoint");
    let ppo = spec.ppo_config();
    let has_ckpt = airis_rl::checkpoint::latest(&ckpt).join("state.json").exists();
    let make_envs = |n: usize| (0..n).map(|_| UavIrsEnv::new(env_cfg.clone())).collect::<Result<Vec<_>, _>>();
    // A PPO run with a checkpoint resumes; anything else starts afresh.
    let (resumed, file, written, wall_before) = match &ppo {
        Some(cfg) if has_ckpt && csv_path.exists() => {
            let (trainer, user) = Trainer::resume(make_envs(cfg.n_envs)?, cfg.clone(), &ckpt)?;
            let mark: CsvMark = serde_json::from_value(user).map_err(|e| file_err(&ckpt, e))?;
            (Some(trainer), reopen_csv(&csv_path, mark)?, mark.rows, mark.wall_s)
        }
        _ => {
            let _ = std::fs::remove_dir_all(&ckpt);
            let mut f = std::fs::File::create(&csv_path).map_err(|e| file_err(&csv_path, e))?;
            EpisodeRow::write_header(&mut f, env_cfg.users_m.len()).map_err(|e| file_err(&csv_path, e))?;
            (None, f, 0, 0.0)
        }
    };
    bar.inc(written as u64);
    if let Some(o) = overall {
        o.inc(written as u64);
    }
    let out = std::io::BufWriter::new(file);
    let mut logger =
        CsvLogger { out, target: spec.episodes, written, penalty: env_cfg.penalty, bar, overall, err: None };
    // Train; keep a deterministic policy `obs -> action` for the evaluation episode.
    type Policy = Box<dyn FnMut(&[f64]) -> Vec<f64>>;
    let (mut policy, steps): (Policy, usize) = if let Some(cfg) = ppo {
        let mut trainer = match resumed {
            Some(t) => t,
            None => Trainer::new(make_envs(cfg.n_envs)?, cfg)?,
        };
        while logger.written < logger.target && trainer.updates() < trainer.total_updates() {
            let control = trainer.rollout_and_update(&mut logger)?;
            if let Some(e) = logger.err.take() {
                return Err(file_err(&csv_path, e));
            }
            if control == Control::Stop {
                break;
            }
            if checkpoint_every > 0 && trainer.updates() % checkpoint_every == 0 {
                let bytes = std::fs::metadata(&csv_path).map_err(|e| file_err(&csv_path, e))?.len();
                let mark = CsvMark { rows: logger.written, bytes, wall_s: wall_before + t0.elapsed().as_secs_f64() };
                trainer.save_checkpoint(&ckpt, serde_json::to_value(mark).map_err(|e| file_err(&ckpt, e))?)?;
            }
        }
        let mut agent = trainer.agent();
        let mut state = Some(agent.initial_state());
        let policy = move |obs: &[f64]| {
            let s0 = state.take().unwrap_or_else(|| agent.initial_state());
            let (a, s) = agent.act(obs, s0);
            state = Some(s);
            a
        };
        (Box::new(policy), trainer.steps())
    } else if let Some(cfg) = spec.offpolicy_config() {
        let mut learner = OffPolicy::new(UavIrsEnv::new(env_cfg.clone())?, cfg)?;
        learner.run(&mut logger)?;
        let agent = learner.agent();
        (Box::new(move |obs: &[f64]| agent.act(obs)), learner.steps())
    } else {
        return Err(StudyError::Invalid {
            field: "variant".into(),
            reason: "has neither [ppo] nor [offpolicy]".into(),
        });
    };
    if let Some(e) = logger.err {
        return Err(file_err(&csv_path, e));
    }
    let wall_s = wall_before + t0.elapsed().as_secs_f64();
    // One deterministic evaluation episode of the final policy, recorded step by step.
    let mut env = UavIrsEnv::new(env_cfg)?;
    let (obs, info) = env.reset(Some(airis_env::child_seed(spec.seed, airis_env::SeedPurpose::Evaluation, 0)));
    let mut rows = vec![TrajectoryRow::from_info(0, 0.0, info)];
    let mut obs = obs.to_vec();
    let mut eval_return = 0.0;
    let mut scalars = vec![0.0; info.scalar_names().len()];
    loop {
        let a = policy(&obs);
        let st = env.step(&a)?;
        st.info.scalars(&mut scalars);
        if scalars.iter().any(|v| !v.is_finite()) || !st.reward.is_finite() {
            return Err(StudyError::Invalid {
                field: "evaluation".into(),
                reason: "non-finite value in an env step".into(),
            });
        }
        eval_return += st.reward;
        rows.push(TrajectoryRow::from_info(rows.len(), st.reward, st.info));
        if st.done() {
            break;
        }
        obs.copy_from_slice(st.obs);
    }
    let tpath = dir.join("trajectory.csv");
    write_trajectory(&tpath, &rows).map_err(|e| file_err(&tpath, e))?;
    let done = RunDone { wall_s, episodes: logger.written, steps, eval_return };
    write_file(&dir.join("done.json"), &serde_json::to_string_pretty(&done).unwrap_or_default())?;
    let _ = std::fs::remove_dir_all(&ckpt);
    Ok(done)
}

/// Runs every spec of this shard that has no `done.json` yet, `jobs` at a time.
/// Returns `(run index, spec, result)` for the runs this call executed or found done.
pub fn run_study(runs: &[RunSpec], opts: &RunOptions) -> Result<Vec<(RunSpec, RunDone)>, StudyError> {
    let (i, k) = opts.shard;
    if k == 0 || i >= k {
        return Err(StudyError::Invalid { field: "shard".into(), reason: format!("{i}/{k}: need k >= 1 and i < k") });
    }
    std::fs::create_dir_all(&opts.out).map_err(|e| file_err(&opts.out, e))?;
    let mine: Vec<&RunSpec> = runs.iter().enumerate().filter(|(n, _)| n % k == i).map(|(_, r)| r).collect();
    let results = Mutex::new(Vec::new());
    let mut todo = Vec::new();
    for r in mine {
        let dir = opts.out.join(r.dir_name());
        match std::fs::read_to_string(dir.join("done.json")).ok().and_then(|t| serde_json::from_str::<RunDone>(&t).ok())
        {
            Some(done) => results.lock().map_err(|_| poisoned())?.push((r.clone(), done)),
            None => todo.push(r.clone()),
        }
    }
    let total: u64 = todo.iter().map(|r| r.episodes as u64).sum();
    let multi = MultiProgress::new();
    if !opts.progress {
        multi.set_draw_target(indicatif::ProgressDrawTarget::hidden());
    }
    let overall = multi.add(ProgressBar::new(total));
    overall.set_style(
        ProgressStyle::with_template(
            "{prefix:>10} [{bar:30}] {pos}/{len} episodes  {elapsed_precise} ETA {eta_precise}  {msg}",
        )
        .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    overall.set_prefix("study");
    let queue = Mutex::new(todo);
    let first_err: Mutex<Option<StudyError>> = Mutex::new(None);
    std::thread::scope(|scope| {
        for _ in 0..opts.jobs.max(1) {
            scope.spawn(|| {
                loop {
                    let next = queue.lock().ok().and_then(|mut q| if q.is_empty() { None } else { Some(q.remove(0)) });
                    let Some(r) = next else { break };
                    let dir = opts.out.join(r.dir_name());
                    let bar = multi.add(ProgressBar::new(r.episodes as u64));
                    bar.set_style(
                        ProgressStyle::with_template("{prefix:>24} [{bar:20}] {pos}/{len}  {msg}")
                            .unwrap_or_else(|_| ProgressStyle::default_bar()),
                    );
                    bar.set_prefix(r.dir_name());
                    let res = run_one(&r, &dir, &bar, Some(&overall), opts.checkpoint_every);
                    bar.finish_and_clear();
                    match res {
                        Ok(done) => {
                            overall.set_message(format!("{} eval {:.2}", r.dir_name(), done.eval_return));
                            if let Ok(mut v) = results.lock() {
                                v.push((r, done));
                            }
                        }
                        Err(e) => {
                            if let Ok(mut f) = first_err.lock() {
                                f.get_or_insert(e);
                            }
                        }
                    }
                }
            });
        }
    });
    overall.finish_and_clear();
    if let Some(e) = first_err.into_inner().map_err(|_| poisoned())? {
        return Err(e);
    }
    results.into_inner().map_err(|_| poisoned())
}

fn poisoned() -> StudyError {
    StudyError::Invalid { field: "jobs".into(), reason: "a worker thread panicked".into() }
}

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
//! Resume: a run with `done.json` is skipped; an unfinished run is restarted from
//! scratch, its CSV rewritten (runs are the unit of resumption here).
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

/// Runs one spec into `dir`; `bar` counts its episodes, `overall` (if any) too.
pub fn run_one(
    spec: &RunSpec,
    dir: &Path,
    bar: &ProgressBar,
    overall: Option<&ProgressBar>,
) -> Result<RunDone, StudyError> {
    std::fs::create_dir_all(dir).map_err(|e| file_err(dir, e))?;
    let _ = std::fs::remove_file(dir.join("done.json"));
    write_file(&dir.join("run.json"), &serde_json::to_string_pretty(spec).unwrap_or_default())?;
    write_file(&dir.join("variant.toml"), &toml::to_string_pretty(&spec.variant).unwrap_or_default())?;
    let env_cfg = spec.env_config();
    write_file(&dir.join("scenario.toml"), &env_cfg.to_toml())?;
    let t0 = std::time::Instant::now();
    let csv_path = dir.join("episodes.csv");
    let file = std::fs::File::create(&csv_path).map_err(|e| file_err(&csv_path, e))?;
    let mut out = std::io::BufWriter::new(file);
    EpisodeRow::write_header(&mut out, env_cfg.users_m.len()).map_err(|e| file_err(&csv_path, e))?;
    let mut logger =
        CsvLogger { out, target: spec.episodes, written: 0, penalty: env_cfg.penalty, bar, overall, err: None };
    // Train; keep a deterministic policy `obs -> action` for the evaluation episode.
    type Policy = Box<dyn FnMut(&[f64]) -> Vec<f64>>;
    let (mut policy, steps): (Policy, usize) = if let Some(cfg) = spec.ppo_config() {
        let envs = (0..cfg.n_envs).map(|_| UavIrsEnv::new(env_cfg.clone())).collect::<Result<Vec<_>, _>>()?;
        let mut trainer = Trainer::new(envs, cfg)?;
        trainer.run(&mut logger)?;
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
    let wall_s = t0.elapsed().as_secs_f64();
    // One deterministic evaluation episode of the final policy, recorded step by step.
    let mut env = UavIrsEnv::new(env_cfg)?;
    let (obs, info) = env.reset(Some(spec.seed.wrapping_add(1_000_000)));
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
                    let res = run_one(&r, &dir, &bar, Some(&overall));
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

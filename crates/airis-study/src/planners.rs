//! The reference planners on a study's held-out episodes.
//!
//! For each scenario of a study, [`run_planners`] flies the clairvoyant and the causal
//! lattice planners ([`airis_env::uav_irs::planner`], the exact yardstick; the beam
//! search is the fast planner, not run here) on the protocol's held-out episodes
//! ([`crate::eval`]) and writes `planners/<scenario>.csv` (the columns of `eval.csv`,
//! with the planner's name first) and `planners/<scenario>.json` (what they were run
//! on: the scenario, the efforts and the episodes). A file whose identity matches is
//! kept; otherwise it is recomputed (they are derived data) and replaced atomically.
//! The planners fly with `phase_mode = "control"` whatever the variants learn.

use crate::error::{StudyError, file_err};
use crate::eval::{EvalProtocol, EvalRow, check_finite, held_out_seed};
use crate::folder::{refuse_symlink, write_atomic};
use airis_env::uav_irs::metrics::EpisodeMetrics;
use airis_env::uav_irs::planner::{Foresight, LatticeConfig, Method, Planner};
use airis_env::{PhaseMode, UavIrsConfig, UavIrsEnv};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The planners every study runs: the lattice planner of both foresights at the
/// default effort (the causal one planning the rest of the episode), which the effort
/// curves of `docs/reproduction.md` show where the return stops growing.
pub fn reference_planners() -> Vec<Planner> {
    [Foresight::Clairvoyant, Foresight::Causal]
        .into_iter()
        .filter_map(|f| Planner::lattice(f, LatticeConfig::default()).ok())
        .collect()
}

/// What a planner file was computed from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PlannerIdentity {
    airis_version: String,
    scenario: UavIrsConfig,
    efforts: Vec<(String, Method)>,
    episodes: usize,
}

/// One planner's rows on a scenario.
#[derive(Debug, Clone, PartialEq)]
pub struct PlannerRows {
    /// `clairvoyant` or `causal`.
    pub name: String,
    /// One row per held-out episode (`train_episode` 0).
    pub rows: Vec<EvalRow>,
}

fn paths(study_dir: &Path, scenario: &str) -> (PathBuf, PathBuf) {
    let dir = study_dir.join("planners");
    let tag = crate::spec::slug(scenario);
    (dir.join(format!("{tag}.csv")), dir.join(format!("{tag}.json")))
}

/// Flies every planner on the held-out episodes `0..episodes` of `cfg`, on `jobs`
/// threads; returns `(planner, row)` sorted by planner and episode, or the first
/// error.
fn fly_all(
    planners: &[Planner],
    cfg: &UavIrsConfig,
    episodes: usize,
    jobs: usize,
) -> Result<Vec<(usize, EvalRow)>, StudyError> {
    let tasks: Vec<(usize, usize)> = (0..planners.len()).flat_map(|p| (0..episodes).map(move |k| (p, k))).collect();
    let queue = Mutex::new(tasks.iter().copied());
    let results = Mutex::new(Vec::new());
    let first_err = Mutex::new(None);
    let fail = |e: StudyError| {
        if let Ok(mut f) = first_err.lock() {
            f.get_or_insert(e);
        }
    };
    std::thread::scope(|scope| {
        for _ in 0..jobs.max(1) {
            scope.spawn(|| {
                let mut env = match UavIrsEnv::new(cfg.clone()) {
                    Ok(e) => e,
                    Err(e) => return fail(StudyError::from(e)),
                };
                while let Some((p, k)) = queue.lock().ok().and_then(|mut q| q.next()) {
                    let mut m = EpisodeMetrics::default();
                    let res = planners[p].fly(&mut env, held_out_seed(k), |r, i| m.observe(r, i));
                    match res.map_err(StudyError::from).and_then(|_| check_finite(&m.summary())) {
                        Ok(()) => {
                            if let Ok(mut v) = results.lock() {
                                v.push((p, EvalRow { train_episode: 0, episode: k, m: m.summary() }));
                            }
                        }
                        Err(e) => fail(e),
                    }
                }
            });
        }
    });
    if let Some(e) = first_err.into_inner().map_err(|_| StudyError::Worker)? {
        return Err(e);
    }
    let mut rows = results.into_inner().map_err(|_| StudyError::Worker)?;
    rows.sort_by_key(|(p, r)| (*p, r.episode));
    Ok(rows)
}

/// Runs (or keeps) the planners on `scenario` (named `name`) under `study_dir`, with
/// `jobs` threads; returns the seconds spent (0 when kept).
pub fn run_planners(
    study_dir: &Path,
    name: &str,
    scenario: &UavIrsConfig,
    protocol: EvalProtocol,
    jobs: usize,
) -> Result<f64, StudyError> {
    protocol.validate()?;
    let cfg = UavIrsConfig { phase_mode: PhaseMode::Control, ..scenario.clone() };
    let planners = reference_planners();
    let identity = PlannerIdentity {
        airis_version: env!("CARGO_PKG_VERSION").into(),
        scenario: cfg.clone(),
        efforts: planners.iter().map(|p| (p.name(), p.method())).collect(),
        episodes: protocol.episodes,
    };
    let (csv, json) = paths(study_dir, name);
    let stored = std::fs::read_to_string(&json).ok().and_then(|t| serde_json::from_str::<PlannerIdentity>(&t).ok());
    if stored.as_ref() == Some(&identity) && csv.exists() {
        return Ok(0.0);
    }
    let t0 = std::time::Instant::now();
    let rows = fly_all(&planners, &cfg, protocol.episodes, jobs)?;
    let mut text = format!("planner,{}\n", crate::eval::EVAL_HEADER);
    for (p, r) in &rows {
        let mut line = Vec::new();
        r.write(&mut line).map_err(|e| file_err(&csv, e))?;
        text.push_str(&format!("{},{}", planners[*p].name(), String::from_utf8_lossy(&line)));
    }
    let dir = study_dir.join("planners");
    refuse_symlink(&dir)?;
    std::fs::create_dir_all(&dir).map_err(|e| file_err(&dir, e))?;
    write_atomic(&csv, &text)?;
    write_atomic(&json, &crate::folder::to_json_text(&json, &identity)?)?;
    Ok(t0.elapsed().as_secs_f64())
}

/// The planners' rows of scenario `name` under `study_dir` (`planners/<name>.csv`
/// or `.csv.gz`); empty when the study has none.
pub fn load_planners(study_dir: &Path, name: &str) -> Result<Vec<PlannerRows>, StudyError> {
    let (csv, _) = paths(study_dir, name);
    let gz = csv.with_extension("csv.gz");
    let Some(p) = [csv, gz].into_iter().find(|p| p.exists()) else { return Ok(Vec::new()) };
    let text = crate::log::read_text(&p).map_err(|e| file_err(&p, e))?;
    let mut lines = text.lines();
    let header = lines.next().unwrap_or_default();
    if header != format!("planner,{}", crate::eval::EVAL_HEADER) {
        return Err(file_err(&p, format!("the header is not `planner,{}`", crate::eval::EVAL_HEADER)));
    }
    let mut out: Vec<PlannerRows> = Vec::new();
    for l in lines {
        let (name, rest) = l.split_once(',').ok_or_else(|| file_err(&p, format!("`{l}` has no planner name")))?;
        let row = EvalRow::parse_all(&format!("{}\n{rest}", crate::eval::EVAL_HEADER)).map_err(|e| file_err(&p, e))?;
        match out.iter_mut().find(|r| r.name == name) {
            Some(r) => r.rows.extend(row),
            None => out.push(PlannerRows { name: name.to_string(), rows: row }),
        }
    }
    Ok(out)
}

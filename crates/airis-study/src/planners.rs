//! The reference planners on a study's held-out episodes.
//!
//! For each scenario of a study, [`run_planners`] flies the clairvoyant and the causal
//! lattice planners ([`airis_env::uav_irs::planner`], the exact yardstick; the beam
//! search is the fast planner, not run here) on the protocol's held-out episodes
//! ([`crate::eval`]) and writes `planners/<scenario>.csv` (the columns of `eval.csv`,
//! with the planner's name first) and `planners/<scenario>.json` (what they were run
//! on: the scenario, the content of its buildings file, the efforts, the episodes, and
//! the FNV-1a 64 of the csv's bytes). A file whose identity matches, and whose csv
//! has that hash, is kept; otherwise it is recomputed (they are derived data) and
//! replaced atomically. Reading them back ([`load_planners`], [`load_planners_for`])
//! checks the csv's hash and its rows against the identity, so an edited or stale csv
//! never reaches a summary.
//! The planners fly with `phase_mode = "control"` whatever the variants learn.

use crate::error::{StudyError, file_err};
use crate::eval::{EvalProtocol, EvalRow, check_finite, held_out_seed};
use crate::folder::{refuse_symlink, write_atomic};
use airis_env::uav_irs::metrics::EpisodeMetrics;
use airis_env::uav_irs::planner::{Foresight, LatticeConfig, Method, Planner, SearchConfig};
use airis_env::{PhaseMode, UavIrsConfig, UavIrsEnv};
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::sync::Mutex;

/// The planners every study runs: the lattice planner of both foresights at the
/// default effort (the causal one planning the rest of the episode), which the effort
/// curves of `docs/reproduction.md` show where the return stops growing.
///
/// A planner that fails to build is an error, never left out: it is the denominator
/// of every fraction-of-planner column.
pub fn reference_planners() -> Result<Vec<Planner>, StudyError> {
    [Foresight::Clairvoyant, Foresight::Causal]
        .into_iter()
        .map(|f| Planner::lattice(f, LatticeConfig::default()).map_err(StudyError::from))
        .collect()
}

/// The planners of `scenario`: [`reference_planners`], except in a real district
/// (`[city] source = "osm"`), where the causal lattice planner is out of reach. It plans
/// again whenever a user leaves its constant-velocity prediction, and on real streets
/// the users bend at almost every street node: about 100 plans per episode, each a
/// dynamic program over the rest of it, many minutes per episode. There the causal
/// beam search (`SearchConfig::default()`, about 6 s an episode with 1 user and 25 s
/// with 5) stands in beside the clairvoyant lattice planner, which plans once. It is a
/// weaker bound than the lattice: docs/reproduction.md gives both on the same episode.
pub fn reference_planners_for(scenario: &UavIrsConfig) -> Result<Vec<Planner>, StudyError> {
    if scenario.city.source != airis_geom::CitySource::Osm {
        return reference_planners();
    }
    Ok(vec![
        Planner::lattice(Foresight::Clairvoyant, LatticeConfig::default())?,
        Planner::new(Foresight::Causal, SearchConfig::default())?,
    ])
}

/// What a planner file was computed from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct PlannerIdentity {
    airis_version: String,
    scenario: UavIrsConfig,
    efforts: Vec<(String, Method)>,
    episodes: usize,
    /// FNV-1a 64 (16 hex digits) of the scenario's buildings file, when it has one:
    /// the city is identified by its content, not by its path.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    buildings_fnv: Option<String>,
    /// FNV-1a 64 (16 hex digits) of the csv's text, as written.
    #[serde(default)]
    csv_fnv: Option<String>,
}

impl PlannerIdentity {
    /// The identity of the planners on `cfg` (control phases) for `episodes` held-out
    /// episodes, without the csv's hash.
    fn of(cfg: &UavIrsConfig, planners: &[Planner], episodes: usize) -> Result<Self, StudyError> {
        Ok(Self {
            airis_version: env!("CARGO_PKG_VERSION").into(),
            scenario: cfg.clone(),
            efforts: planners.iter().map(|p| (p.name(), p.method())).collect(),
            episodes,
            buildings_fnv: crate::folder::buildings_digest_of(cfg)?,
            csv_fnv: None,
        })
    }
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
    // A long phase (minutes in a district): it shows (crate::progress).
    let phase = crate::progress::Phase::new(None, "planners", tasks.len() as u64, "flights");
    let queue = Mutex::new(tasks.iter().copied());
    let results = Mutex::new(Vec::new());
    let first_err = Mutex::new(None);
    let fail = |e: StudyError| {
        if let Ok(mut f) = first_err.lock() {
            f.get_or_insert(e);
        }
    };
    std::thread::scope(|scope| {
        for _ in 0..jobs.clamp(1, tasks.len().max(1)) {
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
                            let summary = m.summary();
                            let ret = summary.ret;
                            if let Ok(mut v) = results.lock() {
                                v.push((p, EvalRow { train_episode: 0, episode: k, m: summary }));
                            }
                            phase.bar().inc(1);
                            phase.bar().set_message(format!("{} episode {k}: return {ret:.2}", planners[p].name()));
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
    let planners = reference_planners_for(&cfg)?;
    let mut identity = PlannerIdentity::of(&cfg, &planners, protocol.episodes)?;
    let (csv, json) = paths(study_dir, name);
    if read_checked(&csv, &json).is_ok_and(|(stored, _)| PlannerIdentity { csv_fnv: None, ..stored } == identity) {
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
    identity.csv_fnv = Some(airis_validate::fnv1a_hex(text.as_bytes()));
    write_atomic(&csv, &text)?;
    write_atomic(&json, &crate::folder::to_json_text(&json, &identity)?)?;
    Ok(t0.elapsed().as_secs_f64())
}

/// Reads a planner file pair: the identity in `json` and the text of `csv` (or its
/// `.csv.gz`), checked against each other: the csv's FNV-1a 64 is the identity's.
/// Each file is read only if it is a regular file of bounded size
/// ([`airis_validate::read_input_file`]), so a FIFO or a device never hangs a study.
fn read_checked(csv: &Path, json: &Path) -> Result<(PlannerIdentity, String), StudyError> {
    let id_text = airis_validate::read_input_file(json).map_err(|e| file_err(json, e))?;
    let identity: PlannerIdentity = serde_json::from_str(&id_text).map_err(|e| file_err(json, e))?;
    let gz = csv.with_extension("csv.gz");
    let p = [csv.to_path_buf(), gz].into_iter().find(|p| p.exists()).unwrap_or_else(|| csv.to_path_buf());
    if !std::fs::symlink_metadata(&p).is_ok_and(|m| m.is_file()) {
        return Err(file_err(&p, "missing, or not a regular file"));
    }
    let text = crate::log::read_text(&p).map_err(|e| file_err(&p, e))?;
    let fnv = airis_validate::fnv1a_hex(text.as_bytes());
    match &identity.csv_fnv {
        Some(h) if *h == fnv => Ok((identity, text)),
        Some(h) => Err(file_err(
            &p,
            format!(
                "its FNV-1a 64 is {fnv}, `{}` records {h}: the file was edited or replaced (delete both to recompute)",
                json.display()
            ),
        )),
        None => Err(file_err(
            json,
            "records no hash of the planners' csv (written by an older airis): delete both to recompute",
        )),
    }
}

/// The planners' rows of scenario `name` under `study_dir` (`planners/<name>.csv`
/// or `.csv.gz`, checked against `planners/<name>.json`: its hash, and each planner
/// of the identity with one row per held-out episode); empty when the study has
/// none.
pub fn load_planners(study_dir: &Path, name: &str) -> Result<Vec<PlannerRows>, StudyError> {
    Ok(load_identified(study_dir, name)?.map(|(_, rows)| rows).unwrap_or_default())
}

/// [`load_planners`], and the planners must have been run on `scenario` (with the
/// control phases) for `protocol`'s episodes, with today's efforts: a planner file
/// of another scenario, city, effort or protocol is an error naming the file and
/// what differs, never a silent yardstick.
pub fn load_planners_for(
    study_dir: &Path,
    name: &str,
    scenario: &UavIrsConfig,
    protocol: EvalProtocol,
) -> Result<Vec<PlannerRows>, StudyError> {
    let Some((stored, rows)) = load_identified(study_dir, name)? else { return Ok(Vec::new()) };
    let cfg = UavIrsConfig { phase_mode: PhaseMode::Control, ..scenario.clone() };
    let want = PlannerIdentity::of(&cfg, &reference_planners_for(&cfg)?, protocol.episodes)?;
    let got = PlannerIdentity { csv_fnv: None, ..stored };
    if got != want {
        let (_, json) = paths(study_dir, name);
        let what = if got.episodes != want.episodes {
            format!("{} held-out episodes, the runs {}", got.episodes, want.episodes)
        } else if got.buildings_fnv != want.buildings_fnv {
            "another buildings file's content".into()
        } else if got.efforts != want.efforts {
            "other planner efforts".into()
        } else {
            "another scenario".into()
        };
        return Err(file_err(
            &json,
            format!("the planners were run for {what}: rerun the study without --plot-only to recompute them"),
        ));
    }
    Ok(rows)
}

/// The identity and rows of the planner files of `name`, `None` when there are none.
fn load_identified(study_dir: &Path, name: &str) -> Result<Option<(PlannerIdentity, Vec<PlannerRows>)>, StudyError> {
    let (csv, json) = paths(study_dir, name);
    let gz = csv.with_extension("csv.gz");
    if !csv.exists() && !gz.exists() && !json.exists() {
        return Ok(None);
    }
    let (identity, text) = read_checked(&csv, &json)?;
    let p = csv;
    let out = parse_rows(&p, &text)?;
    for (planner, _) in &identity.efforts {
        let n = out.iter().find(|r| r.name == *planner).map_or(0, |r| r.rows.len());
        let in_order = out
            .iter()
            .find(|r| r.name == *planner)
            .is_some_and(|r| r.rows.iter().enumerate().all(|(k, row)| row.episode == k));
        if n != identity.episodes || !in_order {
            return Err(file_err(
                &p,
                format!("`{planner}` has {n} rows, its identity says episodes 0..{}", identity.episodes),
            ));
        }
    }
    if let Some(extra) = out.iter().find(|r| !identity.efforts.iter().any(|(n, _)| *n == r.name)) {
        return Err(file_err(&p, format!("rows of `{}`, a planner its identity does not list", extra.name)));
    }
    Ok(Some((identity, out)))
}

/// The rows of a planners' csv text read from `p`.
fn parse_rows(p: &Path, text: &str) -> Result<Vec<PlannerRows>, StudyError> {
    let p = p.to_path_buf();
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

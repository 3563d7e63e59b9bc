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
//! - [`summary`] — tables.

pub mod error;
pub mod eval;
pub mod folder;
pub mod log;
pub mod planners;
pub mod plot;
pub mod runner;
pub mod spec;
pub mod stats;
pub mod summary;
pub mod teacher;

pub use error::StudyError;
pub use runner::{RunDone, RunMode, RunOptions, run_one, run_study};
pub use spec::{RunSpec, Variant, grid, slug};

use airis_env::{UavIrsConfig, UavIrsEnv};
use clap::Parser;
use log::{EpisodeRow, read_trajectory};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// The most seeds a study runs per (variant, scenario).
pub const MAX_SEEDS: u64 = 10_000;

/// Flags every study example takes.
#[derive(Debug, Clone, Parser)]
pub struct StudyArgs {
    /// Training episodes per run (default: the example's quick budget).
    #[arg(long)]
    pub episodes: Option<usize>,
    /// The paper's budget: 3000 episodes per run.
    #[arg(long)]
    pub full: bool,
    /// Seeds per (variant, scenario): N seeds from the study's first (1..=N).
    #[arg(long, default_value_t = 2)]
    pub seeds: u64,
    /// Parallel runs.
    #[arg(long, default_value_t = 2)]
    pub jobs: usize,
    /// Output folder.
    #[arg(long, default_value = "runs")]
    pub out: PathBuf,
    /// This process's share, `i/k` (Slurm arrays, GNU parallel).
    #[arg(long, default_value = "0/1")]
    pub shard: String,
    /// Skip training: redraw figures and tables from existing run folders.
    #[arg(long)]
    pub plot_only: bool,
    /// Hide progress bars.
    #[arg(long)]
    pub quiet: bool,
    /// Checkpoint PPO-family runs every N updates (0: never), so that an interrupted
    /// study resumes mid-run.
    #[arg(long, default_value_t = 25)]
    pub checkpoint_every: usize,
    /// After the study, export its finished runs to `DIR/<study>` as committed
    /// results (compressed logs, configs, figures and summary; see [`export`]).
    #[arg(long, value_name = "DIR")]
    pub export: Option<PathBuf>,
    /// Retrain every run of this shard from scratch, replacing what its folder holds
    /// (without it, a folder that holds another run, e.g. another budget, is an error).
    #[arg(long)]
    pub fresh: bool,
    /// Evaluate each run on the held-out episodes every N training episodes (0: at the
    /// end only; [`eval`]).
    #[arg(long, default_value_t = 300)]
    pub eval_every: usize,
    /// Held-out episodes per evaluation, and the planners' episodes.
    #[arg(long, default_value_t = 20)]
    pub eval_episodes: usize,
}

/// A study: its name, variants, scenarios and quick budget.
#[derive(Debug, Clone)]
pub struct StudyDef {
    /// Folder name under `--out`.
    pub name: String,
    /// Variants to compare.
    pub variants: Vec<Variant>,
    /// Scenarios `(label, config)`.
    pub scenarios: Vec<(String, UavIrsConfig)>,
    /// Episodes per run by default.
    pub quick_episodes: usize,
    /// The first seed: `--seeds N` runs seeds `first_seed ..= first_seed + N - 1`
    /// (1 for the studies; the tuning grid uses seeds of its own).
    pub first_seed: u64,
    /// Scenario label -> the names of the variants that run on it; a scenario not
    /// listed runs every variant (e.g. multi-user: five algorithms with 5 users,
    /// EPPO alone with 2 to 4).
    pub only: Vec<(String, Vec<String>)>,
}

impl StudyDef {
    /// A study of `variants` on the paper's single-user scenario, seeds from 1.
    pub fn single_user(name: &str, variants: Vec<Variant>, quick_episodes: usize) -> Self {
        Self {
            name: name.into(),
            variants,
            scenarios: vec![("single_user".into(), UavIrsConfig::single_user())],
            quick_episodes,
            first_seed: 1,
            only: vec![],
        }
    }

    /// The study's runs for `seeds` seeds of `episodes` episodes: the grid of
    /// variants x scenarios x seeds, less the pairs that [`StudyDef::only`] leaves out.
    pub fn runs(&self, seeds: u64, episodes: usize) -> Vec<RunSpec> {
        let seeds: Vec<u64> = (0..seeds).map(|k| self.first_seed.saturating_add(k)).collect();
        let keep = |r: &RunSpec| match self.only.iter().find(|(s, _)| *s == r.scenario_name) {
            Some((_, names)) => names.contains(&r.variant.name),
            None => true,
        };
        grid(&self.variants, &self.scenarios, &seeds, episodes).into_iter().filter(keep).collect()
    }
}

/// Episodes per run with `--full`.
pub const FULL_EPISODES: usize = 3000;

/// Parses `i/k`.
pub fn parse_shard(s: &str) -> Result<(usize, usize), StudyError> {
    let bad = || crate::error::invalid("--shard", format!("`{s}`"), "i/k with 0 <= i < k");
    let (a, b) = s.split_once('/').ok_or_else(bad)?;
    let (i, k): (usize, usize) = (a.trim().parse().map_err(|_| bad())?, b.trim().parse().map_err(|_| bad())?);
    if k == 0 || i >= k {
        return Err(bad());
    }
    Ok((i, k))
}

/// A finished run read back from its folder.
#[derive(Debug, Clone)]
pub struct LoadedRun {
    /// Its spec.
    pub spec: RunSpec,
    /// Its completion record.
    pub done: RunDone,
    /// Its episode rows.
    pub rows: Vec<EpisodeRow>,
    /// Its evaluation rows (`eval.csv`; empty for runs made before the protocol).
    pub eval: Vec<eval::EvalRow>,
    /// Its folder.
    pub dir: PathBuf,
}

/// Reads every finished run under `dir` (folders with `run.json` and `done.json`;
/// the log is `episodes.csv` or, in committed results, `episodes.csv.gz`).
pub fn load_runs(dir: &Path) -> Result<Vec<LoadedRun>, StudyError> {
    let mut out = Vec::new();
    let Ok(entries) = std::fs::read_dir(dir) else { return Ok(out) };
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).filter(|p| p.is_dir()).collect();
    paths.sort();
    for p in paths {
        let (Ok(spec), Ok(done)) =
            (std::fs::read_to_string(p.join("run.json")), std::fs::read_to_string(p.join("done.json")))
        else {
            continue;
        };
        let spec: RunSpec = serde_json::from_str(&spec).map_err(|e| error::file_err(&p.join("run.json"), e))?;
        let done: RunDone = serde_json::from_str(&done).map_err(|e| error::file_err(&p.join("done.json"), e))?;
        let csv = [p.join("episodes.csv"), p.join("episodes.csv.gz")].into_iter().find(|c| c.exists());
        let csv = csv.unwrap_or_else(|| p.join("episodes.csv"));
        let rows = EpisodeRow::read_all(&csv).map_err(|e| error::file_err(&csv, e))?;
        let eval = eval::EvalRow::read_dir(&p)?;
        out.push(LoadedRun { spec, done, rows, eval, dir: p });
    }
    Ok(out)
}

/// Copies every finished run under `from` to `to` as committed results: per run
/// `run.json`, `variant.toml`, `scenario.toml`, `done.json`, `trajectory.csv` and
/// the log compressed as `episodes.csv.gz`; then draws the figures and the summary
/// there. Unfinished runs are left out. Returns the number of runs exported.
pub fn export(def: &StudyDef, from: &Path, to: &Path) -> Result<usize, StudyError> {
    let runs = load_runs(from)?;
    folder::refuse_symlink(to)?;
    std::fs::create_dir_all(to).map_err(|e| error::file_err(to, e))?;
    // Copying a folder onto itself (directly or through a link) would truncate every
    // file it copies: refuse before touching anything.
    if same_file(from, to) {
        return Err(crate::error::invalid(
            "--export",
            format!("`{}`", to.display()),
            format!("a folder other than the study folder `{}` itself", from.display()),
        ));
    }
    for r in &runs {
        let name = r.dir.file_name().map(PathBuf::from).unwrap_or_default();
        let dst = to.join(&name);
        folder::refuse_symlink(&dst)?;
        std::fs::create_dir_all(&dst).map_err(|e| error::file_err(&dst, e))?;
        for f in ["run.json", "variant.toml", "scenario.toml", "done.json", "trajectory.csv", "eval.csv"] {
            let (a, b) = (r.dir.join(f), dst.join(f));
            if f == "eval.csv" && !a.exists() {
                continue;
            }
            copy_file(&a, &b)?;
        }
        let csv = log::read_text(&r.dir.join("episodes.csv")).map_err(|e| error::file_err(&r.dir, e))?;
        let gz = dst.join("episodes.csv.gz");
        folder::refuse_symlink(&gz)?;
        log::write_gz(&gz, &csv).map_err(|e| error::file_err(&gz, e))?;
    }
    let planners = from.join("planners");
    if planners.is_dir() {
        let dst = to.join("planners");
        folder::refuse_symlink(&dst)?;
        std::fs::create_dir_all(&dst).map_err(|e| error::file_err(&dst, e))?;
        for e in std::fs::read_dir(&planners).map_err(|e| error::file_err(&planners, e))?.flatten() {
            let (a, b) = (e.path(), dst.join(e.file_name()));
            if a.extension().is_some_and(|x| x == "csv" || x == "json") {
                copy_file(&a, &b)?;
            }
        }
    }
    report(def, to)?;
    Ok(runs.len())
}

/// Whether `a` and `b` name the same existing file or folder.
fn same_file(a: &Path, b: &Path) -> bool {
    matches!((a.canonicalize(), b.canonicalize()), (Ok(x), Ok(y)) if x == y)
}

/// Copies `a` to `b`, refusing a link at `b` and a copy of a file onto itself.
fn copy_file(a: &Path, b: &Path) -> Result<(), StudyError> {
    folder::refuse_symlink(b)?;
    if same_file(a, b) {
        return Err(error::file_err(b, format!("is `{}` itself: a copy onto itself would empty it", a.display())));
    }
    std::fs::copy(a, b).map_err(|e| error::file_err(a, e))?;
    Ok(())
}

/// Runs a study from the command line: trains the missing runs of this shard, then
/// draws the figures and the summary from every finished run in the study folder.
/// Returns the study folder.
pub fn run_cli(def: &StudyDef, args: &StudyArgs) -> Result<PathBuf, StudyError> {
    let episodes = if args.full { FULL_EPISODES } else { args.episodes.unwrap_or(def.quick_episodes) };
    if episodes == 0 {
        return Err(crate::error::invalid("--episodes", 0, "at least 1"));
    }
    if args.seeds == 0 || args.seeds > MAX_SEEDS {
        return Err(crate::error::invalid("--seeds", args.seeds, format!("in 1..={MAX_SEEDS}")));
    }
    if def.first_seed.checked_add(args.seeds - 1).is_none() {
        return Err(crate::error::invalid("--seeds", args.seeds, format!("at most {} - first seed", u64::MAX)));
    }
    for (name, sc) in &def.scenarios {
        if episodes.checked_mul(sc.horizon).is_none_or(|s| s > spec::MAX_RUN_STEPS) {
            return Err(crate::error::invalid(
                "--episodes",
                episodes,
                format!(
                    "episodes x horizon at most {} env steps (scenario {name} has horizon {})",
                    spec::MAX_RUN_STEPS,
                    sc.horizon
                ),
            ));
        }
    }
    if args.jobs == 0 {
        return Err(crate::error::invalid("--jobs", 0, "at least 1"));
    }
    let shard = parse_shard(&args.shard)?;
    let dir = args.out.join(&def.name);
    let protocol = eval::EvalProtocol { every: args.eval_every, episodes: args.eval_episodes };
    protocol.validate()?;
    let mut runs = def.runs(args.seeds, episodes);
    for r in &mut runs {
        r.eval = protocol;
    }
    if !args.plot_only {
        let opts = RunOptions {
            out: dir.clone(),
            jobs: args.jobs,
            shard,
            progress: !args.quiet,
            checkpoint_every: args.checkpoint_every,
            fresh: args.fresh,
        };
        let t0 = std::time::Instant::now();
        let done = run_study(&runs, &opts)?;
        println!(
            "{}: {} runs of {episodes} episodes finished in {:.1} s (shard {}/{})",
            def.name,
            done.len(),
            t0.elapsed().as_secs_f64(),
            shard.0,
            shard.1
        );
        // The reference planners on the held-out episodes, once per scenario (shard 0).
        if shard.0 == 0 {
            for (name, sc) in &def.scenarios {
                let s = planners::run_planners(&dir, name, sc, protocol, args.jobs)?;
                if s > 0.0 {
                    println!("{}: planners on {name}'s held-out episodes in {s:.1} s", def.name);
                }
            }
        }
    }
    report(def, &dir)?;
    if let Some(to) = &args.export {
        let n = export(def, &dir, &to.join(&def.name))?;
        println!("exported {n} finished runs to {}", to.join(&def.name).display());
    }
    Ok(dir)
}

/// One learning-curve figure of a study: the file name's suffix, what it shows, the
/// y-axis label, and the per-episode quantity.
struct Curve {
    file: &'static str,
    what: &'static str,
    unit: &'static str,
    metric: fn(&EpisodeRow) -> f64,
}

/// The learning curves drawn for every scenario (and, for a one-variant study over
/// several scenarios, across them: those with `across`).
const CURVES: [(Curve, bool); 4] = [
    (Curve { file: "reward", what: "episode return", unit: "return (Mbit/J)", metric: |r| r.ret }, true),
    (Curve { file: "rate", what: "average sum rate", unit: "Mbit/s", metric: |r| r.rate_mbps }, true),
    (Curve { file: "energy", what: "energy per episode", unit: "kJ", metric: |r| r.energy_j / 1e3 }, true),
    (Curve { file: "penalty", what: "boundary penalty per episode", unit: "penalty", metric: |r| r.penalty }, false),
];

/// The finished runs of one (scenario, variant), in the definition's order.
type Group<'a> = (String, Vec<&'a LoadedRun>);

/// Groups `runs` by scenario index, then variant, in the definition's order.
fn group_runs<'a>(def: &StudyDef, runs: &'a [LoadedRun]) -> BTreeMap<(usize, usize), Vec<&'a LoadedRun>> {
    let mut groups: BTreeMap<(usize, usize), Vec<&LoadedRun>> = BTreeMap::new();
    for r in runs {
        let vi = def.variants.iter().position(|v| v.name == r.spec.variant.name).unwrap_or(usize::MAX);
        let si = def.scenarios.iter().position(|(n, _)| n == &r.spec.scenario_name).unwrap_or(usize::MAX);
        groups.entry((si, vi)).or_default().push(r);
    }
    groups
}

/// Every seed's curve of `metric` for each group.
fn series(groups: &[Group<'_>], metric: fn(&EpisodeRow) -> f64) -> Vec<plot::Series> {
    groups
        .iter()
        .map(|(name, rs)| plot::Series {
            name: name.clone(),
            seeds: rs.iter().map(|r| r.rows.iter().map(metric).collect()).collect(),
        })
        .collect()
}

/// Refuses to draw into a path that is a symlink (it could point out of `--out`).
fn figure_path(fig: &Path, name: String) -> Result<PathBuf, StudyError> {
    let p = fig.join(name);
    folder::refuse_symlink(&p)?;
    Ok(p)
}

fn plot_err(fig: &Path) -> impl Fn(String) -> StudyError + '_ {
    move |e| StudyError::File { path: fig.display().to_string(), reason: e }
}

/// One scenario's figures (the curves, each user's rate, the trajectories).
fn scenario_report(
    def: &StudyDef,
    (sname, scfg): (&str, &UavIrsConfig),
    groups: &[Group<'_>],
    fig: &Path,
    window: usize,
) -> Result<(), StudyError> {
    let tag = slug(sname);
    let title = |what: &str| format!("{} ({sname}): {what}", def.name);
    for (c, _) in &CURVES {
        let path = figure_path(fig, format!("{tag}_{}.svg", c.file))?;
        plot::curves(&path, &title(c.what), c.unit, &series(groups, c.metric), window).map_err(plot_err(fig))?;
    }
    let users = scfg.users_m.len();
    if users > 1 {
        for (name, rs) in groups {
            let per_user: Vec<plot::Series> = (0..users)
                .map(|u| plot::Series {
                    name: format!("user {}", u + 1),
                    seeds: rs
                        .iter()
                        .map(|r| r.rows.iter().map(|e| e.user_rates_mbps.get(u).copied().unwrap_or(0.0)).collect())
                        .collect(),
                })
                .collect();
            let path = figure_path(fig, format!("{tag}_{}_user_rates.svg", slug(name)))?;
            plot::curves(&path, &title(&format!("{name}: each user's rate")), "Mbit/s", &per_user, window)
                .map_err(plot_err(fig))?;
        }
    }
    // 3-D trajectories of the first seed of each variant.
    let env = UavIrsEnv::new(scfg.clone())?;
    let trajs: Vec<(String, Vec<log::TrajectoryRow>)> = groups
        .iter()
        .filter_map(|(name, rs)| read_trajectory(&rs[0].dir.join("trajectory.csv")).ok().map(|t| (name.clone(), t)))
        .collect();
    let cc = env.city().config();
    let path = figure_path(fig, format!("{tag}_trajectory.svg"))?;
    let (area, source) = ((cc.size_x_m, cc.size_y_m), scfg.source_m);
    plot::trajectory_3d(&path, &title("evaluation trajectories"), env.city().buildings(), area, source, &trajs)
        .map_err(plot_err(fig))?;
    Ok(())
}

/// One scenario's summary section; `planners` are the planners' rows on it.
fn scenario_summary(sname: &str, groups: &[Group<'_>], planners: &[planners::PlannerRows]) -> String {
    let inputs: Vec<summary::SummaryInput> = groups
        .iter()
        .map(|(name, rs)| summary::SummaryInput {
            name: name.clone(),
            seeds: rs.iter().map(|r| r.rows.clone()).collect(),
            wall_s: rs.iter().map(|r| r.done.wall_s).collect(),
        })
        .collect();
    let mut md = format!(
        "## {sname}\n\n{}\nMeans and 95% intervals over seeds (Student's t), final 100 episodes:\n\n{}\n",
        summary::table(&inputs, 100),
        summary::ci_table(&inputs, 100)
    );
    let evals: Vec<summary::EvalInput> = groups
        .iter()
        .filter(|(_, rs)| rs.iter().all(|r| !r.eval.is_empty()))
        .map(|(name, rs)| summary::EvalInput {
            name: name.clone(),
            seeds: rs.iter().map(|r| eval::final_rows(&r.eval).to_vec()).collect(),
        })
        .collect();
    if !evals.is_empty() || !planners.is_empty() {
        md.push_str(&format!(
            "Held-out evaluation (the final deterministic policy on the protocol's held-out episodes; \
             means and 95% intervals over seeds, planners over episodes):\n\n{}\n",
            summary::eval_table(&evals, planners)
        ));
    }
    md
}

/// The runs of scenario `si`, one group per variant.
fn in_scenario<'a>(groups: &BTreeMap<(usize, usize), Vec<&'a LoadedRun>>, si: usize) -> Vec<Group<'a>> {
    groups.iter().filter(|((s, _), _)| *s == si).map(|(_, v)| (v[0].spec.variant.name.clone(), v.clone())).collect()
}

/// The study's `summary.md`: per scenario, the table of final-100-episode means over
/// seeds, and the held-out evaluation table where the runs have `eval.csv` or the
/// study folder `dir` has planners. It depends only on the run folders' logs,
/// `done.json` and the planners' files, so committed results can be checked against
/// it ([`report`] writes it).
pub fn summary_markdown(def: &StudyDef, dir: &Path, runs: &[LoadedRun]) -> Result<String, StudyError> {
    let groups = group_runs(def, runs);
    let mut md = format!("# {}\n\nFinal-{}-episode mean ± std over seeds (std across seeds).\n\n", def.name, 100);
    for (si, (sname, _)) in def.scenarios.iter().enumerate() {
        let in_sc = in_scenario(&groups, si);
        if !in_sc.is_empty() {
            let planners = planners::load_planners(dir, sname)?;
            md.push_str(&scenario_summary(sname, &in_sc, &planners));
        }
    }
    Ok(md)
}

/// Draws the standard figures and the summary of a study folder.
pub fn report(def: &StudyDef, dir: &Path) -> Result<(), StudyError> {
    let runs = load_runs(dir)?;
    if runs.is_empty() {
        return Err(StudyError::NoRuns { dir: dir.display().to_string() });
    }
    let fig = dir.join("figures");
    folder::refuse_symlink(&fig)?;
    std::fs::create_dir_all(&fig).map_err(|e| error::file_err(&fig, e))?;
    let groups = group_runs(def, &runs);
    let window = (runs.iter().map(|r| r.rows.len()).max().unwrap_or(10) / 20).clamp(1, 100);
    for (si, (sname, scfg)) in def.scenarios.iter().enumerate() {
        let in_sc = in_scenario(&groups, si);
        if !in_sc.is_empty() {
            scenario_report(def, (sname, scfg), &in_sc, &fig, window)?;
        }
    }
    // One variant over several scenarios (IRS sizes, user counts): the scenarios side by side.
    if def.variants.len() == 1 && def.scenarios.len() > 1 {
        let vname = &def.variants[0].name;
        let across: Vec<Group<'_>> = def
            .scenarios
            .iter()
            .enumerate()
            .filter_map(|(si, (sname, _))| {
                in_scenario(&groups, si).into_iter().next().map(|(_, rs)| (sname.clone(), rs))
            })
            .collect();
        for (c, _) in CURVES.iter().filter(|(_, a)| *a) {
            let title = format!("{}: {vname} {} across scenarios", def.name, c.what);
            let path = figure_path(&fig, format!("across_{}.svg", c.file))?;
            plot::curves(&path, &title, c.unit, &series(&across, c.metric), window).map_err(plot_err(&fig))?;
        }
    }
    let md = summary_markdown(def, dir, &runs)?;
    let p = dir.join("summary.md");
    folder::refuse_symlink(&p)?;
    std::fs::write(&p, &md).map_err(|e| error::file_err(&p, e))?;
    println!("{md}");
    println!("figures in {}", fig.display());
    Ok(())
}

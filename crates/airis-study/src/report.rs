//! A study's report: the learning-curve figures and `summary.md` from its finished
//! runs and the planners, and the export of finished runs as committed results with
//! their report ([`export`]).

use crate::error::StudyError;
use crate::log::{EpisodeRow, read_trajectory};
use crate::results::{LoadedRun, load_runs};
use crate::spec::slug;
use crate::study::StudyDef;
use crate::{error, eval, folder, log, planners, plot, summary};
use airis_env::{UavIrsConfig, UavIrsEnv};
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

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
/// A figure already there that has other hard links is unlinked first, so that the
/// new drawing never writes through a link into another folder's copy.
fn figure_path(fig: &Path, name: String) -> Result<PathBuf, StudyError> {
    let p = fig.join(name);
    folder::refuse_symlink(&p)?;
    #[cfg(unix)]
    {
        use std::os::unix::fs::MetadataExt;
        if std::fs::metadata(&p).is_ok_and(|m| m.is_file() && m.nlink() > 1) {
            std::fs::remove_file(&p).map_err(|e| error::file_err(&p, e))?;
        }
    }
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
    // 3-D trajectories of the first seed of each variant; an unreadable one is named
    // here and in `summary.md`, never dropped in silence.
    let env = UavIrsEnv::new(scfg.clone())?;
    let (trajs, unreadable) = figure_trajectories(groups);
    for u in &unreadable {
        eprintln!("{}: {sname}'s trajectory figure leaves out {u}", def.name);
    }
    // The clairvoyant planner on the same evaluation episode, drawn first: the
    // yardstick beside the learners' flights.
    let mut paths = planner_path(scfg, groups)?.into_iter().collect::<Vec<_>>();
    paths.extend(trajs);
    let cc = env.city().config();
    let path = figure_path(fig, format!("{tag}_trajectory.svg"))?;
    let (area, source) = ((cc.size_x_m, cc.size_y_m), scfg.source_m);
    plot::trajectory_3d(&path, &title(&episode_title(groups)), env.city().buildings(), area, source, &paths)
        .map_err(plot_err(fig))?;
    city_map(def, (sname, scfg), groups, paths, &figure_path(fig, format!("{tag}_map.svg"))?)?;
    Ok(())
}

/// The first seeds of the variants, in order.
fn first_seeds(groups: &[Group<'_>]) -> Vec<u64> {
    groups.iter().map(|(_, rs)| rs[0].spec.seed).collect()
}

/// Which evaluation episode the trajectory figures show.
fn episode_title(groups: &[Group<'_>]) -> String {
    let seeds = first_seeds(groups);
    match seeds.first() {
        Some(&s) if seeds.iter().all(|&t| t == s) => format!("seed {s}'s evaluation episode"),
        _ => "each variant's first seed's evaluation episode".into(),
    }
}

/// The clairvoyant lattice planner ([`planners::reference_planners`]'s first) flown on
/// the first variant's first seed's deterministic evaluation episode, the episode of
/// its `trajectory.csv` (`None` without runs).
fn planner_path(scfg: &UavIrsConfig, groups: &[Group<'_>]) -> Result<Option<Drawn>, StudyError> {
    let Some(&seed) = first_seeds(groups).first() else { return Ok(None) };
    let cfg = UavIrsConfig { phase_mode: airis_env::PhaseMode::Control, ..scfg.clone() };
    let mut env = UavIrsEnv::new(cfg)?;
    let reset = airis_env::child_seed(seed, airis_env::SeedPurpose::Evaluation, 0);
    let Some(planner) = planners::reference_planners()?.into_iter().next() else { return Ok(None) };
    let mut rows = Vec::new();
    planner.fly(&mut env, reset, |reward, info| {
        rows.push(log::TrajectoryRow::from_info(rows.len(), reward.unwrap_or(0.0), info))
    })?;
    Ok(Some((format!("{} planner", planner.name()), rows)))
}

/// The scenario's top-down map ([`crate::map::city_map`]): `paths` (the clairvoyant
/// planner's and each variant's first seed's, on that seed's deterministic evaluation
/// episode).
fn city_map(
    def: &StudyDef,
    (sname, scfg): (&str, &UavIrsConfig),
    groups: &[Group<'_>],
    paths: Vec<Drawn>,
    path: &Path,
) -> Result<(), StudyError> {
    let env = UavIrsEnv::new(scfg.clone())?;
    let what = if env.city().prisms().is_empty() { "the city" } else { "the district" };
    crate::map::city_map(
        path,
        &format!("{} ({sname}): {what}, {}", def.name, episode_title(groups)),
        env.city(),
        scfg.source_m,
        &paths,
    )
    .map_err(|e| StudyError::File { path: path.display().to_string(), reason: e })
}

/// A drawn trajectory: the variant's name and its rows.
type Drawn = (String, Vec<log::TrajectoryRow>);

/// The trajectories the figure draws (the first seed of each variant), and one line
/// per `trajectory.csv` that could not be read (its path and why).
fn figure_trajectories(groups: &[Group<'_>]) -> (Vec<Drawn>, Vec<String>) {
    let (mut drawn, mut unreadable) = (Vec::new(), Vec::new());
    for (name, rs) in groups {
        let p = rs[0].dir.join("trajectory.csv");
        match read_trajectory(&p) {
            Ok(t) => drawn.push((name.clone(), t)),
            Err(e) => unreadable.push(format!("`{}` ({e})", p.display())),
        }
    }
    (drawn, unreadable)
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
    let (_, unreadable) = figure_trajectories(groups);
    if !unreadable.is_empty() {
        md.push_str("Left out of the trajectory figure, unreadable:\n\n");
        for u in unreadable {
            md.push_str(&format!("- {u}\n"));
        }
        md.push('\n');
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
    for (si, (sname, scfg)) in def.scenarios.iter().enumerate() {
        let in_sc = in_scenario(&groups, si);
        if let Some((_, first)) = in_sc.first() {
            let protocol = first[0].spec.eval;
            let planners = planners::load_planners_for(dir, sname, scfg, protocol)?;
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
    check_one_budget(&runs)?;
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
    folder::write_atomic(&p, &md)?;
    println!("{md}");
    println!("figures in {}", fig.display());
    Ok(())
}

/// Copies every finished run under `from` to `to` as committed results: per run
/// `run.json`, `variant.toml`, `scenario.toml`, `done.json`, `trajectory.csv`,
/// `eval.csv` and `teacher.json` (where the run has them) and the log compressed as
/// `episodes.csv.gz`; then draws the figures and the summary
/// there. Unfinished runs are left out. Returns the number of runs exported.
pub fn export(def: &StudyDef, from: &Path, to: &Path) -> Result<usize, StudyError> {
    let runs = load_runs(from)?;
    folder::refuse_symlink(to)?;
    std::fs::create_dir_all(to).map_err(|e| error::file_err(to, e))?;
    // Copying a folder onto itself (directly or through a link) would truncate every
    // file it copies: refuse before touching anything. Folders are compared by
    // device and inode, not by path.
    if airis_validate::same_file(from, to) {
        return Err(crate::error::invalid(
            "--export",
            format!("`{}`", to.display()),
            format!("a folder other than the study folder `{}` itself", from.display()),
        ));
    }
    check_export_target(&runs, to)?;
    for r in &runs {
        let name = r.dir.file_name().map(PathBuf::from).unwrap_or_default();
        let dst = to.join(&name);
        folder::refuse_symlink(&dst)?;
        std::fs::create_dir_all(&dst).map_err(|e| error::file_err(&dst, e))?;
        for f in
            ["run.json", "variant.toml", "scenario.toml", "done.json", "trajectory.csv", "eval.csv", "teacher.json"]
        {
            let (a, b) = (r.dir.join(f), dst.join(f));
            if matches!(f, "eval.csv" | "teacher.json") && !a.exists() {
                continue;
            }
            copy_file(&a, &b)?;
        }
        let log_path = crate::results::episodes_path(&r.dir);
        let csv = log::read_text(&log_path).map_err(|e| error::file_err(&log_path, e))?;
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

/// Checks, before an export writes anything, that the runs already in `to` can sit
/// beside `runs`: a run folder there of the same name must hold the same run (its
/// identity, [`folder::check_identity`]), and every finished run there must share
/// the exported runs' budget and protocol ([`check_one_budget`]), so that an export
/// never mixes into an earlier export of another budget.
fn check_export_target(runs: &[LoadedRun], to: &Path) -> Result<(), StudyError> {
    let mut bad = Vec::new();
    for r in runs {
        let dst = to.join(r.dir.file_name().unwrap_or_default());
        match folder::check_identity(&dst, &r.spec) {
            Err(e @ StudyError::Identity { .. }) => bad.push(format!("the export would replace another run: {e}")),
            Err(e) => return Err(e),
            Ok(_) => {}
        }
    }
    if !bad.is_empty() {
        return Err(StudyError::Mismatch { runs: bad });
    }
    let mut all = load_runs(to)?;
    all.retain(|t| !runs.iter().any(|r| r.dir.file_name() == t.dir.file_name()));
    all.extend(runs.iter().cloned());
    check_one_budget(&all)
}

/// Checks that every run of a study folder has one budget (episodes) and one
/// evaluation protocol, so that a summary never averages runs of different budgets;
/// otherwise [`StudyError::Mismatch`] names each run that differs from the most
/// common budget.
pub fn check_one_budget(runs: &[LoadedRun]) -> Result<(), StudyError> {
    let key = |r: &LoadedRun| (r.spec.episodes, r.spec.eval.every, r.spec.eval.episodes);
    let mut counts: BTreeMap<(usize, usize, usize), usize> = BTreeMap::new();
    for r in runs {
        *counts.entry(key(r)).or_default() += 1;
    }
    let Some((&common, _)) = counts.iter().max_by_key(|(k, n)| (**n, std::cmp::Reverse(**k))) else { return Ok(()) };
    let describe = |(e, every, n): (usize, usize, usize)| format!("{e} episodes, evaluated every {every} on {n}");
    let bad: Vec<String> = runs
        .iter()
        .filter(|r| key(r) != common)
        .map(|r| {
            format!("{}: {}, where the study's other runs have {}", r.dir.display(), describe(key(r)), describe(common))
        })
        .collect();
    if bad.is_empty() { Ok(()) } else { Err(StudyError::Mismatch { runs: bad }) }
}

/// Copies `a` to `b` atomically (a new file renamed into place, so a hard link at `b`
/// is replaced, never truncated), refusing a link at `b`. When `b` is `a` itself
/// (the same inode: a hard link, or the same path), there is nothing to copy.
fn copy_file(a: &Path, b: &Path) -> Result<(), StudyError> {
    folder::refuse_symlink(b)?;
    if airis_validate::same_file(a, b) {
        return Ok(());
    }
    let bytes = std::fs::read(a).map_err(|e| error::file_err(a, e))?;
    airis_validate::write_file_atomic(b, &bytes).map_err(|e| error::file_err(b, e))
}

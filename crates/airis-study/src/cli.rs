//! The command line every study example shares: its flags ([`StudyArgs`]), the
//! shard parser, and [`run_cli`], which trains a study's missing runs and then
//! reports on every finished one.

use crate::error::StudyError;
use crate::report::{export, report};
use crate::runner::{RunOptions, run_study};
use crate::spec::RunSpec;
use crate::study::{FULL_EPISODES, StudyDef};
use crate::{eval, planners, spec};
use airis_rl::AlgoConfig;
use clap::Parser;
use std::path::PathBuf;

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
    /// Seeds for the off-policy variants (DDPG, TD3, SAC, TQC), whose runs cost about
    /// ten times a PPO run's: the first N of `--seeds` (default: all of them).
    #[arg(long, value_name = "N")]
    pub offpolicy_seeds: Option<u64>,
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
    /// Print no progress. Without it, progress shows on standard error: bars (elapsed,
    /// ETA, the latest return) on a terminal, else one line every `--progress-every`
    /// seconds.
    #[arg(long)]
    pub quiet: bool,
    /// Seconds between progress lines when standard error is not a terminal (a log
    /// file, a Slurm job).
    #[arg(long, value_name = "S", default_value_t = crate::progress::DEFAULT_EVERY_S)]
    pub progress_every: u64,
    /// Checkpoint PPO-family runs every N updates (0: never), so that an interrupted
    /// study resumes mid-run.
    #[arg(long, default_value_t = 25)]
    pub checkpoint_every: usize,
    /// After the study, export its finished runs to `DIR/<study>` as committed
    /// results (compressed logs, configs, figures and summary; the `export` module).
    #[arg(long, value_name = "DIR")]
    pub export: Option<PathBuf>,
    /// Retrain every run of this shard from scratch, replacing what its folder holds
    /// (without it, a folder that holds another run, e.g. another budget, is an error).
    #[arg(long)]
    pub fresh: bool,
    /// Evaluate each run on the held-out episodes every N training episodes (0: at the
    /// end only; the `eval` module).
    #[arg(long, default_value_t = 300)]
    pub eval_every: usize,
    /// Held-out episodes per evaluation, and the planners' episodes.
    #[arg(long, default_value_t = 20)]
    pub eval_episodes: usize,
    /// Print the study's manifest and exit: one line per run (`run`, its index for
    /// `--run`, its folder, variant, scenario, seed and episodes) and one per
    /// scenario's planners (`planners`, its index for `--planners`, the scenario),
    /// tab-separated. A scheduler submits one task per line (scripts/slurm/submit.sh).
    #[arg(long)]
    pub manifest: bool,
    /// Train only the run of this manifest index (one array task), and neither fly
    /// the planners nor report.
    #[arg(long, value_name = "INDEX", conflicts_with_all = ["shard", "planners", "manifest"])]
    pub run: Option<usize>,
    /// Fly only the planners of the scenario of this manifest index, and neither train
    /// nor report.
    #[arg(long, value_name = "INDEX", conflicts_with_all = ["shard", "manifest"])]
    pub planners: Option<usize>,
    /// With `--plot-only`: report only a complete study, every planned run finished
    /// and every scenario's planners flown; otherwise an error names what is missing
    /// (the merge job of a scheduled study).
    #[arg(long, requires = "plot_only")]
    pub complete: bool,
}

/// The study's manifest for `args` ([`StudyArgs::manifest`]): one tab-separated line
/// per run and per scenario's planners.
pub fn manifest(def: &StudyDef, args: &StudyArgs) -> Result<String, StudyError> {
    let runs = planned_runs(def, args)?;
    let mut out = String::new();
    for (i, r) in runs.iter().enumerate() {
        out.push_str(&format!(
            "run\t{i}\t{}\t{}\t{}\t{}\t{}\n",
            r.dir_name(),
            r.variant.name,
            r.scenario_name,
            r.seed,
            r.episodes
        ));
    }
    for (k, (name, _)) in def.scenarios.iter().enumerate() {
        out.push_str(&format!("planners\t{k}\t{name}\n"));
    }
    Ok(out)
}

/// Checks that every run of `runs` has finished in `dir` (its identity matching) and
/// that every scenario of `def` has its planners' files; otherwise
/// [`StudyError::Mismatch`] names each missing piece.
fn check_complete(def: &StudyDef, runs: &[RunSpec], dir: &std::path::Path) -> Result<(), StudyError> {
    let mut missing = Vec::new();
    for r in runs {
        let d = dir.join(r.dir_name());
        let ok = crate::folder::check_identity(&d, r)? && d.join("done.json").is_file();
        if !ok {
            missing.push(format!("{}: not finished", d.display()));
        }
    }
    for (name, _) in &def.scenarios {
        if planners::load_planners(dir, name)?.is_empty() {
            missing.push(format!("{}: the planners of `{name}` have not flown", dir.display()));
        }
    }
    if missing.is_empty() { Ok(()) } else { Err(StudyError::Mismatch { runs: missing }) }
}

/// The most worker threads `--jobs` may ask for.
pub const MAX_JOBS: usize = 1024;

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

/// The episodes per run that `args` ask for, or an error naming the argument that is
/// out of range for `def`.
fn check_args(def: &StudyDef, args: &StudyArgs) -> Result<usize, StudyError> {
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
    if let Some(n) = args.offpolicy_seeds
        && (n == 0 || n > args.seeds)
    {
        return Err(crate::error::invalid("--offpolicy-seeds", n, format!("in 1..={} (at most --seeds)", args.seeds)));
    }
    if args.jobs == 0 || args.jobs > MAX_JOBS {
        return Err(crate::error::invalid("--jobs", args.jobs, format!("1 to {MAX_JOBS}")));
    }
    Ok(episodes)
}

/// The runs that `args` ask of `def`, every one with the evaluation protocol of
/// `args`: the grid of [`StudyDef::runs`], less the off-policy runs (every learner
/// but PPO's family) past the first `--offpolicy-seeds` seeds. An error names the
/// argument that is out of range.
pub fn planned_runs(def: &StudyDef, args: &StudyArgs) -> Result<Vec<RunSpec>, StudyError> {
    let episodes = check_args(def, args)?;
    let protocol = protocol(args);
    protocol.validate()?;
    let mut runs = def.runs(args.seeds, episodes);
    if let Some(n) = args.offpolicy_seeds {
        let last = def.first_seed + (n - 1);
        runs.retain(|r| matches!(r.variant.learner, AlgoConfig::Ppo(_)) || r.seed <= last);
    }
    for r in &mut runs {
        r.eval = protocol;
    }
    Ok(runs)
}

/// Sets the process's progress mode from `--quiet` and `--progress-every`.
pub fn set_progress(quiet: bool, every_s: u64) -> Result<(), StudyError> {
    use crate::progress::{Mode, auto, set_mode};
    if every_s == 0 {
        return Err(crate::error::invalid("--progress-every", 0, "at least 1 second"));
    }
    set_mode(if quiet { Mode::Quiet } else { auto(std::time::Duration::from_secs(every_s)) });
    Ok(())
}

/// The evaluation protocol that `args` ask for (`--eval-every`, `--eval-episodes`).
fn protocol(args: &StudyArgs) -> eval::EvalProtocol {
    eval::EvalProtocol { every: args.eval_every, episodes: args.eval_episodes }
}

/// Runs a study from the command line: trains the missing runs of this shard, then
/// draws the figures and the summary from every finished run in the study folder.
/// Returns the study folder.
pub fn run_cli(def: &StudyDef, args: &StudyArgs) -> Result<PathBuf, StudyError> {
    set_progress(args.quiet, args.progress_every)?;
    let runs = planned_runs(def, args)?;
    let episodes = runs.first().map_or(0, |r| r.episodes);
    let dir = args.out.join(&def.name);
    let protocol = protocol(args);
    if args.manifest {
        print!("{}", manifest(def, args)?);
        return Ok(dir);
    }
    if let Some(k) = args.planners {
        let (name, sc) = def.scenarios.get(k).ok_or_else(|| {
            crate::error::invalid("--planners", k, format!("a scenario index in 0..{}", def.scenarios.len()))
        })?;
        let s = planners::run_planners(&dir, name, sc, protocol, args.jobs)?;
        println!("{}: planners on {name}'s held-out episodes in {s:.1} s", def.name);
        return Ok(dir);
    }
    // One run of the manifest is shard `index / runs`: the same checks of the other
    // folders, and only that run trained.
    let shard = match args.run {
        Some(i) if i < runs.len() => (i, runs.len()),
        Some(i) => return Err(crate::error::invalid("--run", i, format!("a run index in 0..{}", runs.len()))),
        None => parse_shard(&args.shard)?,
    };
    if args.complete {
        check_complete(def, &runs, &dir)?;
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
        if args.run.is_some() {
            return Ok(dir);
        }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::spec::Variant;

    fn study() -> StudyDef {
        let v = |algo: &str| {
            Variant::from_toml_str(&format!(
                "name = \"{algo}\"\nphase_mode = \"control\"\n[learner]\nalgo = \"{algo}\"\n"
            ))
            .unwrap()
        };
        StudyDef::single_user("t", vec![v("ppo"), v("sac"), v("td3")], 10)
    }

    fn seeds_of(runs: &[RunSpec], name: &str) -> Vec<u64> {
        runs.iter().filter(|r| r.variant.name == name).map(|r| r.seed).collect()
    }

    #[test]
    fn offpolicy_seeds_keeps_every_ppo_seed_and_the_first_off_policy_ones() {
        let args = StudyArgs::parse_from(["study", "--seeds", "4", "--offpolicy-seeds", "2"]);
        let runs = planned_runs(&study(), &args).unwrap();
        assert_eq!(seeds_of(&runs, "ppo"), [1, 2, 3, 4]);
        assert_eq!(seeds_of(&runs, "sac"), [1, 2]);
        assert_eq!(seeds_of(&runs, "td3"), [1, 2]);
        let all = planned_runs(&study(), &StudyArgs::parse_from(["study", "--seeds", "4"])).unwrap();
        assert_eq!(seeds_of(&all, "sac"), [1, 2, 3, 4]);
    }

    #[test]
    fn offpolicy_seeds_outside_one_to_seeds_is_an_error_naming_the_flag() {
        for n in ["0", "5"] {
            let args = StudyArgs::parse_from(["study", "--seeds", "4", "--offpolicy-seeds", n]);
            let e = planned_runs(&study(), &args).unwrap_err().to_string();
            assert!(e.contains("--offpolicy-seeds") && e.contains("1..=4"), "{e}");
        }
    }
}

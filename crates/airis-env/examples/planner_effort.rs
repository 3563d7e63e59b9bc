//! The reference planners' return against their search effort, on the held-out
//! evaluation episodes of a scenario (the same `child_seed(HELD_OUT_ROOT, HeldOut, k)`
//! seeds every study evaluates on).
//!
//! ```sh
//! cargo run --release -p airis-env --example planner_effort -- --episodes 5
//! cargo run --release -p airis-env --example planner_effort -- --scenario configs/scenarios/open_city.toml
//! ```
//!
//! For each effort it prints the mean return, speed, energy per slot and blocked
//! fraction over the episodes, the model evaluations and the seconds per episode.

use airis_env::seeding::{HELD_OUT_ROOT, SeedPurpose, child_seed};
use airis_env::uav_irs::metrics::{EpisodeMetrics, EvalEpisode};
use airis_env::uav_irs::planner::{Foresight, Planner, SearchConfig};
use airis_env::{EnvError, UavIrsConfig, UavIrsEnv};
use clap::Parser;
use std::path::PathBuf;

#[derive(Parser)]
struct Args {
    /// Scenario TOML (default: the paper's single-user scenario).
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Held-out episodes per effort (the first N of the protocol's set).
    #[arg(long, default_value_t = 5)]
    episodes: u64,
    /// Efforts to try, `foresight:beam:headings:horizon`, comma separated
    /// (default: a ladder of each planner).
    #[arg(long)]
    efforts: Option<String>,
}

fn parse(s: &str) -> Result<Planner, EnvError> {
    let bad =
        || EnvError::Config { field: "--efforts".into(), reason: format!("`{s}`: want kind:beam:headings:horizon") };
    let f: Vec<&str> = s.split(':').collect();
    let num = |i: usize| f.get(i).and_then(|v| v.parse::<usize>().ok()).ok_or_else(bad);
    let foresight = match f[0] {
        "clairvoyant" => Foresight::Clairvoyant,
        "causal" => Foresight::Causal,
        _ => return Err(bad()),
    };
    let search = SearchConfig { beam: num(1)?, headings: num(2)?, horizon: num(3)?, ..SearchConfig::default() };
    Planner::new(foresight, search)
}

fn main() -> Result<(), EnvError> {
    let args = Args::parse();
    let cfg = match &args.scenario {
        Some(p) => UavIrsConfig::from_file(p)?,
        None => UavIrsConfig::single_user(),
    };
    let default = "clairvoyant:1:8:1,clairvoyant:4:8:3,clairvoyant:8:8:5,clairvoyant:16:8:5,clairvoyant:16:12:10,clairvoyant:32:12:10,clairvoyant:32:12:20,clairvoyant:64:16:20,causal:1:8:1,causal:4:8:3,causal:8:8:5,causal:16:8:5,causal:16:12:10,causal:32:12:10,causal:32:12:20,causal:64:16:20";
    let efforts: Vec<Planner> =
        args.efforts.as_deref().unwrap_or(default).split(',').map(parse).collect::<Result<_, _>>()?;
    let mut env = UavIrsEnv::new(cfg)?;
    println!(
        "| planner | beam | headings | horizon | return | speed (m/s) | energy (J/slot) | blocked | model evals/episode | s/episode |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|");
    for p in efforts {
        let t0 = std::time::Instant::now();
        let (mut sum, mut evals) = (EvalEpisode::default(), 0);
        for k in 0..args.episodes {
            let mut m = EpisodeMetrics::default();
            let ep = p.fly(&mut env, child_seed(HELD_OUT_ROOT, SeedPurpose::HeldOut, k), |r, i| m.observe(r, i))?;
            let e = m.summary();
            sum.ret += e.ret;
            sum.speed_m_s += e.speed_m_s;
            sum.energy_j += e.energy_j;
            sum.blocked += e.blocked;
            evals += ep.evals;
        }
        let n = args.episodes.max(1) as f64;
        let s = p.search();
        let h = s.horizon;
        println!(
            "| {} | {} | {} | {h} | {:.2} | {:.2} | {:.1} | {:.3} | {:.2e} | {:.2} |",
            p.foresight().name(),
            s.beam,
            s.headings,
            sum.ret / n,
            sum.speed_m_s / n,
            sum.energy_j / n,
            sum.blocked / n,
            evals as f64 / n,
            t0.elapsed().as_secs_f64() / n
        );
    }
    Ok(())
}

//! The reference planners' return against their search effort, on the held-out
//! evaluation episodes of a scenario (the same `child_seed(HELD_OUT_ROOT, HeldOut, k)`
//! seeds every study evaluates on).
//!
//! ```sh
//! cargo run --release -p airis-env --example planner_effort -- --episodes 20
//! cargo run --release -p airis-env --example planner_effort -- --users 5 --efforts causal:lattice:10:5:2:2:4:0
//! cargo run --release -p airis-env --example planner_effort -- --scenario configs/scenarios/open_city.toml
//! ```
//!
//! An effort is `foresight:lattice:cell_m:levels:refine:window:touch_up:horizon` or
//! `foresight:beam:beam:headings:horizon`. For each it prints the mean return, speed,
//! energy per slot, altitude, blocked fraction, users served per slot, the plans and
//! rate terms per episode, and the CPU seconds per episode (one thread).

use airis_env::seeding::{HELD_OUT_ROOT, SeedPurpose, child_seed};
use airis_env::uav_irs::metrics::{EpisodeMetrics, EvalEpisode};
use airis_env::uav_irs::planner::{Foresight, LatticeConfig, Method, Planner, SearchConfig};
use airis_env::{EnvError, UavIrsConfig, UavIrsEnv};
use clap::Parser;
use std::path::PathBuf;

#[derive(Parser)]
struct Args {
    /// Scenario TOML (default: the paper's scenario with `--users` users).
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// Users of the default scenario (1 to 8).
    #[arg(long, default_value_t = 1)]
    users: usize,
    /// Held-out episodes per effort (the first N of the protocol's set).
    #[arg(long, default_value_t = 5)]
    episodes: u64,
    /// Efforts to try, comma separated (module docs; default: a ladder of each).
    #[arg(long)]
    efforts: Option<String>,
    /// Print each episode's return too.
    #[arg(long)]
    per_episode: bool,
}

fn parse(s: &str) -> Result<Planner, EnvError> {
    let bad = || EnvError::Config {
        field: "--efforts".into(),
        reason: format!(
            "`{s}`: want foresight:lattice:cell_m:levels:refine:window:touch_up:horizon or foresight:beam:beam:headings:horizon"
        ),
    };
    let f: Vec<&str> = s.split(':').collect();
    let num = |i: usize| f.get(i).and_then(|v| v.parse::<usize>().ok()).ok_or_else(bad);
    let foresight = match f[0] {
        "clairvoyant" => Foresight::Clairvoyant,
        "causal" => Foresight::Causal,
        _ => return Err(bad()),
    };
    let method = match f.get(1).copied() {
        Some("lattice") if f.len() == 8 => Method::Lattice(LatticeConfig {
            cell_m: f[2].parse().map_err(|_| bad())?,
            levels: num(3)?,
            refine: num(4)?,
            window: num(5)?,
            touch_up: num(6)?,
            horizon: num(7)?,
        }),
        Some("beam") if f.len() == 5 => {
            Method::Beam(SearchConfig { beam: num(2)?, headings: num(3)?, horizon: num(4)?, ..SearchConfig::default() })
        }
        _ => return Err(bad()),
    };
    Planner::with_method(foresight, method)
}

fn effort_text(p: &Planner) -> String {
    match p.method() {
        Method::Lattice(l) => format!(
            "lattice {} m x {} levels, refine {} (window {}), touch-up {}, horizon {}",
            l.cell_m,
            l.levels,
            l.refine,
            l.window,
            l.touch_up,
            if l.horizon == 0 { "rest".to_string() } else { l.horizon.to_string() }
        ),
        Method::Beam(b) => format!("beam {} x {} headings, horizon {}", b.beam, b.headings, b.horizon),
    }
}

fn main() -> Result<(), EnvError> {
    let args = Args::parse();
    let cfg = match &args.scenario {
        Some(p) => UavIrsConfig::from_file(p)?,
        None => UavIrsConfig::multi_user(args.users)?,
    };
    let default = "clairvoyant:beam:16:12:10,clairvoyant:lattice:20:3:0:2:0:0,clairvoyant:lattice:10:5:0:2:0:0,clairvoyant:lattice:10:5:1:2:0:0,clairvoyant:lattice:10:5:2:2:0:0,clairvoyant:lattice:10:5:2:2:4:0,clairvoyant:lattice:10:5:3:2:4:0,causal:beam:16:12:10,causal:lattice:10:5:2:2:4:10,causal:lattice:10:5:2:2:4:20,causal:lattice:10:5:2:2:4:40,causal:lattice:10:5:2:2:4:80,causal:lattice:10:5:2:2:4:0";
    let efforts: Vec<Planner> =
        args.efforts.as_deref().unwrap_or(default).split(',').map(parse).collect::<Result<_, _>>()?;
    let mut env = UavIrsEnv::new(cfg)?;
    println!(
        "| planner | effort | return | speed (m/s) | energy (J/slot) | altitude (m) | blocked | users served/slot | plans/episode | rate terms/episode | CPU s/episode |"
    );
    println!("|---|---|---|---|---|---|---|---|---|---|---|");
    for p in efforts {
        let (mut sum, mut evals, mut plans, mut secs) = (EvalEpisode::default(), 0, 0, 0.0);
        let (mut alt, mut served, mut slots) = (0.0, 0.0, 0usize);
        let mut rets = Vec::new();
        for k in 0..args.episodes {
            let mut m = EpisodeMetrics::default();
            let t0 = std::time::Instant::now();
            let ep = p.fly(&mut env, child_seed(HELD_OUT_ROOT, SeedPurpose::HeldOut, k), |r, i| {
                m.observe(r, i);
                if r.is_some() {
                    alt += i.uav_m[2];
                    served += i.rates_mbps.iter().filter(|r| **r > 0.0).count() as f64;
                    slots += 1;
                }
            })?;
            secs += t0.elapsed().as_secs_f64();
            let e = m.summary();
            rets.push(e.ret);
            sum.ret += e.ret;
            sum.speed_m_s += e.speed_m_s;
            sum.energy_j += e.energy_j;
            sum.blocked += e.blocked;
            evals += ep.evals;
            plans += ep.plans;
        }
        let n = args.episodes.max(1) as f64;
        let s = slots.max(1) as f64;
        println!(
            "| {} | {} | {:.2} | {:.2} | {:.1} | {:.1} | {:.3} | {:.2} | {:.1} | {:.2e} | {:.2} |",
            p.name(),
            effort_text(&p),
            sum.ret / n,
            sum.speed_m_s / n,
            sum.energy_j / n,
            alt / s,
            sum.blocked / n,
            served / s,
            plans as f64 / n,
            evals as f64 / n,
            secs / n
        );
        if args.per_episode {
            let text: Vec<String> = rets.iter().map(|r| format!("{r:.2}")).collect();
            println!("|  | per episode: {} | | | | | | | | | |", text.join(" "));
        }
    }
    Ok(())
}

//! The open-city diagnostic (docs/reproduction.md, "Exploration and energy"): PPO
//! with phase control in a city without buildings, where both hops always have line
//! of sight. Hovering near the user beats any fast flight, so an agent that cannot
//! learn to fly slowly here has a broken action model, not a hard search problem.
//!
//! For each seed it prints the initial policy (the episodes of the first rollout,
//! before any update) and the trained one (the last 100 episodes): energy per slot,
//! speed, violations per episode, the fraction of clipped action samples and of
//! full-length moves, the rate, and the final policy std.
//!
//! `cargo run --release --example open_city` (1000 episodes, 3 seeds, `ppo_pc`);
//! `-- --log-std-init 0` reproduces the old default, `--squash tanh` the squashed
//! Gaussian, `--variant FILE` any PPO-family variant.

use airis::env::{UavIrsConfig, UavIrsEnv};
use airis::rl::ppo::policy::Squash;
use airis::rl::{EpisodeLog, NoCallback, Trainer};
use airis::study::Variant;
use clap::Parser;
use std::path::PathBuf;

#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// The open-city scenario, as shipped in `configs/scenarios/open_city.toml`.
const OPEN_CITY: &str = include_str!("../configs/scenarios/open_city.toml");

/// Trains PPO with phase control in the open city and prints the exploration table.
#[derive(Debug, Parser)]
struct Args {
    /// Training episodes per seed.
    #[arg(long, default_value_t = 1000)]
    episodes: usize,
    /// Seeds 1..=N.
    #[arg(long, default_value_t = 3)]
    seeds: u64,
    /// A PPO-family variant file (default: the shipped `ppo_pc`).
    #[arg(long)]
    variant: Option<PathBuf>,
    /// Override the variant's initial log-std.
    #[arg(long, allow_hyphen_values = true)]
    log_std_init: Option<f64>,
    /// Override the variant's squashing: `clip` or `tanh`.
    #[arg(long)]
    squash: Option<String>,
    /// Energy target per slot, in joules, over the last 100 episodes.
    #[arg(long, default_value_t = 320.0)]
    target_j: f64,
}

/// Means over `eps` of (energy J/slot, speed m/s, violations, clipped, full moves, rate).
fn means(eps: &[EpisodeLog], names: &[String]) -> [f64; 6] {
    let idx = |n: &str| names.iter().position(|x| x == n).unwrap_or(0);
    let (e, v, viol, full, rate) =
        (idx("energy_j"), idx("speed_m_s"), idx("violation"), idx("full_move"), idx("rate_sum_mbps"));
    let n = eps.len().max(1) as f64;
    let m = |f: &dyn Fn(&EpisodeLog) -> f64| eps.iter().map(f).sum::<f64>() / n;
    [
        m(&|x| x.metrics[e]),
        m(&|x| x.metrics[v]),
        m(&|x| x.metrics[viol] * x.length as f64),
        m(&|x| x.clipped_frac),
        m(&|x| x.metrics[full]),
        m(&|x| x.metrics[rate]),
    ]
}

fn main() -> std::process::ExitCode {
    airis::cli::main(run_main)
}

fn run_main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let variant = match &args.variant {
        Some(p) => Variant::from_file(p)?,
        None => airis::variants::get("ppo_pc")?,
    };
    let mut cfg = variant.learner.ppo().cloned().ok_or("--variant: needs a PPO variant (algo = \"ppo\")")?;
    if let Some(l) = args.log_std_init {
        cfg.log_std_init = l;
    }
    if let Some(s) = &args.squash {
        cfg.squash = match s.as_str() {
            "clip" => Squash::Clip,
            "tanh" => Squash::Tanh,
            other => return Err(format!("--squash `{other}`: expected clip or tanh").into()),
        };
    }
    let scenario = UavIrsConfig { phase_mode: variant.phase_mode, ..UavIrsConfig::from_toml_str(OPEN_CITY)? };
    println!(
        "open city, {} (log_std_init {}, squash {:?}), {} episodes\n",
        variant.name, cfg.log_std_init, cfg.squash, args.episodes
    );
    println!(
        "| seed | policy | energy (J/slot) | speed (m/s) | violations/episode | clipped fraction | full-length moves | rate (Mbit/s) | std |"
    );
    println!("|---|---|---|---|---|---|---|---|---|");
    let mut pass = true;
    for seed in 1..=args.seeds {
        let mut c = cfg.clone();
        c.seed = seed;
        let per_rollout = c.n_envs * c.n_steps;
        c.total_steps = (args.episodes * scenario.horizon).div_ceil(per_rollout) * per_rollout;
        let envs = (0..c.n_envs).map(|_| UavIrsEnv::new(scenario.clone())).collect::<Result<Vec<_>, _>>()?;
        let init_std = cfg.log_std_init.exp();
        let mut t = Trainer::new(envs, c)?;
        t.run(&mut NoCallback)?;
        let eps = &t.log.episodes[..args.episodes.min(t.log.episodes.len())];
        let first = per_rollout / scenario.horizon;
        let ls: Vec<f32> = t.learner().net().log_std.clone();
        let std = ls.iter().map(|l| (*l as f64).exp()).sum::<f64>() / ls.len().max(1) as f64;
        let names = &t.log.metric_names;
        let rows = [
            ("initial", &eps[..first.min(eps.len())], init_std),
            ("trained", &eps[eps.len().saturating_sub(100)..], std),
        ];
        for (what, part, sd) in rows {
            let [e, v, viol, clip, full, rate] = means(part, names);
            println!("| {seed} | {what} | {e:.1} | {v:.1} | {viol:.1} | {clip:.2} | {full:.2} | {rate:.2} | {sd:.3} |");
            if what == "trained" {
                pass &= e <= args.target_j;
            }
        }
    }
    println!(
        "\n{}: trained energy {} {:.0} J/slot for every seed",
        if pass { "PASS" } else { "FAIL" },
        if pass { "at most" } else { "not at most" },
        args.target_j
    );
    Ok(())
}

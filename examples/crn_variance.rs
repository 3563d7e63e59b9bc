//! Common random numbers: how much the keyed fading stream (issue 45) narrows a
//! learner-minus-planner comparison on the same episodes.
//!
//! Trains PPO+PC (`configs/ppo_pc.toml`) for `--episodes` on the single-user
//! scenario (seed 1, keyed stream), then flies its deterministic policy and the
//! causal planner (`--planner beam`, the fast one, or `lattice`, the studies'
//! yardstick) on `--held-out` held-out episodes, under each fading stream:
//! - `sequential` (before issue 45): each episode's fading is drawn in order, only in
//!   slots with a link, so the learner and the planner share the start and the users'
//!   paths but not the fading;
//! - `keyed` (now): each slot's fading is keyed by (episode, slot, link), so both
//!   see the same draw in every slot where both have the link.
//!
//! Prints, per stream, the mean and the variance over episodes of the per-episode
//! difference `R_learner - R_planner`, the 95% interval's half-width of its mean
//! (Student's t), the mean returns and the learner's fraction of the planner's
//! return, and the ratio of the variances. The policy's weights are the same
//! in both streams (it observes positions, not fading).
//!
//! `cargo run --release --example crn_variance -- --episodes 1000 --held-out 200`

use airis::env::uav_irs::planner::{Foresight, LatticeConfig, Planner, SearchConfig};
use airis::env::{FadingStream, UavIrsConfig, UavIrsEnv};
use airis::rl::NoCallback;
use airis::rl::learner::policy_episode;
use airis::study::eval::held_out_seed;
use clap::Parser;

#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[derive(Parser)]
struct Args {
    /// Training episodes of PPO+PC.
    #[arg(long, default_value_t = 1000)]
    episodes: usize,
    /// Held-out episodes flown by both.
    #[arg(long, default_value_t = 200)]
    held_out: usize,
    /// The planner: `beam` or `lattice` (both causal, at their default efforts).
    #[arg(long, default_value = "beam")]
    planner: String,
}

fn main() -> std::process::ExitCode {
    airis::cli::main(run_main)
}

fn mean_var(v: &[f64]) -> (f64, f64) {
    let n = v.len() as f64;
    let m = v.iter().sum::<f64>() / n;
    (m, v.iter().map(|x| (x - m) * (x - m)).sum::<f64>() / (n - 1.0).max(1.0))
}

fn run_main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    if args.held_out < 2 || args.episodes == 0 {
        return Err(
            airis::study::StudyError::Parse { reason: "--held-out at least 2, --episodes at least 1".into() }.into()
        );
    }
    let planner = match args.planner.as_str() {
        "beam" => Planner::new(Foresight::Causal, SearchConfig::default())?,
        "lattice" => Planner::lattice(Foresight::Causal, LatticeConfig::default())?,
        other => {
            let reason = format!("--planner `{other}`: must be beam or lattice");
            return Err(airis::study::StudyError::Parse { reason }.into());
        }
    };
    let v = airis::variants::get("ppo_pc")?;
    let scenario = UavIrsConfig { phase_mode: v.phase_mode, ..UavIrsConfig::single_user() };
    let algo = v.learner.for_run(1, args.episodes * scenario.horizon);
    let envs = (0..algo.n_envs()).map(|_| UavIrsEnv::new(scenario.clone())).collect::<Result<Vec<_>, _>>()?;
    let t0 = std::time::Instant::now();
    let mut learner = algo.build(envs)?;
    while learner.iterations() < learner.total_iterations() {
        learner.iterate(&mut NoCallback)?;
    }
    println!("PPO+PC trained for {} episodes in {:.1} s", args.episodes, t0.elapsed().as_secs_f64());
    let mut ratio = Vec::new();
    for stream in [FadingStream::Sequential, FadingStream::Keyed] {
        let cfg = UavIrsConfig { fading_stream: stream, ..scenario.clone() };
        let mut env = UavIrsEnv::new(cfg)?;
        let mut policy = learner.policy()?;
        let (mut diffs, mut sums) = (Vec::with_capacity(args.held_out), (0.0, 0.0));
        for k in 0..args.held_out {
            let seed = held_out_seed(k);
            let l = policy_episode(policy.as_mut(), &mut env, Some(seed), |_, _| Ok::<(), airis::env::EnvError>(()))?;
            let p = planner.fly(&mut env, seed, |_, _| {})?;
            diffs.push(l.ret - p.ret);
            (sums.0, sums.1) = (sums.0 + l.ret, sums.1 + p.ret);
        }
        let (m, var) = mean_var(&diffs);
        let half = airis::study::summary::mean_ci95(&diffs).1;
        println!(
            "{stream:?}: learner - planner over {} episodes: mean {m:+.4}, variance {var:.6}, 95% half-width {half:.4}",
            args.held_out
        );
        let n = args.held_out as f64;
        println!(
            "  learner return {:.4}, planner return {:.4}: fraction of the planner's {:.4}",
            sums.0 / n,
            sums.1 / n,
            sums.0 / sums.1
        );
        ratio.push(var);
    }
    println!("variance keyed / sequential: {:.4}", ratio[1] / ratio[0]);
    Ok(())
}

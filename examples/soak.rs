//! Soak run (not in CI): 1M UavIrsEnv steps with random actions, then a long PPO run
//! on the UAV-IRS env. Prints the resident and peak memory as the runs go (to show
//! that memory does not grow with the run's length) and the count of non-finite
//! values seen, which must be 0.
//!
//! Run: `cargo run --release --example soak -- [ENV_STEPS] [PPO_EPISODES]`

use airis::env::{Env, StepInfo, UavIrsConfig, UavIrsEnv};
use airis::rl::{Callback, Control, EpisodeLog, Trainer};
use clap::Parser;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// `(VmRSS, VmHWM)` in MiB, from /proc/self/status (0 where unavailable).
fn memory_mib() -> (f64, f64) {
    let s = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    let get = |k: &str| {
        s.lines()
            .find(|l| l.starts_with(k))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|v| v.parse::<f64>().ok())
            .unwrap_or(0.0)
            / 1024.0
    };
    (get("VmRSS:"), get("VmHWM:"))
}

struct Watch {
    bad: usize,
    episodes: usize,
}

impl Callback for Watch {
    fn on_episode(&mut self, ep: &EpisodeLog, _: &[String]) -> Control {
        self.bad += (!ep.ret.is_finite()) as usize + ep.metrics.iter().filter(|m| !m.is_finite()).count();
        self.episodes += 1;
        if self.episodes.is_power_of_two() {
            let (rss, hwm) = memory_mib();
            println!("  ppo episode {:6}: return {:8.3}  rss {rss:.1} MiB  peak {hwm:.1} MiB", self.episodes, ep.ret);
        }
        Control::Continue
    }
}

/// Soak run: random env steps, then a long PPO run, watching memory and NaN.
#[derive(Debug, Parser)]
struct Args {
    /// UavIrsEnv steps with random actions.
    #[arg(default_value_t = 1_000_000)]
    env_steps: usize,
    /// PPO+PC episodes.
    #[arg(default_value_t = 2000)]
    ppo_episodes: usize,
}

fn main() -> std::process::ExitCode {
    airis::cli::main(run_main)
}

fn run_main() -> Result<(), Box<dyn std::error::Error>> {
    let Args { env_steps: steps, ppo_episodes } = Args::parse();
    let mut env = UavIrsEnv::new(UavIrsConfig::multi_user(3)?)?;
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mut action = vec![0.0; env.action_space().dim()];
    let space = env.action_space().clone();
    let (_, info) = env.reset(Some(0));
    let mut scalars = vec![0.0; info.scalar_names().len()];
    let mut bad = 0usize;
    let t0 = std::time::Instant::now();
    println!("env soak: {steps} UavIrsEnv steps (3 users, M = 100), random actions");
    for i in 1..=steps {
        space.sample_into(&mut rng, &mut action);
        let s = env.step(&action)?;
        s.info.scalars(&mut scalars);
        bad += (!s.reward.is_finite()) as usize
            + s.obs.iter().filter(|v| !v.is_finite()).count()
            + scalars.iter().filter(|v| !v.is_finite()).count();
        if s.truncated {
            env.reset(None);
        }
        if i % (steps / 5).max(1) == 0 {
            let (rss, hwm) = memory_mib();
            println!("  step {i:8}: rss {rss:.1} MiB  peak {hwm:.1} MiB  non-finite {bad}");
        }
    }
    println!(
        "env soak: {:.2} s, {:.0} steps/s, non-finite values: {bad}",
        t0.elapsed().as_secs_f64(),
        steps as f64 / t0.elapsed().as_secs_f64()
    );
    let variant = airis::variants::get("ppo_pc")?;
    let scenario = UavIrsConfig { phase_mode: variant.phase_mode, ..UavIrsConfig::single_user() };
    let mut cfg = variant.learner.ppo().cloned().ok_or("ppo_pc is a PPO variant")?;
    cfg.total_steps = ppo_episodes * scenario.horizon;
    println!("ppo soak: {ppo_episodes} episodes of PPO+PC");
    let envs = (0..cfg.n_envs).map(|_| UavIrsEnv::new(scenario.clone())).collect::<Result<Vec<_>, _>>()?;
    let mut t = Trainer::new(envs, cfg)?;
    let mut w = Watch { bad: 0, episodes: 0 };
    let t1 = std::time::Instant::now();
    t.run(&mut w)?;
    let (rss, hwm) = memory_mib();
    println!(
        "ppo soak: {} episodes in {:.1} s, rss {rss:.1} MiB, peak {hwm:.1} MiB, non-finite values: {}",
        w.episodes,
        t1.elapsed().as_secs_f64(),
        w.bad
    );
    if bad + w.bad > 0 {
        return Err(format!("{} non-finite values", bad + w.bad).into());
    }
    Ok(())
}

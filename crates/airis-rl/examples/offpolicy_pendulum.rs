//! Benchmark: DDPG, TD3 or SAC on Pendulum-v1 with rl-zoo's settings (20k steps,
//! batch 256, one gradient step per env step, 256x256 for SAC and 400x300 for TD3
//! and DDPG), printing env steps per second and the final deterministic evaluation
//! return over 10 episodes.
//!
//! Run: `cargo run --release -p airis-rl --example offpolicy_pendulum -- --algo sac [--steps N] [--seed S] [--device flex|ndarray] [--learning-starts N]`

use airis_env::Pendulum;
use airis_rl::{BackendKind, NoCallback, OffPolicy, OffPolicyAlgo, OffPolicyConfig};
use std::time::Instant;

// mimalloc keeps freed tensor buffers for reuse; glibc's malloc unmaps the large
// ones and page-faults them back in on every step.
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn arg(name: &str) -> Option<String> {
    let args: Vec<String> = std::env::args().collect();
    args.iter().position(|a| a == name).and_then(|i| args.get(i + 1).cloned())
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let algo = match arg("--algo").as_deref().unwrap_or("sac") {
        "sac" => OffPolicyAlgo::Sac,
        "td3" => OffPolicyAlgo::Td3,
        "ddpg" => OffPolicyAlgo::Ddpg,
        other => return Err(format!("--algo {other}: expected sac, td3 or ddpg").into()),
    };
    let mut cfg = OffPolicyConfig::pendulum(algo);
    if let Some(s) = arg("--steps") {
        cfg.total_steps = s.parse().map_err(|e| format!("--steps {s}: {e}"))?;
    }
    if let Some(s) = arg("--seed") {
        cfg.seed = s.parse().map_err(|e| format!("--seed {s}: {e}"))?;
    }
    if let Some(s) = arg("--device") {
        cfg.backend = BackendKind::parse(&s)?;
    }
    // rl-zoo's TD3 and DDPG Pendulum settings warm up for 10k random steps.
    if let Some(s) = arg("--learning-starts") {
        cfg.learning_starts = s.parse().map_err(|e| format!("--learning-starts {s}: {e}"))?;
    }
    let t0 = Instant::now();
    let mut learner = OffPolicy::new(Pendulum::new(), cfg.clone())?;
    learner.run(&mut NoCallback)?;
    let wall = t0.elapsed().as_secs_f64();
    let updates = learner.updates();
    let eval = learner.agent().evaluate(&mut Pendulum::new(), 10, 10_000)?;
    let mean = eval.iter().sum::<f64>() / eval.len() as f64;
    println!(
        "{:?} pendulum: backend {:?} seed {} steps {} (gradient steps {}) wall {:.1} s => {:.0} env steps/s, {:.0} gradient steps/s; eval mean (10 eps, deterministic) {:.1}",
        algo,
        cfg.backend,
        cfg.seed,
        learner.steps(),
        updates,
        wall,
        learner.steps() as f64 / wall,
        updates as f64 / wall,
        mean
    );
    Ok(())
}

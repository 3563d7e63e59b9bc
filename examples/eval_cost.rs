//! The cost of the evaluation protocol and of the reference planners: the seconds of
//! one evaluation pass (a variant's deterministic policy on the 20 held-out episodes;
//! the policy's weights do not change its cost) and of one planner episode at the
//! default effort, median of `--repeats`. Release build, one thread.
//!
//! `cargo run --release --example eval_cost -- --variants eppo,ppo_pc`

use airis::env::{UavIrsConfig, UavIrsEnv};
use airis::study::eval::{EvalProtocol, evaluate_policy, held_out_seed};
use airis::study::planners::reference_planners;
use clap::Parser;

// mimalloc keeps freed tensor buffers for reuse (glibc unmaps and re-faults them).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[derive(Parser)]
struct Args {
    /// Variants (config stems), comma separated.
    #[arg(long, default_value = "eppo,ppo_pc")]
    variants: String,
    /// Repeats; the median is printed.
    #[arg(long, default_value_t = 3)]
    repeats: usize,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() -> std::process::ExitCode {
    airis::cli::main(run_main)
}

fn run_main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let repeats = args.repeats.max(1);
    let episodes = EvalProtocol::default().episodes;
    let scenario = UavIrsConfig::single_user();
    for stem in args.variants.split(',') {
        let v = airis::variants::get(stem)?;
        let cfg = UavIrsConfig { phase_mode: v.phase_mode, ..scenario.clone() };
        let algo = v.learner.for_run(1, 300 * 10);
        let envs = (0..algo.n_envs()).map(|_| UavIrsEnv::new(cfg.clone())).collect::<Result<Vec<_>, _>>()?;
        let learner = algo.build(envs)?;
        let times: Vec<f64> = (0..repeats)
            .map(|_| {
                let t0 = std::time::Instant::now();
                let mut policy = learner.policy()?;
                evaluate_policy(policy.as_mut(), &cfg, episodes, 0).map(|_| t0.elapsed().as_secs_f64())
            })
            .collect::<Result<_, _>>()?;
        println!("{stem}: one evaluation pass ({episodes} episodes x 300 slots): {:.3} s", median(times));
    }
    let mut env = UavIrsEnv::new(scenario)?;
    for p in reference_planners()? {
        let times: Vec<f64> = (0..repeats)
            .map(|k| {
                let t0 = std::time::Instant::now();
                p.fly(&mut env, held_out_seed(k), |_, _| {}).map(|_| t0.elapsed().as_secs_f64())
            })
            .collect::<Result<_, _>>()?;
        println!("planner {}: one episode at the default effort: {:.2} s", p.foresight().name(), median(times));
    }
    Ok(())
}

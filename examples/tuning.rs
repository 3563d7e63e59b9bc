//! The baseline tuning grid (docs/reproduction.md, "Tuning"): every algorithm gets
//! the same budget, 3 settings x 2 seeds x 500 episodes on the single-user scenario,
//! on seeds 101 and 102, which no study uses. The settings vary what the issue of
//! each algorithm is: the PPO family's initial std (on PPO with learned phases, the
//! family's member with the off-policy baselines' action space), SAC's initial alpha
//! and target entropy, TD3's and DDPG's exploration noise. Everything else stays as
//! shipped in `configs/`. The table ranks settings by the last-100-episode return.
//!
//! `cargo run --release --example tuning` (resumable; `--plot-only` redraws).

use airis::rl::AlgoConfig;
use airis::study::{StudyArgs, StudyDef, Variant, run_cli};
use clap::Parser;

#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// `base` renamed to `name`, with `edit` applied to its config.
fn setting(base: &str, name: &str, edit: impl Fn(&mut Variant)) -> Result<Variant, airis::study::StudyError> {
    let mut v = airis::variants::get(base)?;
    v.name = name.into();
    edit(&mut v);
    Ok(v)
}

fn main() -> std::process::ExitCode {
    airis::cli::main(run_main)
}

fn run_main() -> Result<(), Box<dyn std::error::Error>> {
    let args = StudyArgs::parse();
    let mut variants = Vec::new();
    for ls in [0.0, -1.0, -2.0] {
        variants.push(setting("ppo", &format!("PPO ls{ls}"), |v| {
            if let Some(p) = v.learner.ppo_mut() {
                p.log_std_init = ls;
            }
        })?);
    }
    for (a, h) in [(1.0, -1.0), (0.01, -1.0), (0.01, -2.0)] {
        variants.push(setting("sac", &format!("SAC a{a} h{h}"), |v| {
            if let AlgoConfig::Sac(o) = &mut v.learner {
                (o.algo.alpha_init, o.algo.target_entropy_per_dim) = (a, h);
            }
        })?);
    }
    for base in ["td3", "ddpg"] {
        for n in [0.05, 0.1, 0.3] {
            variants.push(setting(base, &format!("{} n{n}", base.to_uppercase()), |v| match &mut v.learner {
                AlgoConfig::Td3(o) => o.algo.ddpg.exploration_noise = n,
                AlgoConfig::Ddpg(o) => o.algo.exploration_noise = n,
                _ => {}
            })?);
        }
    }
    let def = StudyDef { first_seed: 101, ..StudyDef::single_user("tuning", variants, 500) };
    run_cli(&def, &args)?;
    Ok(())
}

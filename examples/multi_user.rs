//! The paper's multi-user study (Figs. 7, 8 and 10): with 5 users, EPPO against PPO,
//! SAC, TD3 and DDPG (the return, each user's rate per algorithm, the energy and the
//! penalty curve); with 2 to 4 users, EPPO alone, for the trajectories of Fig. 10.
//!
//! Quick default: `cargo run --release --example multi_user`

use airis::env::UavIrsConfig;
use airis::study::{StudyArgs, StudyDef, run_cli};
use clap::Parser;

// mimalloc keeps freed tensor buffers for reuse (glibc unmaps and re-faults them).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    airis::cli::main(run_main)
}

fn run_main() -> Result<(), Box<dyn std::error::Error>> {
    let args = StudyArgs::parse();
    let scenarios = (2..=5)
        .rev()
        .map(|n| Ok((format!("{n}_users"), UavIrsConfig::multi_user(n)?)))
        .collect::<Result<Vec<_>, airis::env::EnvError>>()?;
    let variants = airis::variants::many(&["eppo", "ppo", "sac", "td3", "ddpg"])?;
    // EPPO alone with 2 to 4 users; all five algorithms with 5.
    let eppo = vec![variants[0].name.clone()];
    let only = (2..=4).map(|n| (format!("{n}_users"), eppo.clone())).collect();
    let def = StudyDef { name: "multi_user".into(), variants, scenarios, quick_episodes: 100, first_seed: 1, only };
    run_cli(&def, &args)?;
    Ok(())
}

//! The paper's multi-user study: five users (reward, each user's rate and energy,
//! the penalty curve), and trajectories for 2 to 5 users, EPPO against PPO.
//!
//! Quick default: `cargo run --release --example multi_user`

use airis::env::UavIrsConfig;
use airis::study::{StudyArgs, StudyDef, run_cli};
use clap::Parser;

// mimalloc keeps freed tensor buffers for reuse (glibc unmaps and re-faults them).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args = StudyArgs::parse();
    let scenarios = (2..=5)
        .rev()
        .map(|n| Ok((format!("{n}_users"), UavIrsConfig::multi_user(n)?)))
        .collect::<Result<Vec<_>, airis::env::EnvError>>()?;
    let def = StudyDef {
        name: "multi_user".into(),
        variants: airis::variants::many(&["eppo", "ppo"])?,
        scenarios,
        quick_episodes: 100,
    };
    run_cli(&def, &args)?;
    Ok(())
}

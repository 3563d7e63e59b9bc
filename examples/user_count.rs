//! EPPO for 2 to 5 users.
//!
//! Quick default: `cargo run --release --example user_count`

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
        .map(|n| Ok((format!("{n}_users"), UavIrsConfig::multi_user(n)?)))
        .collect::<Result<Vec<_>, airis::env::EnvError>>()?;
    let def = StudyDef {
        name: "user_count".into(),
        variants: airis::variants::many(&["eppo"])?,
        scenarios,
        quick_episodes: 100,
        first_seed: 1,
        only: vec![],
    };
    run_cli(&def, &args)?;
    Ok(())
}

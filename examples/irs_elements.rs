//! EPPO for several IRS sizes M = M_r x M_c in {16, 36, 64, 100, 144}, single user.
//!
//! Quick default: `cargo run --release --example irs_elements`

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
    let scenarios = [4usize, 6, 8, 10, 12]
        .iter()
        .map(|&side| {
            let mut c = UavIrsConfig::single_user();
            c.channel.rows = side;
            c.channel.cols = side;
            (format!("M={}", side * side), c)
        })
        .collect();
    let def = StudyDef {
        name: "irs_elements".into(),
        variants: airis::variants::many(&["eppo"])?,
        scenarios,
        quick_episodes: 100,
        first_seed: 1,
        only: vec![],
    };
    run_cli(&def, &args)?;
    Ok(())
}

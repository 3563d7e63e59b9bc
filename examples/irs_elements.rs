//! EPPO for several IRS sizes M = M_r x M_c in {16, 36, 64, 100, 144}, single user.
//!
//! Quick default: `cargo run --release --example irs_elements`

use airis::study::{StudyArgs, run_cli};
use clap::Parser;

// mimalloc keeps freed tensor buffers for reuse (glibc unmaps and re-faults them).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    airis::cli::main(run_main)
}

fn run_main() -> Result<(), Box<dyn std::error::Error>> {
    let args = StudyArgs::parse();
    run_cli(&airis::studies::irs_elements()?, &args)?;
    Ok(())
}

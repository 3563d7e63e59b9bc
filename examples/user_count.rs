//! EPPO for 2 to 5 users.
//!
//! Quick default: `cargo run --release --example user_count`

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
    run_cli(&airis::studies::user_count()?, &args)?;
    Ok(())
}

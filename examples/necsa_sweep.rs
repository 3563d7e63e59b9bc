//! The NECSA weight sweep (docs/reproduction.md, "NECSA"): the revision weight w
//! against the reward scale, each NECSA variant beside its no-NECSA twin, on the
//! single-user scenario.
//! - Phase control (reward about 0.03 Mbit/J per slot; the official ratio w = 0.3
//!   r gives 0.01): PPO+PC+Mogrifier, then EPPO with w = 0.003, 0.01, 0.03.
//! - Learned phases (reward about 0.002 to 0.01 per slot): PPO, then PPO+NECSA with
//!   w = 0.001, 0.003, 0.01.
//!
//! `cargo run --release --example necsa_sweep -- --episodes 1000 --seeds 3`

use airis::study::{StudyArgs, StudyDef, StudyError, Variant, run_cli};
use clap::Parser;

#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

/// The shipped variant `base` with NECSA weight `w`, named `"{name} w{w}"`.
fn weighted(base: &str, w: f64) -> Result<Variant, StudyError> {
    let mut v = airis::variants::get(base)?;
    v.name = format!("{} w{w}", v.name);
    if let Some(n) = v.learner.ppo_mut().and_then(|p| p.necsa.as_mut()) {
        n.weight = w;
    }
    Ok(v)
}

fn main() -> std::process::ExitCode {
    airis::cli::main(run_main)
}

fn run_main() -> Result<(), Box<dyn std::error::Error>> {
    let args = StudyArgs::parse();
    let mut variants = vec![airis::variants::get("ppo_pc_mogrifier")?];
    for w in [0.003, 0.01, 0.03] {
        variants.push(weighted("eppo", w)?);
    }
    variants.push(airis::variants::get("ppo")?);
    for w in [0.001, 0.003, 0.01] {
        variants.push(weighted("ppo_necsa", w)?);
    }
    let def = StudyDef::single_user("necsa_sweep", variants, 100);
    run_cli(&def, &args)?;
    Ok(())
}

//! The gap to the reference planners: EPPO and PPO with phase control on the
//! single-user scenario, evaluated by the protocol (`airis_study::eval`) on the
//! held-out episodes, beside the clairvoyant and causal planners on the same
//! episodes (`planners/`). The summary's held-out table gives each learner's fraction
//! of each planner's return.
//!
//! Quick default: `cargo run --release --example planner_gap`
//! Paper budget:  `cargo run --release --example planner_gap -- --full --seeds 3`

// mimalloc keeps freed tensor buffers for reuse (glibc unmaps and re-faults them).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    airis::cli::study(airis::studies::planner_gap)
}

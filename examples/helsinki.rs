//! A real district (issue 42): PPO+PC, EPPO and AIRIS-PPO in central Helsinki
//! (OpenStreetMap, data/osm/, (c) OpenStreetMap contributors, ODbL 1.0) with 1 and 5
//! users, beside the clairvoyant and causal reference planners on the held-out
//! episodes; the usual curves and tables, and the district's top-down map.
//! Run it from the repository's root.
//!
//! Quick default: `cargo run --release --example helsinki`
//! The committed budget: `cargo run --release --example helsinki -- --full --seeds 5`

// mimalloc keeps freed tensor buffers for reuse (glibc unmaps and re-faults them).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    airis::cli::study(airis::studies::helsinki)
}

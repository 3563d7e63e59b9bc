//! The IRS as built (issue 44): EPPO, PPO+PC, PPO and AIRIS-DAgger on one user with
//! 1 to 3 phase bits, the practical phase-dependent amplitude and CSI error at three
//! variances, beside the ideal surface and the planners.
//!
//! Quick default: `cargo run --release --example irs_hardware`

// mimalloc keeps freed tensor buffers for reuse (glibc unmaps and re-faults them).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    airis::cli::study(airis::studies::irs_hardware)
}

//! EPPO for several IRS sizes M = M_r x M_c in {16, 36, 64, 100, 144}, single user.
//!
//! Quick default: `cargo run --release --example irs_elements`

// mimalloc keeps freed tensor buffers for reuse (glibc unmaps and re-faults them).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    airis::cli::study(airis::studies::irs_elements)
}

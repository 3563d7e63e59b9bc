//! EPPO for 2 to 5 users.
//!
//! Quick default: `cargo run --release --example user_count`

// mimalloc keeps freed tensor buffers for reuse (glibc unmaps and re-faults them).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    airis::cli::study(airis::studies::user_count)
}

//! The paper's ablation (Fig. 5): every part of EPPO switched on or off, each a
//! config file under `configs/`, on the single-user scenario. The four panels are
//! (a) recurrent actors, (b) NECSA, (c) phase control, (d) everything:
//! PPO, PPO+LSTM, PPO+GRU, PPO+Mogrifier, PPO+NECSA, PPO+PC, PPO+PC+Mogrifier, EPPO.
//!
//! Quick default: `cargo run --release --example ablation`

// mimalloc keeps freed tensor buffers for reuse (glibc unmaps and re-faults them).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    airis::cli::study(airis::studies::ablation)
}

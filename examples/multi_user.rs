//! The paper's multi-user study (Figs. 7, 8 and 10): with 5 users, EPPO against PPO,
//! SAC, TD3 and DDPG (the return, each user's rate per algorithm, the energy and the
//! penalty curve), with airis's own AIRIS-PPO (`configs/airis_ppo.toml`) as an extra
//! row; with 2 to 4 users, EPPO alone, for the trajectories of Fig. 10.
//!
//! Quick default: `cargo run --release --example multi_user`

// mimalloc keeps freed tensor buffers for reuse (glibc unmaps and re-faults them).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    airis::cli::study(airis::studies::multi_user)
}

//! The paper's single-user study (Fig. 4 and Fig. 6): EPPO against PPO, PPO with
//! phase control, PPO with NECSA, DDPG, TD3 and SAC on the single-user scenario, with
//! airis's own AIRIS-PPO (`configs/airis_ppo.toml`) as an extra row; cumulative reward,
//! average rate, energy and penalty curves, 3-D trajectories and a summary table.
//!
//! Quick default: `cargo run --release --example single_user`
//! Paper budget:  `cargo run --release --example single_user -- --full --seeds 10 --offpolicy-seeds 5`

// mimalloc keeps freed tensor buffers for reuse (glibc unmaps and re-faults them).
#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

fn main() -> std::process::ExitCode {
    airis::cli::study(airis::studies::single_user)
}

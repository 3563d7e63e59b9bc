//! One episode of a policy: the episode loop that every evaluation in the workspace
//! runs (the trained agents' `evaluate`, the studies' evaluation trajectory and the
//! random baseline).
//!
//! Implementation details:
//! 1. `reset(seed)` starts the episode; `observe(None, info)` sees the reset state.
//! 2. Each step asks the policy for an action into one preallocated buffer, steps the
//!    env, and calls `observe(Some(reward), info)`.
//! 3. The episode ends at termination or truncation; the return is the undiscounted
//!    sum of rewards.

use crate::env::Env;
use crate::error::EnvError;

/// What one episode gave.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EpisodeOutcome {
    /// Undiscounted return.
    pub ret: f64,
    /// Steps taken.
    pub length: usize,
}

/// Runs one episode of `policy` (observation in, action written into its second
/// argument) on `env`, reset with `seed`. `observe` is called with `None` and the
/// reset info, then with each step's reward and info; its error stops the episode.
///
/// ```
/// use airis_env::{Pendulum, run_episode};
/// let mut env = Pendulum::new();
/// let out = run_episode(&mut env, Some(3), |_obs, a| a[0] = 0.0, |_, _| Ok::<(), airis_env::EnvError>(())).unwrap();
/// assert_eq!(out.length, 200); // Pendulum-v1 truncates at 200 steps
/// assert!(out.ret < 0.0);
/// ```
pub fn run_episode<E, X>(
    env: &mut E,
    seed: Option<u64>,
    mut policy: impl FnMut(&[f64], &mut [f64]),
    mut observe: impl FnMut(Option<f64>, &E::Info) -> Result<(), X>,
) -> Result<EpisodeOutcome, X>
where
    E: Env,
    X: From<EnvError>,
{
    let mut action = vec![0.0; env.action_space().dim()];
    let (obs, info) = env.reset(seed);
    let mut obs = obs.to_vec();
    observe(None, info)?;
    let mut out = EpisodeOutcome { ret: 0.0, length: 0 };
    loop {
        policy(&obs, &mut action);
        let st = env.step(&action)?;
        out.ret += st.reward;
        out.length += 1;
        observe(Some(st.reward), st.info)?;
        if st.done() {
            return Ok(out);
        }
        obs.copy_from_slice(st.obs);
    }
}

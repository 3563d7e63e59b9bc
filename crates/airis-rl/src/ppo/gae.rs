//! Generalised advantage estimation (Schulman et al. 2016).
//!
//! For one env's trajectory of length T with rewards `r_t`, values `V_t`, the value
//! `V_T` after the last step and `done_t` (episode ended at step t):
//!
//! `delta_t = r_t + gamma V_{t+1} (1 - done_t) - V_t`,
//! `A_t = delta_t + gamma lambda (1 - done_t) A_{t+1}`, and the return target
//! `R_t = A_t + V_t`. Truncation is handled by the caller, who adds
//! `gamma V(s_final)` to the reward of a truncated step (as Stable-Baselines3 does).

/// Computes advantages and returns in place for `n_envs` interleaved trajectories
/// stored step-major (`index = t * n_envs + e`).
///
/// ```
/// use airis_rl::ppo::gae::gae;
/// let (mut adv, mut ret) = (vec![0.0; 2], vec![0.0; 2]);
/// // Two steps, one env, no episode end, gamma = 1, lambda = 1: A_t = sum of future r - V_t.
/// gae(&[1.0, 1.0], &[0.0, 0.0], &[false, false], &[0.5], 1, 1.0, 1.0, &mut adv, &mut ret);
/// assert_eq!(adv, vec![2.5, 1.5]);
/// ```
#[allow(clippy::too_many_arguments)]
pub fn gae(
    rewards: &[f32],
    values: &[f32],
    dones: &[bool],
    last_values: &[f32],
    n_envs: usize,
    gamma: f32,
    lambda: f32,
    advantages: &mut [f32],
    returns: &mut [f32],
) {
    let t_len = rewards.len() / n_envs;
    for (e, &last) in last_values.iter().enumerate().take(n_envs) {
        let mut next_adv = 0.0;
        let mut next_value = last;
        for t in (0..t_len).rev() {
            let i = t * n_envs + e;
            let nonterminal = if dones[i] { 0.0 } else { 1.0 };
            let delta = rewards[i] + gamma * next_value * nonterminal - values[i];
            next_adv = delta + gamma * lambda * nonterminal * next_adv;
            advantages[i] = next_adv;
            returns[i] = next_adv + values[i];
            next_value = values[i];
        }
    }
}

//! PPO's rollout storage: `n_steps x n_envs` samples, step-major, on the CPU.

/// A rollout of `n_steps x n_envs` samples, step-major, on the CPU.
#[derive(Debug, Clone, Default)]
pub struct Rollout {
    /// Observation width.
    pub obs_dim: usize,
    /// Action width.
    pub act_dim: usize,
    /// Recurrent hidden width (0 = none).
    pub hidden: usize,
    /// Envs.
    pub n_envs: usize,
    /// Normalised observations `[T * N * O]`.
    pub obs: Vec<f32>,
    /// Unclipped actions `[T * N * A]`.
    pub actions: Vec<f32>,
    /// Log-probabilities at rollout time.
    pub logp: Vec<f32>,
    /// Rewards (scaled, truncation-bootstrapped, NECSA-revised).
    pub rewards: Vec<f32>,
    /// Whether the episode ended at this step.
    pub dones: Vec<bool>,
    /// Whether this step started an episode (its state was zeroed).
    pub starts: Vec<bool>,
    /// Values at rollout time.
    pub values: Vec<f32>,
    /// Recurrent `h` before the step `[T * N * H]`.
    pub h: Vec<f32>,
    /// Recurrent `c` before the step.
    pub c: Vec<f32>,
    /// GAE advantages.
    pub advantages: Vec<f32>,
    /// Return targets.
    pub returns: Vec<f32>,
}

impl Rollout {
    /// Clears for a new rollout, keeping capacity.
    pub fn clear(&mut self) {
        for v in [
            &mut self.obs,
            &mut self.actions,
            &mut self.logp,
            &mut self.rewards,
            &mut self.values,
            &mut self.h,
            &mut self.c,
            &mut self.advantages,
            &mut self.returns,
        ] {
            v.clear();
        }
        self.dones.clear();
        self.starts.clear();
    }

    /// Samples stored.
    pub fn len(&self) -> usize {
        self.logp.len()
    }

    /// Whether empty.
    pub fn is_empty(&self) -> bool {
        self.logp.is_empty()
    }
}

//! The trained PPO-family policy for inference: the native actor-critic plus the
//! frozen observation normaliser, acting by the mean action.

use crate::learner::{Policy, PolicyState};
use crate::ppo::kernels::DenseActorCritic;
use crate::ppo::normalize::ObsNormalizer;
use crate::ppo::policy::Squash;
use airis_env::{BoxSpace, Env, EnvError};

/// A trained policy for inference: the network plus its frozen normaliser.
#[derive(Debug, Clone)]
pub struct Agent {
    /// The network (a copy of the learner's, detached from training).
    pub net: DenseActorCritic,
    /// Frozen observation normaliser.
    pub obs_norm: ObsNormalizer,
    /// The action space actions are mapped into.
    pub action_space: BoxSpace,
    /// How the mean becomes an action (clip or tanh, as in training).
    pub squash: Squash,
    x: Vec<f32>,
}

impl Agent {
    /// Builds an agent from a network, its normaliser and its action squashing.
    pub fn new(net: DenseActorCritic, obs_norm: ObsNormalizer, action_space: BoxSpace, squash: Squash) -> Self {
        Self { net, obs_norm, action_space, squash, x: Vec::new() }
    }

    /// The zero recurrent state, to start an episode with (empty for a feed-forward
    /// actor).
    pub fn initial_state(&self) -> PolicyState {
        PolicyState::zeros(self.net.rnn_hidden())
    }

    /// The deterministic (mean) action for `obs`, clipped or squashed into the action
    /// space (for a categorical head: each entry's most probable bin's value), and the next recurrent state. A state of another width than the
    /// network's (a foreign one) is replaced by the zero state.
    pub fn act(&mut self, obs: &[f64], mut state: PolicyState) -> (Vec<f64>, PolicyState) {
        let hd = self.net.rnn_hidden();
        if state.h.len() != hd || state.c.len() != hd {
            state = PolicyState::zeros(hd);
        }
        self.x.resize(obs.len(), 0.0);
        self.obs_norm.apply(obs, false, &mut self.x);
        self.net.actor_step(&self.x, &state.h, &state.c, 1);
        if let Some(cell) = &self.net.cell {
            state.h.copy_from_slice(&cell.hs()[..hd]);
            state.c.copy_from_slice(&cell.cs()[..hd]);
        }
        let row = self.net.head_out();
        let bins = self.net.bins();
        if bins > 0 {
            // Each entry's most probable bin.
            let s = &self.action_space;
            let act = (0..self.net.act_dim())
                .map(|j| {
                    let k = crate::nn::categorical::mode(&row[j * bins..(j + 1) * bins]);
                    crate::nn::categorical::bin_value(k, bins, s.low[j], s.high[j])
                })
                .collect();
            return (act, state);
        }
        let mut act: Vec<f64> = (0..self.net.act_dim()).map(|j| self.net.mean_log_std(row, j).0 as f64).collect();
        self.squash.apply(&mut act, &self.action_space);
        (act, state)
    }

    /// Runs `episodes` episodes with the deterministic (mean) policy, resetting with
    /// `child_seed(seed, Evaluation, k)`; returns each episode's return (see
    /// [`crate::learner::evaluate`]).
    pub fn evaluate<E: Env>(&mut self, env: &mut E, episodes: usize, seed: u64) -> Result<Vec<f64>, EnvError> {
        crate::learner::evaluate(self, env, episodes, seed)
    }
}

impl Policy for Agent {
    fn initial_state(&self) -> PolicyState {
        Agent::initial_state(self)
    }

    fn act(&mut self, obs: &[f64], state: PolicyState) -> (Vec<f64>, PolicyState) {
        Agent::act(self, obs, state)
    }
}

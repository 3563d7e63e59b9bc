//! The trained PPO-family policy for inference: a graph-free model plus the frozen
//! observation normaliser, acting by the mean action.

use crate::learner::Policy;
use crate::nn::RnnState;
use crate::ppo::normalize::ObsNormalizer;
use crate::ppo::policy::{ActorCritic, Squash};
use crate::tensor::{tensor2, to_vec};
use airis_env::{BoxSpace, Env, EnvError};
use burn::module::Module;
use burn::tensor::Device;

/// A trained policy for inference: graph-free model plus frozen normaliser.
#[derive(Debug, Clone)]
pub struct Agent {
    /// The model on the inference device.
    pub model: ActorCritic,
    /// Frozen observation normaliser.
    pub obs_norm: ObsNormalizer,
    /// The action space actions are mapped into.
    pub action_space: BoxSpace,
    /// How the mean becomes an action (clip or tanh, as in training).
    pub squash: Squash,
    device: Device,
}

impl Agent {
    /// Builds an agent from a model, its normaliser and its action squashing, acting
    /// on `device` (the model is moved there if it lives elsewhere).
    pub fn new(
        model: ActorCritic,
        obs_norm: ObsNormalizer,
        action_space: BoxSpace,
        squash: Squash,
        device: Device,
    ) -> Self {
        let model = model.valid().to_device(&device);
        Self { model, obs_norm, action_space, squash, device }
    }

    /// The zero recurrent state, to start an episode with.
    pub fn initial_state(&self) -> RnnState {
        RnnState::zeros(1, self.model.rnn_hidden().max(1), &self.device)
    }

    /// The deterministic (mean) action for `obs`, clipped or squashed into the action
    /// space, and the next recurrent state.
    pub fn act(&mut self, obs: &[f64], state: RnnState) -> (Vec<f64>, RnnState) {
        let od = obs.len();
        let mut x = vec![0.0f32; od];
        self.obs_norm.apply(obs, false, &mut x);
        let (mean, _, s) = self.model.actor_step(tensor2(x, 1, od, &self.device), state);
        let mut act: Vec<f64> = to_vec(mean).into_iter().map(|m| m as f64).collect();
        self.squash.apply(&mut act, &self.action_space);
        (act, s)
    }

    /// Runs `episodes` episodes with the deterministic (mean) policy, resetting with
    /// `child_seed(seed, Evaluation, k)`; returns each episode's return (see
    /// [`crate::learner::evaluate`]).
    pub fn evaluate<E: Env>(&mut self, env: &mut E, episodes: usize, seed: u64) -> Result<Vec<f64>, EnvError> {
        crate::learner::evaluate(self, env, episodes, seed)
    }
}

impl Policy for Agent {
    fn initial_state(&self) -> RnnState {
        Agent::initial_state(self)
    }

    fn act(&mut self, obs: &[f64], state: RnnState) -> (Vec<f64>, RnnState) {
        Agent::act(self, obs, state)
    }
}

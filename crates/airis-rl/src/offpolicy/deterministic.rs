//! The deterministic actor-critic that DDPG and TD3 share: a tanh actor `mu`, one
//! or two critics, a target copy of each, their Adam states and the exploration
//! noise. The algorithms differ only in their update ([`super::ddpg`], [`super::td3`]).

use super::{AlgoState, Devices, ExplorationNoise, OffPolicyConfig, actor_output};
use crate::nn::{Critics, ReluMlp, params};
use crate::optim::{FusedAdam, polyak};
use burn::module::Module;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Networks, targets, optimisers and noise of DDPG or TD3.
#[derive(Debug)]
pub struct DeterministicActorCritic {
    /// The actor `mu` (its output goes through tanh).
    pub actor: ReluMlp,
    /// The actor's target `mu'`.
    pub actor_target: ReluMlp,
    /// The critics.
    pub critics: Critics,
    /// The critics' targets.
    pub critics_target: Critics,
    /// The actor's Adam.
    pub actor_opt: FusedAdam,
    /// The critics' Adam.
    pub critic_opt: FusedAdam,
    /// The exploration noise.
    pub noise: ExplorationNoise,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct OptimState {
    actor_opt: FusedAdam,
    critic_opt: FusedAdam,
    noise: ExplorationNoise,
}

impl DeterministicActorCritic {
    /// `obs_dim -> hidden -> act_dim` actor and `n_critics` critics, drawn from `init`
    /// in that order.
    pub fn new(
        cfg: &OffPolicyConfig,
        obs_dim: usize,
        act_dim: usize,
        n_critics: usize,
        init: &mut ChaCha8Rng,
        dev: &Devices,
    ) -> Self {
        let mut sizes = vec![obs_dim];
        sizes.extend(&cfg.hidden);
        sizes.push(act_dim);
        let actor = ReluMlp::new(&sizes, 1.0, init, &dev.train);
        let critics = Critics::new(n_critics, obs_dim, act_dim, &cfg.hidden, init, &dev.train);
        Self {
            actor_target: actor.valid(),
            critics_target: critics.valid(),
            actor,
            critics,
            actor_opt: FusedAdam::new(1e-8),
            critic_opt: FusedAdam::new(1e-8),
            noise: ExplorationNoise { ou: vec![0.0; act_dim] },
        }
    }

    /// `clip(tanh(mu(s)) + noise, -1, 1)`.
    pub fn explore(
        &mut self,
        cfg: &OffPolicyConfig,
        obs: &[f64],
        rng: &mut ChaCha8Rng,
        dev: &Devices,
        out: &mut [f64],
    ) {
        let mu = actor_output(&self.actor, obs, &dev.inner);
        self.noise.apply(cfg, &mu, rng, out);
    }

    /// Polyak-averages the actor's target towards the actor.
    pub fn update_actor_target(&mut self, tau: f64) {
        self.actor_target = polyak(std::mem::replace(&mut self.actor_target, self.actor.valid()), &self.actor, tau);
    }

    /// Polyak-averages the critics' targets towards the critics.
    pub fn update_critics_target(&mut self, tau: f64) {
        self.critics_target =
            polyak(std::mem::replace(&mut self.critics_target, self.critics.valid()), &self.critics, tau);
    }

    /// The checkpoint state: actor, actor target, critics and critic targets as flat
    /// tensors; the Adam moments and the noise as JSON.
    pub fn save(&self) -> AlgoState {
        let mut tensors = params::flatten(&self.actor);
        tensors.extend(params::flatten(&self.actor_target));
        tensors.extend(params::flatten(&self.critics));
        tensors.extend(params::flatten(&self.critics_target));
        let state = OptimState {
            actor_opt: self.actor_opt.clone(),
            critic_opt: self.critic_opt.clone(),
            noise: self.noise.clone(),
        };
        AlgoState { tensors, state: serde_json::to_value(state).unwrap_or_default() }
    }

    /// Restores what [`DeterministicActorCritic::save`] wrote.
    pub fn load(&mut self, st: AlgoState) -> Result<(), String> {
        let s: OptimState = serde_json::from_value(st.state).map_err(|e| e.to_string())?;
        let (na, nc) = (params::flatten(&self.actor).len(), params::flatten(&self.critics).len());
        let mut g = params::split(st.tensors, &[na, na, nc, nc])?.into_iter();
        let mut next = || g.next().unwrap_or_default();
        self.actor = params::load(self.actor.take(), next())?;
        self.actor_target = params::load(self.actor_target.take(), next())?;
        self.critics = params::load(self.critics.take(), next())?;
        self.critics_target = params::load(self.critics_target.take(), next())?;
        (self.actor_opt, self.critic_opt, self.noise) = (s.actor_opt, s.critic_opt, s.noise);
        Ok(())
    }
}

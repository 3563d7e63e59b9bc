//! The deterministic actor-critic that DDPG and TD3 share: a tanh actor `mu`, one
//! or two critics, a target copy of each, their Adam states and the exploration
//! noise. The algorithms differ only in their update ([`super::ddpg`], [`super::td3`]).
//!
//! Implementation details:
//! 1. The networks are hand-written dense nets ([`super::nets`]); the actor step is
//!    `-mean Q_1(s, tanh(mu(s)))` through the frozen critic: `dL/da` from the
//!    critic's input gradient, times `1 - tanh^2`, back through the actor.
//! 2. Target actions `tanh(mu'(s'))`, and the critic inputs, are built in reused
//!    buffers.

use super::nets::{DenseCritics, Net, tanh};
use super::{AlgoState, DdpgConfig, ExplorationNoise};
use crate::buffer::replay::Batch;
use crate::error::RlError;
use crate::optim::SliceAdam;
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// Networks, targets, optimisers and noise of DDPG or TD3.
#[derive(Debug)]
pub struct DeterministicActorCritic {
    /// The actor `mu` (its output goes through tanh).
    pub actor: Net,
    /// The actor's target `mu'`.
    pub actor_target: Net,
    /// The critics, with their Adam.
    pub critics: DenseCritics,
    /// The critics' targets.
    pub critics_target: DenseCritics,
    /// The actor's Adam.
    pub actor_opt: SliceAdam,
    /// The exploration noise.
    pub noise: ExplorationNoise,
    /// Buffers: actions `[B, A]`, their gradients, per-row values, one observation.
    act: Vec<f32>,
    dact: Vec<f32>,
    rows: Vec<f32>,
    pick: Vec<usize>,
    one: Vec<f32>,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
struct OptimState {
    actor_opt: SliceAdam,
    critic_opt: SliceAdam,
    noise: ExplorationNoise,
}

impl DeterministicActorCritic {
    /// `obs_dim -> hidden -> act_dim` actor and `n_critics` critics, drawn from `init`
    /// in that order.
    pub fn new(hidden: &[usize], obs_dim: usize, act_dim: usize, n_critics: usize, init: &mut ChaCha8Rng) -> Self {
        let mut sizes = vec![obs_dim];
        sizes.extend(hidden);
        sizes.push(act_dim);
        let actor = Net::new(&sizes, init);
        let critics = DenseCritics::new(n_critics, obs_dim, act_dim, hidden, 1, init);
        Self {
            actor_target: actor.clone(),
            critics_target: critics.clone(),
            actor,
            critics,
            actor_opt: SliceAdam::new(1e-8),
            noise: ExplorationNoise { ou: vec![0.0; act_dim] },
            act: Vec::new(),
            dact: Vec::new(),
            rows: Vec::new(),
            pick: Vec::new(),
            one: Vec::new(),
        }
    }

    /// `clip(tanh(mu(s)) + noise, -1, 1)`, the noise as `cfg` sets it.
    pub fn explore(&mut self, cfg: &DdpgConfig, obs: &[f64], rng: &mut ChaCha8Rng, out: &mut [f64]) {
        let mu = self.actor.forward_one(obs, &mut self.one);
        self.noise.apply(cfg, mu, rng, out);
    }

    /// `tanh(mu'(s'))` for the batch's next observations, in `[B, A]` (the target
    /// actor's actions before any smoothing).
    pub fn target_actions(&mut self, batch: &Batch) -> &[f32] {
        self.actor_target.forward(&batch.next_obs);
        self.act.clear();
        self.act.extend(self.actor_target.cache.output().iter().map(|v| tanh(*v)));
        &self.act
    }

    /// `min_k Q'_k(s', a')` per row for the next observations and `a2`.
    pub fn target_q(&mut self, batch: &Batch, a2: &[f32], od: usize, ad: usize) -> &[f32] {
        self.critics_target.set_input(&batch.next_obs, a2, od, ad);
        self.critics_target.forward();
        self.critics_target.min_into(&mut self.rows);
        &self.rows
    }

    /// [`DeterministicActorCritic::target_q`] of the actions that
    /// [`DeterministicActorCritic::target_actions`] left (DDPG: no smoothing).
    pub fn target_q_unsmoothed(&mut self, batch: &Batch, od: usize, ad: usize) -> &[f32] {
        self.critics_target.set_input(&batch.next_obs, &self.act, od, ad);
        self.critics_target.forward();
        self.critics_target.min_into(&mut self.rows);
        &self.rows
    }

    /// One Adam step of the critics towards `y`.
    /// Returns the critics' loss and mean Q before the step.
    pub fn critic_step(&mut self, batch: &Batch, y: &[f32], lr: f64, od: usize, ad: usize) -> (f64, f64) {
        self.critics.set_input(&batch.obs, &batch.act, od, ad);
        self.critics.step(y, lr)
    }

    /// One Adam step of the actor by `-mean Q_1(s, tanh(mu(s)))`; returns that loss
    /// before the step.
    pub fn actor_step(&mut self, batch: &Batch, lr: f64, od: usize, ad: usize) -> f64 {
        let b = batch.rew.len();
        self.actor.forward(&batch.obs);
        self.act.clear();
        self.act.extend(self.actor.cache.output().iter().map(|v| tanh(*v)));
        self.critics.set_input(&batch.obs, &self.act, od, ad);
        self.critics.forward_critic(0);
        let loss = -self.critics.output(0).iter().map(|v| *v as f64).sum::<f64>() / b.max(1) as f64;
        self.pick.clear();
        self.pick.resize(b, 0);
        self.dact.resize(b * ad, 0.0);
        self.critics.action_grad(-1.0 / b as f32, &self.pick, od, ad, &mut self.dact);
        for (d, t) in self.dact.iter_mut().zip(&self.act) {
            *d *= 1.0 - t * t;
        }
        self.actor.backward(&self.dact, true, false);
        self.actor_opt.step(lr, self.actor.mlp.params_mut(), &self.actor.grads);
        loss
    }

    /// Polyak-averages the actor's target towards the actor.
    pub fn update_actor_target(&mut self, tau: f64) {
        self.actor_target.polyak_from(&self.actor, tau);
    }

    /// Polyak-averages the critics' targets towards the critics.
    pub fn update_critics_target(&mut self, tau: f64) {
        self.critics_target.polyak_from(&self.critics, tau);
    }

    /// The checkpoint state: actor, actor target, critics and critic targets as flat
    /// tensors; the Adam moments and the noise as JSON.
    pub fn save(&self) -> Result<AlgoState, RlError> {
        let mut tensors = self.actor.flatten();
        tensors.extend(self.actor_target.flatten());
        tensors.extend(self.critics.flatten());
        tensors.extend(self.critics_target.flatten());
        let state = OptimState {
            actor_opt: self.actor_opt.clone(),
            critic_opt: self.critics.adam.clone(),
            noise: self.noise.clone(),
        };
        let state = serde_json::to_value(state).map_err(|e| RlError::State(format!("optimiser state: {e}")))?;
        Ok(AlgoState { tensors, state })
    }

    /// Restores what [`DeterministicActorCritic::save`] wrote.
    pub fn load(&mut self, st: AlgoState) -> Result<(), String> {
        let s: OptimState = serde_json::from_value(st.state).map_err(|e| e.to_string())?;
        let (na, nc) = (self.actor.tensors(), self.critics.tensors());
        let mut g = crate::checkpoint::split_tensors(st.tensors, &[na, na, nc, nc])?.into_iter();
        let mut next = || g.next().unwrap_or_default();
        self.actor.load(next())?;
        self.actor_target.load(next())?;
        self.critics.load(next())?;
        self.critics_target.load(next())?;
        s.actor_opt.check(
            "actor optimiser",
            &self.actor.param_lens(),
            &self.actor_opt,
            crate::optim::MAX_OPTIMISER_STEPS,
        )?;
        s.critic_opt.check(
            "critic optimiser",
            &self.critics.param_lens(),
            &self.critics.adam,
            crate::optim::MAX_OPTIMISER_STEPS,
        )?;
        // The actor's last tensor is its output bias: one value per action.
        s.noise.check(self.actor.param_lens().last().copied().unwrap_or(0))?;
        (self.actor_opt, self.critics.adam, self.noise) = (s.actor_opt, s.critic_opt, s.noise);
        Ok(())
    }
}

//! SAC (Haarnoja et al. 2018), as CleanRL's `sac_continuous_action`.
//!
//! Implementation details:
//! 1. A tanh-squashed Gaussian actor ([`super::squashed`]: the head, its stable
//!    log-probability and its hand-written gradient, shared with TQC).
//! 2. Twin critics with targets (no actor target): next actions from the current actor,
//!    `y = r + gamma (1 - term) (min(Q1', Q2')(s', a') - alpha log pi(a'|s'))`.
//! 3. Every step: the critics towards `y`; the actor by
//!    `mean(alpha log pi(a|s) - min(Q1, Q2)(s, a))` through frozen critics
//!    (`d min Q / da` flows to the critic that is the minimum of each row); the
//!    critic targets by Polyak averaging.
//! 4. Automatic entropy tuning (`autotune`): `alpha = exp(log_alpha)`, `log_alpha`
//!    stepped by a scalar Adam at the critic learning rate on
//!    `-mean(log_alpha (log pi + A x target_entropy_per_dim))`.
//! 5. Randomness: the target's `eps` (`B x A` normal draws, row-major), then the
//!    actor step's, from the learner's stream; exploration draws one per entry.

use super::config::{OffPolicyParams, check_actor_critic};
use super::nets::DenseCritics;
use super::squashed::SquashedActor;
use super::{AlgoState, OffPolicyAlgorithm, OffPolicyConfig, td_targets};
use crate::buffer::replay::Batch;
use crate::error::RlError;
use crate::offpolicy::StepLosses;
use crate::optim::{ScalarAdam, SliceAdam};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

/// SAC's own settings (TQC extends them, [`super::TqcConfig`]); the defaults are
/// rl-zoo's Pendulum-v1 settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SacConfig {
    /// Actor learning rate (default 1e-3).
    pub actor_lr: f64,
    /// Critic learning rate, also `log_alpha`'s (default 1e-3).
    pub critic_lr: f64,
    /// Hidden widths of actor and critics (default [256, 256]).
    pub hidden: Vec<usize>,
    /// Tune alpha automatically, else keep it at `alpha_init` (default true).
    pub autotune: bool,
    /// Initial alpha, the entropy coefficient (default 1).
    pub alpha_init: f64,
    /// Target entropy per action dimension, in nats: the tuned alpha drives the
    /// policy's entropy towards `A x target_entropy_per_dim` (default -1, i.e. `-A`,
    /// SAC's heuristic).
    pub target_entropy_per_dim: f64,
}

impl Default for SacConfig {
    fn default() -> Self {
        Self {
            actor_lr: 1e-3,
            critic_lr: 1e-3,
            hidden: vec![256, 256],
            autotune: true,
            alpha_init: 1.0,
            target_entropy_per_dim: -1.0,
        }
    }
}

impl SacConfig {
    /// Checks every field.
    pub fn check(&self) -> Result<(), RlError> {
        check_actor_critic(self.actor_lr, self.critic_lr, &self.hidden)?;
        airis_validate::positive("alpha_init", self.alpha_init)?;
        airis_validate::finite("target_entropy_per_dim", self.target_entropy_per_dim)?;
        Ok(())
    }
}

impl OffPolicyParams for SacConfig {
    type Algo = Sac;
    fn validate(&self) -> Result<(), RlError> {
        self.check()
    }

    fn hidden(&self) -> &[usize] {
        &self.hidden
    }

    fn actor_outputs(&self, act_dim: usize) -> usize {
        2 * act_dim
    }

    fn critics(&self) -> (usize, usize) {
        (2, 1)
    }
}

/// SAC's networks, optimisers and temperature.
#[derive(Debug)]
pub struct Sac {
    actor: SquashedActor,
    critics: DenseCritics,
    critics_target: DenseCritics,
    rows: Vec<f32>,
}

/// The optimiser state a checkpoint holds.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub(crate) struct SacState {
    pub(crate) actor_opt: SliceAdam,
    pub(crate) critic_opt: SliceAdam,
    pub(crate) log_alpha: f64,
    pub(crate) alpha_opt: ScalarAdam,
}

impl Sac {
    /// The temperature `alpha = exp(log_alpha)`.
    pub fn alpha(&self) -> f64 {
        self.actor.alpha()
    }

    /// One actor step (and alpha's, when tuned); returns the actor loss
    /// `mean(alpha log pi - min_k Q_k)` before the step.
    fn actor_step(&mut self, cfg: &SacConfig, batch: &Batch, rng: &mut ChaCha8Rng, od: usize, ad: usize) -> f64 {
        let b = batch.rew.len();
        self.actor.sample(&batch.obs, ad, rng);
        let head = &mut self.actor.head;
        // Frozen critics: the actor loss needs only their input gradients.
        self.critics.set_input(&batch.obs, &head.a, od, ad);
        self.critics.forward();
        let (q1, q2) = (self.critics.q[0].cache.output(), self.critics.q[1].cache.output());
        let alpha = self.actor.log_alpha.exp();
        let loss =
            q1.iter().zip(q2).zip(&head.logp).map(|((a, b), lp)| alpha * *lp as f64 - a.min(*b) as f64).sum::<f64>()
                / b.max(1) as f64;
        head.pick.clear();
        head.pick.extend(q1.iter().zip(q2).map(|(a, b)| usize::from(b < a)));
        head.da.resize(b * ad, 0.0);
        self.critics.action_grad(-1.0 / b as f32, &head.pick, od, ad, &mut head.da);
        self.actor.step(cfg, ad);
        loss
    }
}

impl OffPolicyAlgorithm for Sac {
    type Params = SacConfig;
    const NAME: &'static str = "sac";

    fn new(cfg: &OffPolicyConfig<SacConfig>, obs_dim: usize, act_dim: usize, init: &mut ChaCha8Rng) -> Self {
        let actor = SquashedActor::new(&cfg.algo, obs_dim, act_dim, init);
        let critics = DenseCritics::new(2, obs_dim, act_dim, &cfg.algo.hidden, 1, init);
        Self { critics_target: critics.clone(), actor, critics, rows: Vec::new() }
    }

    fn update(
        &mut self,
        cfg: &OffPolicyConfig<SacConfig>,
        batch: &Batch,
        rng: &mut ChaCha8Rng,
        update: usize,
    ) -> Result<StepLosses, RlError> {
        let b = batch.rew.len();
        let (od, ad) = (batch.obs.len() / b.max(1), batch.act.len() / b.max(1));
        // Target: next actions from the current actor.
        self.actor.sample(&batch.next_obs, ad, rng);
        let head = &self.actor.head;
        self.critics_target.set_input(&batch.next_obs, &head.a, od, ad);
        self.critics_target.forward();
        self.critics_target.min_into(&mut self.rows);
        let alpha = self.alpha() as f32;
        self.rows.iter_mut().zip(&head.logp).for_each(|(q, lp)| *q -= alpha * lp);
        let y = td_targets(batch, cfg.run.gamma, &self.rows, update)?;
        self.critics.set_input(&batch.obs, &batch.act, od, ad);
        let (critic_loss, q_mean) = self.critics.step(&y, cfg.algo.critic_lr);
        let actor_loss = self.actor_step(&cfg.algo, batch, rng, od, ad);
        self.critics_target.polyak_from(&self.critics, cfg.run.tau);
        Ok(StepLosses { critic_loss, q_mean, actor_loss: Some(actor_loss), alpha: Some(self.alpha()) })
    }

    forward_to_squashed!(SacConfig);
}

/// The checkpoint state of a squashed-Gaussian learner (SAC, TQC): actor, critics
/// and critic targets as flat tensors; the Adam moments and the temperature as JSON.
pub(crate) fn save_squashed(
    actor: &SquashedActor,
    critics: &DenseCritics,
    target: &DenseCritics,
) -> Result<AlgoState, RlError> {
    let state = SacState {
        actor_opt: actor.opt.clone(),
        critic_opt: critics.adam.clone(),
        log_alpha: actor.log_alpha,
        alpha_opt: actor.alpha_opt,
    };
    let mut tensors = actor.net.flatten();
    tensors.extend(critics.flatten());
    tensors.extend(target.flatten());
    let state = serde_json::to_value(state).map_err(|e| RlError::State(format!("optimiser state: {e}")))?;
    Ok(AlgoState { tensors, state })
}

/// Restores what [`save_squashed`] wrote, or says what does not fit.
pub(crate) fn load_squashed(
    actor: &mut SquashedActor,
    critics: &mut DenseCritics,
    target: &mut DenseCritics,
    st: AlgoState,
) -> Result<(), String> {
    let s: SacState = serde_json::from_value(st.state).map_err(|e| e.to_string())?;
    let (na, nc) = (actor.net.tensors(), critics.tensors());
    let mut g = crate::checkpoint::split_tensors(st.tensors, &[na, nc, nc])?.into_iter();
    let mut next = || g.next().unwrap_or_default();
    let net = next();
    critics.load(next())?;
    target.load(next())?;
    s.critic_opt.check("critic optimiser", &critics.param_lens(), &critics.adam, crate::optim::MAX_OPTIMISER_STEPS)?;
    actor.restore(net, s.actor_opt, s.log_alpha, s.alpha_opt)?;
    critics.adam = s.critic_opt;
    Ok(())
}

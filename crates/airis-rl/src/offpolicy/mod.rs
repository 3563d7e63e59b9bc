//! DDPG, TD3 and SAC, the paper's off-policy baselines, and TQC beside them.
//!
//! Implementation details common to all four are listed here; each algorithm's own
//! are in its module.
//!
//! Implementation details:
//! 1. Shared (all four, as CleanRL and SB3): one env, a preallocated
//!    [`ReplayBuffer`](crate::buffer::replay::ReplayBuffer), `learning_starts`
//!    uniform-random warm-up steps, then `gradient_steps` gradient steps after every
//!    `train_freq`-th env step (SB3's knobs; both 1 by default, one gradient step per
//!    env step, as the paper's baselines), target networks updated by Polyak averaging
//!    `theta' <- tau theta + (1 - tau) theta'`, Adam with epsilon 1e-8. Both run
//!    fused, one pass per parameter ([`crate::optim`]). Actions are
//!    handled in `[-1, 1]^A` and rescaled affinely to the env's box; the buffer stores
//!    the `[-1, 1]` action. Truncation bootstraps (the transition is stored as
//!    non-terminal); termination does not.
//! 2. DDPG (Lillicrap et al. 2016): deterministic tanh actor, one critic,
//!    exploration noise Gaussian `N(0, sigma)` by default or Ornstein-Uhlenbeck
//!    (theta = 0.15, dt = 1e-2, as SB3) as an option; actor updated every step.
//! 3. TD3 (Fujimoto et al. 2018): twin critics with the clipped double-Q target
//!    `min(Q1', Q2')`, target-policy smoothing
//!    `a' = clip(mu'(s') + clip(N(0, 0.2), -0.5, 0.5), -1, 1)`, and delayed actor and
//!    target updates (every `policy_delay` = 2 critic updates).
//! 4. SAC (Haarnoja et al. 2018): tanh-squashed Gaussian actor with log-std clamped
//!    to `[-5, 2]` (CleanRL); log-probability with the stable tanh correction
//!    `log pi(a) = log N(u) - sum 2 (ln 2 - u - softplus(-2 u))`; twin critics; target
//!    `min(Q1', Q2') - alpha log pi(a'|s')`; automatic entropy tuning towards
//!    `A x target_entropy_per_dim` (default `-A`) with `alpha = exp(log_alpha)`
//!    learned by Adam (a scalar, on the CPU).
//! 5. TQC (Kuznetsov et al. 2020): SAC's actor ([`squashed`]); `n_critics`
//!    critics of `n_quantiles` outputs; the target pools their atoms and drops the
//!    top `top_quantiles_to_drop_per_net` per critic; the quantile Huber loss
//!    ([`tqc`]).
//! 6. Networks: ReLU MLPs (rl-zoo: 256 x 256 for SAC and TQC, 400 x 300 for TD3 and
//!    DDPG),
//!    initialised from the seeded RNG like the PPO networks: the actor first, then
//!    the critics (`crate::nn::ReluMlp`).
//! 7. The networks are hand-written dense nets ([`nets`], [`crate::nn::DenseMlp`]):
//!    forward and backward by hand, the products on gemm, no autodiff graph. At the
//!    paper's sizes burn's per-op overhead was about half of a step
//!    (`docs/performance.md`); evaluation runs on the same nets.
//! 8. Randomness: the networks are drawn from `ChaCha8Rng::seed_from_u64(seed)`;
//!    warm-up actions, exploration noise, minibatch indices and the SAC and TD3
//!    target noise from one stream `seed ^ 0x0ff`, in that order within a step; the
//!    env is reset with `child_seed(seed, TrainEnv, 0)`.
//!
//! Layout: the loop, the replay buffer and the checkpoints are shared
//! ([`OffPolicy`], in `trainer.rs`), and so are the loop's knobs ([`LoopConfig`],
//! in [`config`]); each algorithm is one file holding its own settings (an
//! [`OffPolicyParams`]) and its networks (an [`OffPolicyAlgorithm`]): [`ddpg`],
//! [`td3`], [`sac`], [`tqc`].

use crate::buffer::replay::Batch;
use crate::error::RlError;
use crate::learner::{Policy, PolicyState};
use crate::nn::LN_2PI;
use crate::nn::{DenseCache, DenseMlp};
use airis_env::BoxSpace;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// The trait methods of an algorithm whose networks are a
/// [`deterministic::DeterministicActorCritic`] in its field `.0` (DDPG, TD3): noise
/// reset, the actor, save and load, forwarded to it.
macro_rules! forward_to_deterministic {
    () => {
        fn episode_start(&mut self) {
            self.0.noise.reset();
        }

        fn actor(&self) -> $crate::nn::DenseMlp {
            self.0.actor.mlp.clone()
        }

        fn save(&self) -> Result<AlgoState, RlError> {
            self.0.save()
        }

        fn load(&mut self, state: AlgoState) -> Result<(), String> {
            self.0.load(state)
        }
    };
}

/// The trait methods of an algorithm with a [`squashed::SquashedActor`] `actor` and
/// critics `critics`, `critics_target` (SAC, TQC): exploration, the actor, save
/// and load.
macro_rules! forward_to_squashed {
    ($params:ty) => {
        fn explore(&mut self, _cfg: &OffPolicyConfig<$params>, obs: &[f64], rng: &mut ChaCha8Rng, out: &mut [f64]) {
            self.actor.explore(obs, rng, out);
        }

        fn actor(&self) -> $crate::nn::DenseMlp {
            self.actor.net.mlp.clone()
        }

        fn save(&self) -> Result<AlgoState, RlError> {
            super::sac::save_squashed(&self.actor, &self.critics, &self.critics_target)
        }

        fn load(&mut self, st: AlgoState) -> Result<(), String> {
            super::sac::load_squashed(&mut self.actor, &mut self.critics, &mut self.critics_target, st)
        }
    };
}

pub mod config;
pub mod ddpg;
pub mod deterministic;
pub mod nets;
pub mod sac;
pub mod squashed;
pub mod td3;
pub mod tqc;
mod trainer;

pub use config::{DdpgConfig, LoopConfig, OffPolicyConfig, OffPolicyParams, SacConfig, Td3Config, TqcConfig};
pub use ddpg::Ddpg;
pub use sac::Sac;
pub use td3::Td3;
pub use tqc::Tqc;
pub use trainer::OffPolicy;
pub(crate) use trainer::single;

/// Exploration noise of DDPG and TD3.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum NoiseKind {
    /// `N(0, sigma)` per step.
    #[default]
    Gaussian,
    /// Ornstein-Uhlenbeck, theta 0.15, dt 0.01.
    OrnsteinUhlenbeck,
}

/// The log-density of `tanh(u)` for `u ~ N(mean, exp(log_std))`, summed over actions,
/// written as the change of variables `log N(u) - sum ln(1 - tanh(u)^2)`: the scalar
/// reference of the stable form in [`squashed`].
pub fn tanh_gaussian_log_prob_scalar(u: &[f64], mean: &[f64], log_std: &[f64]) -> f64 {
    let mut s = 0.0;
    for ((x, m), l) in u.iter().zip(mean).zip(log_std) {
        let z = (x - m) / l.exp();
        s += -0.5 * z * z - l - 0.5 * LN_2PI - (1.0 - x.tanh().powi(2)).ln();
    }
    s
}

/// TD3's smoothed target actions (defined in [`td3`]).
pub use td3::td3_target_actions;

/// One off-policy gradient step's figures (CleanRL's `qf_loss`, `qf1_values`,
/// `actor_loss`, `alpha`).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct StepLosses {
    /// The critics' loss, `sum_k mean((Q_k - y)^2)`.
    pub critic_loss: f64,
    /// The first critic's mean Q on the batch.
    pub q_mean: f64,
    /// The actor's loss, when the actor stepped (TD3 delays it).
    pub actor_loss: Option<f64>,
    /// SAC's entropy coefficient.
    pub alpha: Option<f64>,
}

/// An off-policy iteration's metrics: the means over its gradient steps.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct OffPolicyMetrics {
    /// Iteration index.
    pub iteration: usize,
    /// Env steps so far.
    pub steps: usize,
    /// Gradient steps in the iteration.
    pub gradient_steps: usize,
    /// Mean critic loss.
    pub critic_loss: f64,
    /// Mean of the first critic's Q.
    pub q_mean: f64,
    /// Mean actor loss over the steps it stepped (NaN when it never did).
    pub actor_loss: f64,
    /// The last alpha (NaN for DDPG and TD3).
    pub alpha: f64,
    /// Env steps per second of wall time over the iteration.
    pub sps: f64,
}

impl crate::log::Metrics for OffPolicyMetrics {
    const NAMES: &'static [&'static str] = &["gradient_steps", "critic_loss", "q_mean", "actor_loss", "alpha", "sps"];

    fn at(&self) -> (usize, usize) {
        (self.iteration, self.steps)
    }

    fn values(&self) -> Vec<f64> {
        vec![self.gradient_steps as f64, self.critic_loss, self.q_mean, self.actor_loss, self.alpha, self.sps]
    }
}

/// Sums of [`StepLosses`] over an iteration.
#[derive(Debug, Clone, Copy, Default)]
pub(crate) struct LossSums {
    steps: usize,
    critic: f64,
    q: f64,
    actor_steps: usize,
    actor: f64,
    alpha: Option<f64>,
}

impl LossSums {
    /// Adds one step's figures.
    pub(crate) fn add(&mut self, l: StepLosses) {
        self.steps += 1;
        self.critic += l.critic_loss;
        self.q += l.q_mean;
        if let Some(a) = l.actor_loss {
            self.actor_steps += 1;
            self.actor += a;
        }
        self.alpha = l.alpha.or(self.alpha);
    }

    /// The iteration's means, and the sums reset.
    pub(crate) fn take(&mut self, iteration: usize, steps: usize, sps: f64) -> OffPolicyMetrics {
        let s = std::mem::take(self);
        let mean = |x: f64, n: usize| if n > 0 { x / n as f64 } else { f64::NAN };
        OffPolicyMetrics {
            iteration,
            steps,
            gradient_steps: s.steps,
            critic_loss: mean(s.critic, s.steps),
            q_mean: mean(s.q, s.steps),
            actor_loss: mean(s.actor, s.actor_steps),
            alpha: s.alpha.unwrap_or(f64::NAN),
            sps,
        }
    }
}

/// An algorithm's networks and optimiser state as a checkpoint holds them.
#[derive(Debug, Clone, Default)]
pub struct AlgoState {
    /// Every network's parameters (`crate::nn::params::flatten`), in a fixed order.
    pub tensors: Vec<Vec<f32>>,
    /// Everything else (optimiser moments, alpha, noise state), as JSON.
    pub state: serde_json::Value,
}

/// One off-policy algorithm: its networks, how it explores and how it learns from a
/// minibatch. The loop around it (env steps, warm-up, the replay buffer, logging,
/// checkpoints) is [`OffPolicy`]'s.
pub trait OffPolicyAlgorithm: Sized {
    /// The algorithm's own settings.
    type Params: OffPolicyParams<Algo = Self>;
    /// The config tag, e.g. `sac`.
    const NAME: &'static str;

    /// Builds the networks for `obs_dim -> act_dim`, drawing their weights from `init`.
    fn new(cfg: &OffPolicyConfig<Self::Params>, obs_dim: usize, act_dim: usize, init: &mut ChaCha8Rng) -> Self;

    /// The exploration action in `[-1, 1]^A` for `obs` (after the warm-up).
    fn explore(&mut self, cfg: &OffPolicyConfig<Self::Params>, obs: &[f64], rng: &mut ChaCha8Rng, out: &mut [f64]);

    /// Called when an episode starts (resets noise processes).
    fn episode_start(&mut self) {}

    /// One gradient step on `batch`; `update` counts the earlier ones. Returns the
    /// step's losses.
    fn update(
        &mut self,
        cfg: &OffPolicyConfig<Self::Params>,
        batch: &Batch,
        rng: &mut ChaCha8Rng,
        update: usize,
    ) -> Result<StepLosses, RlError>;

    /// A copy of the deterministic actor: its first `A` outputs, through tanh, are
    /// the action.
    fn actor(&self) -> DenseMlp;

    /// The state to checkpoint, or an error if it cannot be serialised.
    fn save(&self) -> Result<AlgoState, RlError>;

    /// Restores a state that [`OffPolicyAlgorithm::save`] wrote for the same config,
    /// or says what does not fit.
    fn load(&mut self, state: AlgoState) -> Result<(), String>;
}

/// The exploration noise of DDPG and TD3, Gaussian or Ornstein-Uhlenbeck.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct ExplorationNoise {
    /// The OU process per action dimension.
    pub ou: Vec<f64>,
}

impl ExplorationNoise {
    /// Checks a state read from a file for `act_dim` actions: no OU state yet, or one
    /// finite value per action.
    pub fn check(&self, act_dim: usize) -> Result<(), String> {
        if !self.ou.is_empty() && (self.ou.len() != act_dim || self.ou.iter().any(|v| !v.is_finite())) {
            return Err(format!("exploration noise: {} values, need {act_dim} finite ones", self.ou.len()));
        }
        Ok(())
    }

    /// `tanh(mu(s)) + noise`, clamped to `[-1, 1]`, from the actor output `out`.
    pub fn apply(&mut self, cfg: &DdpgConfig, out: &[f32], rng: &mut ChaCha8Rng, act: &mut [f64]) {
        if self.ou.len() != act.len() {
            self.ou = vec![0.0; act.len()];
        }
        for (i, a) in act.iter_mut().enumerate() {
            let eps: f64 = StandardNormal.sample(rng);
            let n = match cfg.noise {
                NoiseKind::Gaussian => cfg.exploration_noise * eps,
                NoiseKind::OrnsteinUhlenbeck => {
                    let dt = 1e-2;
                    self.ou[i] += 0.15 * (0.0 - self.ou[i]) * dt + cfg.exploration_noise * dt.sqrt() * eps;
                    self.ou[i]
                }
            };
            *a = ((out[i] as f64).tanh() + n).clamp(-1.0, 1.0);
        }
    }

    /// Zeroes the OU state (at an episode's start).
    pub fn reset(&mut self) {
        self.ou.fill(0.0);
    }
}

/// The config values that can make an off-policy target or action non-finite (named
/// in [`RlError::NonFinite`]).
pub const OFFPOLICY_CAUSES: &str = "`critic_lr` or `actor_lr` too large, `gamma`, `tau`, `alpha_init`, or the env's \
    reward scale (`reward` and `energy` sections of the scenario)";

/// The TD targets `y = r + gamma (1 - term) q_next`, or an error if one is not finite.
pub(crate) fn td_targets(batch: &Batch, gamma: f64, q_next: &[f32], update: usize) -> Result<Vec<f32>, RlError> {
    let gamma = gamma as f32;
    let y: Vec<f32> = (0..q_next.len()).map(|i| batch.rew[i] + gamma * (1.0 - batch.term[i]) * q_next[i]).collect();
    if y.iter().any(|v| !v.is_finite()) {
        return Err(RlError::NonFinite { what: "critic target", update, causes: OFFPOLICY_CAUSES });
    }
    Ok(y)
}

/// Maps entry `i` of a `[-1, 1]` action affinely into the box (unbounded entries pass).
pub(crate) fn rescale(space: &BoxSpace, i: usize, a: f64) -> f64 {
    let (lo, hi) = (space.low[i], space.high[i]);
    if lo.is_finite() && hi.is_finite() { lo + (a.clamp(-1.0, 1.0) + 1.0) * 0.5 * (hi - lo) } else { a }
}

/// A trained off-policy actor for inference.
#[derive(Debug, Clone)]
pub struct OffPolicyAgent {
    actor: DenseMlp,
    space: BoxSpace,
    cache: DenseCache,
    x: Vec<f32>,
}

impl OffPolicyAgent {
    /// An agent acting by `tanh` of the first `A` outputs of `actor`, rescaled to `space`.
    pub fn new(actor: DenseMlp, space: BoxSpace) -> Self {
        Self { actor, space, cache: DenseCache::default(), x: Vec::new() }
    }

    /// The deterministic action (SAC: `tanh(mean)`), rescaled to the env's box.
    pub fn act(&mut self, obs: &[f64]) -> Vec<f64> {
        self.x.clear();
        self.x.extend(obs.iter().map(|v| *v as f32));
        self.actor.forward(&self.x, &mut self.cache);
        let out = self.cache.output();
        (0..self.space.dim()).map(|i| rescale(&self.space, i, (out[i] as f64).tanh())).collect()
    }

    /// The returns of `episodes` deterministic episodes, episode `k` reset with
    /// `child_seed(seed, Evaluation, k)` (see [`crate::learner::evaluate`]).
    pub fn evaluate<E: airis_env::Env>(
        &mut self,
        env: &mut E,
        episodes: usize,
        seed: u64,
    ) -> Result<Vec<f64>, airis_env::EnvError> {
        crate::learner::evaluate(self, env, episodes, seed)
    }
}

impl Policy for OffPolicyAgent {
    fn initial_state(&self) -> PolicyState {
        PolicyState::default()
    }

    fn act(&mut self, obs: &[f64], state: PolicyState) -> (Vec<f64>, PolicyState) {
        (OffPolicyAgent::act(self, obs), state)
    }
}

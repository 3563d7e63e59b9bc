//! DDPG, TD3 and SAC: the paper's off-policy baselines.
//!
//! Implementation details:
//! 1. Shared (all three, as CleanRL and SB3): one env, a preallocated
//!    [`ReplayBuffer`], `learning_starts` uniform-random warm-up steps, one gradient
//!    step per env step, target networks updated by Polyak averaging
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
//! 5. Networks: ReLU MLPs (rl-zoo: 256 x 256 for SAC, 400 x 300 for TD3 and DDPG),
//!    initialised from the seeded RNG like the PPO networks.
//! 6. Critic targets are computed on the inner (graph-free) device with the target
//!    networks; only the losses build an autodiff graph.

use crate::device::BackendKind;
use crate::error::{RlError, cfg_err};
use crate::nn::init::linear;
use crate::optim::FusedAdam;
use crate::policy::LN_2PI;
use crate::ppo::{tensor2, to_vec};
use crate::replay::{Batch, ReplayBuffer};
use crate::train::{Callback, Control, EpisodeLog, TrainLog};
use airis_env::{BoxSpace, Env, EnvError, EpisodeAccumulator, StepInfo};
use burn::module::Module;
use burn::nn::Linear;
use burn::optim::GradientsParams;
use burn::tensor::activation::{relu, softplus};
use burn::tensor::{Device, Tensor};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use serde::{Deserialize, Serialize};

/// Polyak averaging of the target networks (fused, from [`crate::optim`]).
pub use crate::optim::polyak;

/// Which off-policy algorithm.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum OffPolicyAlgo {
    /// DDPG.
    Ddpg,
    /// TD3.
    Td3,
    /// SAC.
    Sac,
}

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

/// Off-policy hyperparameters; [`OffPolicyConfig::pendulum`] gives rl-zoo's, and
/// the default is SAC with those settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OffPolicyConfig {
    /// Algorithm.
    pub algo: OffPolicyAlgo,
    /// Backend (default flex).
    pub backend: BackendKind,
    /// Seed of init, exploration, sampling and env resets.
    pub seed: u64,
    /// Env steps.
    pub total_steps: usize,
    /// Uniform-random warm-up steps before learning.
    pub learning_starts: usize,
    /// Replay capacity, in transitions.
    pub buffer_size: usize,
    /// Minibatch size.
    pub batch_size: usize,
    /// Discount.
    pub gamma: f64,
    /// Polyak coefficient.
    pub tau: f64,
    /// Actor learning rate.
    pub actor_lr: f64,
    /// Critic learning rate.
    pub critic_lr: f64,
    /// Hidden widths of actor and critics.
    pub hidden: Vec<usize>,
    /// Exploration noise std in `[-1, 1]` action units (DDPG, TD3).
    pub exploration_noise: f64,
    /// Exploration noise process (DDPG, TD3).
    pub noise: NoiseKind,
    /// TD3 actor and target delay.
    pub policy_delay: usize,
    /// TD3 target smoothing std.
    pub target_noise: f64,
    /// TD3 target smoothing clip.
    pub noise_clip: f64,
    /// SAC: tune alpha automatically (else fixed at `alpha_init`).
    pub autotune: bool,
    /// SAC initial alpha.
    pub alpha_init: f64,
    /// SAC target entropy per action dimension, in nats: the tuned alpha drives the
    /// policy's entropy towards `A x target_entropy_per_dim` (default -1, i.e. `-A`,
    /// SAC's heuristic).
    pub target_entropy_per_dim: f64,
}

impl Default for OffPolicyConfig {
    fn default() -> Self {
        Self::pendulum(OffPolicyAlgo::Sac)
    }
}

impl OffPolicyConfig {
    /// rl-zoo's Pendulum-v1 settings: 20k steps, lr 1e-3, batch 256, buffer 1e6,
    /// 256 x 256 for SAC and 400 x 300 for TD3 and DDPG, Gaussian noise 0.1.
    pub fn pendulum(algo: OffPolicyAlgo) -> Self {
        let hidden = if algo == OffPolicyAlgo::Sac { vec![256, 256] } else { vec![400, 300] };
        Self {
            algo,
            backend: BackendKind::Flex,
            seed: 1,
            total_steps: 20_000,
            learning_starts: 100,
            buffer_size: 1_000_000,
            batch_size: 256,
            gamma: 0.98,
            tau: 0.005,
            actor_lr: 1e-3,
            critic_lr: 1e-3,
            hidden,
            exploration_noise: 0.1,
            noise: NoiseKind::Gaussian,
            policy_delay: 2,
            target_noise: 0.2,
            noise_clip: 0.5,
            autotune: true,
            alpha_init: 1.0,
            target_entropy_per_dim: -1.0,
        }
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), RlError> {
        let pos = |f: &str, v: f64| {
            if v.is_finite() && v > 0.0 { Ok(()) } else { Err(cfg_err(f, format!("{v}: must be finite and > 0"))) }
        };
        for (f, v) in [
            ("total_steps", self.total_steps),
            ("buffer_size", self.buffer_size),
            ("batch_size", self.batch_size),
            ("policy_delay", self.policy_delay),
        ] {
            if v == 0 {
                return Err(cfg_err(f, "0: must be at least 1"));
            }
        }
        if !(0.0..=1.0).contains(&self.gamma) {
            return Err(cfg_err("gamma", format!("{}: must be in [0, 1]", self.gamma)));
        }
        if !(self.tau > 0.0 && self.tau <= 1.0) {
            return Err(cfg_err("tau", format!("{}: must be in (0, 1]", self.tau)));
        }
        pos("actor_lr", self.actor_lr)?;
        pos("critic_lr", self.critic_lr)?;
        pos("alpha_init", self.alpha_init)?;
        if !self.target_entropy_per_dim.is_finite() {
            return Err(cfg_err("target_entropy_per_dim", format!("{}: must be finite", self.target_entropy_per_dim)));
        }
        for (f, v) in [
            ("exploration_noise", self.exploration_noise),
            ("target_noise", self.target_noise),
            ("noise_clip", self.noise_clip),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(cfg_err(f, format!("{v}: must be finite and >= 0")));
            }
        }
        if self.hidden.is_empty() || self.hidden.contains(&0) {
            return Err(cfg_err("hidden", "needs at least one layer, each of width >= 1"));
        }
        Ok(())
    }
}

/// A ReLU MLP: `Linear` layers with ReLU between them and none after the last.
#[derive(Module, Debug)]
pub struct ReluMlp {
    /// The layers.
    pub layers: Vec<Linear>,
}

impl ReluMlp {
    /// `sizes[0] -> ... -> sizes[k]`, the last layer scaled by `last_scale`.
    pub fn new(sizes: &[usize], last_scale: f32, rng: &mut ChaCha8Rng, device: &Device) -> Self {
        let n = sizes.len() - 1;
        let layers = (0..n)
            .map(|i| linear(rng, sizes[i], sizes[i + 1], true, if i + 1 == n { last_scale } else { 1.0 }, device))
            .collect();
        Self { layers }
    }

    /// Forward.
    pub fn forward(&self, mut x: Tensor<2>) -> Tensor<2> {
        let n = self.layers.len();
        for (i, l) in self.layers.iter().enumerate() {
            x = l.forward(x);
            if i + 1 < n {
                x = relu(x);
            }
        }
        x
    }
}

/// One or two Q critics on `[obs, action]`.
#[derive(Module, Debug)]
pub struct Critics {
    /// The critics.
    pub q: Vec<ReluMlp>,
}

impl Critics {
    /// Each critic's Q values, `[B, 1]`.
    pub fn forward(&self, obs: Tensor<2>, act: Tensor<2>) -> Vec<Tensor<2>> {
        let x = Tensor::cat(vec![obs, act], 1);
        self.q.iter().map(|q| q.forward(x.clone())).collect()
    }

    /// `min_k Q_k`.
    pub fn min(&self, obs: Tensor<2>, act: Tensor<2>) -> Tensor<2> {
        let mut qs = self.forward(obs, act).into_iter();
        let first = qs.next().expect("at least one critic");
        qs.fold(first, |a, b| a.min_pair(b))
    }
}

/// `log pi(tanh(u))` for `u ~ N(mean, exp(log_std))`, summed over actions:
/// `log N(u) - sum 2 (ln 2 - u - softplus(-2 u))`. Shapes `[B, A] -> [B, 1]`.
pub fn tanh_gaussian_log_prob(u: Tensor<2>, mean: Tensor<2>, log_std: Tensor<2>) -> Tensor<2> {
    let base = crate::policy::gaussian_log_prob(u.clone(), mean, log_std);
    let corr = (softplus(u.clone().mul_scalar(-2.0), 1.0) + u).neg().add_scalar(std::f64::consts::LN_2).mul_scalar(2.0);
    base - corr.sum_dim(1)
}

/// Scalar reference of [`tanh_gaussian_log_prob`], written as the change of variables
/// `log N(u) - sum ln(1 - tanh(u)^2)`.
pub fn tanh_gaussian_log_prob_scalar(u: &[f64], mean: &[f64], log_std: &[f64]) -> f64 {
    let mut s = 0.0;
    for ((x, m), l) in u.iter().zip(mean).zip(log_std) {
        let z = (x - m) / l.exp();
        s += -0.5 * z * z - l - 0.5 * LN_2PI - (1.0 - x.tanh().powi(2)).ln();
    }
    s
}

/// TD3's smoothed target actions: `clip(mu + clip(N(0, sigma), -c, c), -1, 1)`.
pub fn td3_target_actions<R: rand::Rng + ?Sized>(mu: &[f32], sigma: f64, clip: f64, rng: &mut R) -> Vec<f32> {
    mu.iter()
        .map(|m| {
            let eps: f64 = StandardNormal.sample(rng);
            (*m as f64 + (eps * sigma).clamp(-clip, clip)).clamp(-1.0, 1.0) as f32
        })
        .collect()
}

/// Scalar Adam for SAC's `log_alpha`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
struct ScalarAdam {
    m: f64,
    v: f64,
    t: i32,
}

impl ScalarAdam {
    fn step(&mut self, x: &mut f64, g: f64, lr: f64) {
        self.t += 1;
        self.m = 0.9 * self.m + 0.1 * g;
        self.v = 0.999 * self.v + 0.001 * g * g;
        let mh = self.m / (1.0 - 0.9f64.powi(self.t));
        let vh = self.v / (1.0 - 0.999f64.powi(self.t));
        *x -= lr * mh / (vh.sqrt() + 1e-8);
    }
}

/// A trained off-policy actor for inference.
#[derive(Debug, Clone)]
pub struct OffPolicyAgent {
    actor: ReluMlp,
    algo: OffPolicyAlgo,
    space: BoxSpace,
    device: Device,
}

impl OffPolicyAgent {
    /// Which algorithm trained it.
    pub fn algo(&self) -> OffPolicyAlgo {
        self.algo
    }

    /// The deterministic action (SAC: `tanh(mean)`), rescaled to the env's box.
    pub fn act(&self, obs: &[f64]) -> Vec<f64> {
        let x: Vec<f32> = obs.iter().map(|v| *v as f32).collect();
        let out = to_vec(self.actor.forward(tensor2(x, 1, obs.len(), &self.device)));
        let a = self.space.dim();
        (0..a).map(|i| rescale(&self.space, i, (out[i] as f64).tanh())).collect()
    }

    /// Mean return of `episodes` deterministic episodes, episode `k` reset with
    /// `child_seed(seed, Evaluation, k)`.
    pub fn evaluate<E: Env>(&self, env: &mut E, episodes: usize, seed: u64) -> Result<Vec<f64>, EnvError> {
        let mut out = Vec::with_capacity(episodes);
        for k in 0..episodes {
            let (o, _) = env.reset(Some(airis_env::child_seed(seed, airis_env::SeedPurpose::Evaluation, k as u64)));
            let mut obs = o.to_vec();
            let mut ret = 0.0;
            loop {
                let a = self.act(&obs);
                let s = env.step(&a)?;
                ret += s.reward;
                if s.done() {
                    break;
                }
                obs.copy_from_slice(s.obs);
            }
            out.push(ret);
        }
        Ok(out)
    }
}

fn rescale(space: &BoxSpace, i: usize, a: f64) -> f64 {
    let (lo, hi) = (space.low[i], space.high[i]);
    if lo.is_finite() && hi.is_finite() { lo + (a.clamp(-1.0, 1.0) + 1.0) * 0.5 * (hi - lo) } else { a }
}

/// The off-policy learner and its training loop.
pub struct OffPolicy<E: Env> {
    cfg: OffPolicyConfig,
    env: E,
    actor: ReluMlp,
    actor_target: ReluMlp,
    critics: Critics,
    critics_target: Critics,
    actor_opt: FusedAdam,
    critic_opt: FusedAdam,
    log_alpha: f64,
    alpha_opt: ScalarAdam,
    buffer: ReplayBuffer,
    batch: Batch,
    rng: ChaCha8Rng,
    dev: Device,
    inner: Device,
    ou: Vec<f64>,
    updates: usize,
    steps: usize,
    /// The log.
    pub log: TrainLog,
}

impl<E: Env> std::fmt::Debug for OffPolicy<E> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("OffPolicy").field("cfg", &self.cfg).field("steps", &self.steps).finish_non_exhaustive()
    }
}

impl<E: Env> OffPolicy<E> {
    /// Builds the learner for `env`.
    pub fn new(env: E, cfg: OffPolicyConfig) -> Result<Self, RlError> {
        cfg.validate()?;
        let (od, ad) = (env.observation_space().dim(), env.action_space().dim());
        let dev = cfg.backend.train_device()?;
        let inner = cfg.backend.device()?;
        let rng = &mut ChaCha8Rng::seed_from_u64(cfg.seed);
        let out = if cfg.algo == OffPolicyAlgo::Sac { 2 * ad } else { ad };
        let mut a_sizes = vec![od];
        a_sizes.extend(&cfg.hidden);
        a_sizes.push(out);
        let mut q_sizes = vec![od + ad];
        q_sizes.extend(&cfg.hidden);
        q_sizes.push(1);
        let actor = ReluMlp::new(&a_sizes, 1.0, rng, &dev);
        let n_q = if cfg.algo == OffPolicyAlgo::Ddpg { 1 } else { 2 };
        let critics = Critics { q: (0..n_q).map(|_| ReluMlp::new(&q_sizes, 1.0, rng, &dev)).collect() };
        Ok(Self {
            actor_target: actor.valid(),
            critics_target: critics.valid(),
            actor,
            critics,
            actor_opt: FusedAdam::new(1e-8),
            critic_opt: FusedAdam::new(1e-8),
            log_alpha: cfg.alpha_init.ln(),
            alpha_opt: ScalarAdam { m: 0.0, v: 0.0, t: 0 },
            buffer: ReplayBuffer::new(cfg.buffer_size.min(cfg.total_steps.max(1)), od, ad),
            batch: Batch::default(),
            rng: ChaCha8Rng::seed_from_u64(cfg.seed ^ 0x0ff),
            ou: vec![0.0; ad],
            updates: 0,
            steps: 0,
            log: TrainLog::default(),
            dev,
            inner,
            env,
            cfg,
        })
    }

    /// The current deterministic policy.
    pub fn agent(&self) -> OffPolicyAgent {
        OffPolicyAgent {
            actor: self.actor.valid(),
            algo: self.cfg.algo,
            space: self.env.action_space().clone(),
            device: self.inner.clone(),
        }
    }

    /// SAC's current alpha.
    pub fn alpha(&self) -> f64 {
        self.log_alpha.exp()
    }

    /// Env steps done.
    pub fn steps(&self) -> usize {
        self.steps
    }

    /// Gradient steps (critic updates) done.
    pub fn updates(&self) -> usize {
        self.updates
    }

    /// The replay buffer.
    pub fn buffer(&self) -> &ReplayBuffer {
        &self.buffer
    }

    fn explore(&mut self, obs: &[f64]) -> Vec<f64> {
        let ad = self.env.action_space().dim();
        if self.steps < self.cfg.learning_starts {
            return (0..ad).map(|_| self.rng.random_range(-1.0..=1.0)).collect();
        }
        let x: Vec<f32> = obs.iter().map(|v| *v as f32).collect();
        let out = to_vec(self.actor.valid().forward(tensor2(x, 1, obs.len(), &self.inner)));
        match self.cfg.algo {
            OffPolicyAlgo::Sac => (0..ad)
                .map(|i| {
                    let ls = (out[ad + i] as f64).clamp(-5.0, 2.0);
                    let eps: f64 = StandardNormal.sample(&mut self.rng);
                    (out[i] as f64 + ls.exp() * eps).tanh()
                })
                .collect(),
            _ => (0..ad)
                .map(|i| {
                    let eps: f64 = StandardNormal.sample(&mut self.rng);
                    let n = match self.cfg.noise {
                        NoiseKind::Gaussian => self.cfg.exploration_noise * eps,
                        NoiseKind::OrnsteinUhlenbeck => {
                            let dt = 1e-2;
                            self.ou[i] += 0.15 * (0.0 - self.ou[i]) * dt + self.cfg.exploration_noise * dt.sqrt() * eps;
                            self.ou[i]
                        }
                    };
                    ((out[i] as f64).tanh() + n).clamp(-1.0, 1.0)
                })
                .collect(),
        }
    }

    /// The actor, taken out of `self` (left empty until the optimiser puts it back).
    fn take_actor(&mut self) -> ReluMlp {
        ReluMlp { layers: std::mem::take(&mut self.actor.layers) }
    }

    /// SAC actor head: `(mean, log_std)` with log-std clamped to [-5, 2].
    fn sac_head(out: Tensor<2>, ad: usize) -> (Tensor<2>, Tensor<2>) {
        (out.clone().narrow(1, 0, ad), out.narrow(1, ad, ad).clamp(-5.0, 2.0))
    }

    fn normal(&mut self, n: usize) -> Vec<f32> {
        (0..n).map(|_| <StandardNormal as Distribution<f64>>::sample(&StandardNormal, &mut self.rng) as f32).collect()
    }

    fn update(&mut self) -> Result<(), RlError> {
        let (od, ad) = (self.env.observation_space().dim(), self.env.action_space().dim());
        let b = self.cfg.batch_size;
        let mut batch = std::mem::take(&mut self.batch);
        self.buffer.sample(b, &mut self.rng, &mut batch);
        let gamma = self.cfg.gamma as f32;
        // Targets on the inner device.
        let o2 = tensor2(batch.next_obs.clone(), b, od, &self.inner);
        let a2 = match self.cfg.algo {
            OffPolicyAlgo::Sac => {
                let (m, ls) = Self::sac_head(self.actor.valid().forward(o2.clone()), ad);
                let eps = tensor2(self.normal(b * ad), b, ad, &self.inner);
                let u = m.clone() + ls.clone().exp() * eps;
                let logp = tanh_gaussian_log_prob(u.clone(), m, ls);
                (crate::nn::activation::tanh(u), Some(logp))
            }
            OffPolicyAlgo::Td3 => {
                let mu = to_vec(crate::nn::activation::tanh(self.actor_target.forward(o2.clone())));
                let a = td3_target_actions(&mu, self.cfg.target_noise, self.cfg.noise_clip, &mut self.rng);
                (tensor2(a, b, ad, &self.inner), None)
            }
            OffPolicyAlgo::Ddpg => (crate::nn::activation::tanh(self.actor_target.forward(o2.clone())), None),
        };
        let mut q_next = self.critics_target.min(o2, a2.0);
        if let Some(logp) = a2.1 {
            q_next = q_next - logp.mul_scalar(self.alpha());
        }
        let qn = to_vec(q_next);
        let y: Vec<f32> = (0..b).map(|i| batch.rew[i] + gamma * (1.0 - batch.term[i]) * qn[i]).collect();
        if y.iter().any(|v| !v.is_finite()) {
            return Err(RlError::NonFinite { what: "critic target", update: self.updates });
        }
        // Critic step.
        let o = tensor2(batch.obs.clone(), b, od, &self.dev);
        let a = tensor2(batch.act.clone(), b, ad, &self.dev);
        let yt = tensor2(y, b, 1, &self.dev);
        let qs = self.critics.forward(o.clone(), a);
        let mut loss = None;
        for q in qs {
            let l = (q - yt.clone()).square().mean();
            loss = Some(match loss {
                Some(acc) => acc + l,
                None => l,
            });
        }
        let Some(loss) = loss else { return Ok(()) };
        let grads = GradientsParams::from_grads(loss.backward(), &self.critics);
        // Taken out, so the optimiser holds the only reference to the parameters.
        let critics = Critics { q: std::mem::take(&mut self.critics.q) };
        self.critics = self.critic_opt.step(self.cfg.critic_lr, critics, grads);
        self.updates += 1;
        // Actor step (delayed for TD3).
        let actor_now = self.cfg.algo != OffPolicyAlgo::Td3 || self.updates % self.cfg.policy_delay == 0;
        if actor_now {
            let out = self.actor.forward(o.clone());
            match self.cfg.algo {
                OffPolicyAlgo::Sac => {
                    let (m, ls) = Self::sac_head(out, ad);
                    let eps = tensor2(self.normal(b * ad), b, ad, &self.dev);
                    let u = m.clone() + ls.clone().exp() * eps;
                    let logp = tanh_gaussian_log_prob(u.clone(), m, ls);
                    let act = crate::nn::activation::tanh(u);
                    // Frozen critics: the actor loss needs no critic weight gradients.
                    let q = self.critics.clone().no_grad().min(o, act);
                    let lp = to_vec(logp.clone().detach());
                    let loss = (logp.mul_scalar(self.alpha()) - q).mean();
                    let grads = GradientsParams::from_grads(loss.backward(), &self.actor);
                    let actor = self.take_actor();
                    self.actor = self.actor_opt.step(self.cfg.actor_lr, actor, grads);
                    if self.cfg.autotune {
                        // d/d log_alpha of -(log_alpha (log pi + target_entropy)).mean()
                        let target = self.cfg.target_entropy_per_dim * ad as f64;
                        let g = -lp.iter().map(|l| *l as f64 + target).sum::<f64>() / lp.len() as f64;
                        let mut la = self.log_alpha;
                        self.alpha_opt.step(&mut la, g, self.cfg.critic_lr);
                        self.log_alpha = la;
                    }
                }
                _ => {
                    let act = crate::nn::activation::tanh(out);
                    let q = self.critics.clone().no_grad().forward(o, act).swap_remove(0);
                    let loss = q.mean().neg();
                    let grads = GradientsParams::from_grads(loss.backward(), &self.actor);
                    let actor = self.take_actor();
                    self.actor = self.actor_opt.step(self.cfg.actor_lr, actor, grads);
                }
            }
            if self.cfg.algo != OffPolicyAlgo::Sac {
                self.actor_target =
                    polyak(std::mem::replace(&mut self.actor_target, self.actor.valid()), &self.actor, self.cfg.tau);
            }
        }
        if actor_now || self.cfg.algo != OffPolicyAlgo::Td3 {
            self.critics_target =
                polyak(std::mem::replace(&mut self.critics_target, self.critics.valid()), &self.critics, self.cfg.tau);
        }
        self.batch = batch;
        Ok(())
    }

    /// Trains to `total_steps` or until a callback stops.
    pub fn run(&mut self, cb: &mut dyn Callback) -> Result<(), RlError> {
        let (obs0, info) =
            self.env.reset(Some(airis_env::child_seed(self.cfg.seed, airis_env::SeedPurpose::TrainEnv, 0)));
        let mut obs = obs0.to_vec();
        let names = info.scalar_names();
        self.log.metric_names = names.clone();
        let mut acc = EpisodeAccumulator::new(names.len());
        let mut next = vec![0.0; obs.len()];
        let mut clipped = 0usize;
        while self.steps < self.cfg.total_steps {
            let a_norm = self.explore(&obs);
            // DDPG/TD3 clamp mean + noise to [-1, 1]; an entry at the bound was clipped.
            clipped += a_norm.iter().any(|v| v.abs() >= 1.0) as usize;
            let space = self.env.action_space().clone();
            let a_env: Vec<f64> = (0..a_norm.len()).map(|i| rescale(&space, i, a_norm[i])).collect();
            let s = self.env.step(&a_env)?;
            acc.push(s.reward, s.info);
            next.copy_from_slice(s.obs);
            let (r, term, done) = (s.reward, s.terminated, s.done());
            self.buffer.push(&obs, &a_norm, r, &next, term);
            self.steps += 1;
            if done {
                let rec = acc.finish(0, term);
                let ep = EpisodeLog {
                    episode: self.log.episodes.len(),
                    steps: self.steps,
                    env_index: 0,
                    ret: rec.ret,
                    length: rec.length,
                    metrics: rec.metric_means,
                    clipped_frac: std::mem::take(&mut clipped) as f64 / rec.length.max(1) as f64,
                };
                let stop = cb.on_episode(&ep, &self.log.metric_names) == Control::Stop;
                self.log.episodes.push(ep);
                let (o, _) = self.env.reset(None);
                obs.copy_from_slice(o);
                self.ou.fill(0.0);
                if stop {
                    return Ok(());
                }
            } else {
                obs.copy_from_slice(&next);
            }
            if self.steps >= self.cfg.learning_starts {
                self.update()?;
            }
        }
        Ok(())
    }
}

//! PPO (Schulman et al. 2017), as CleanRL's `ppo_continuous_action` and, for
//! recurrent actors, sb3-contrib's `RecurrentPPO`.
//!
//! Implementation details (numbered as CleanRL's list):
//! 1. Vectorised envs (`n_envs`), rollouts of `n_steps` per env.
//! 2. Gaussian policy; actions are sampled unbounded and **clipped** (default) or
//!    tanh-squashed (`squash = "tanh"`) into the action space when sent to the env;
//!    the unbounded sample is stored for the log-prob (see [`crate::ppo::policy::Squash`]).
//!    Or, with `action_bins`, a factorised categorical over evenly spaced values of
//!    each action entry ([`crate::nn::categorical`]; Tang and Agrawal 2020): the bin
//!    indices are stored, and evaluation takes each entry's most probable bin.
//! 3. GAE (`gamma`, `gae_lambda`), see [`crate::ppo::gae`]. A truncated step adds
//!    `gamma V(s_final)` to its reward (SB3), so truncation bootstraps and
//!    termination does not.
//! 4. `epochs` passes over the rollout in shuffled minibatches of `minibatch_size`.
//! 5. Advantage normalisation per minibatch (`norm_adv`).
//! 6. Clipped surrogate `pg_loss = mean(max(-A r, -A clip(r, 1 - eps, 1 + eps)))`.
//! 7. Value loss `0.5 mean((V - R)^2)`, optionally clipped around the old values.
//! 8. Entropy bonus `ent_coef`; total `pg_loss - ent_coef H + vf_coef v_loss`.
//! 9. Adam (epsilon set explicitly: burn's default is 1e-5, PyTorch's 1e-8) with a
//!    **global** gradient-norm clip `max_grad_norm` over all parameters (burn's own
//!    clip is per tensor).
//! 10. Linear learning-rate annealing to 0 (`anneal_lr`).
//! 11. Optional observation and reward normalisation (running statistics).
//! 12. Rollouts run one batched forward of the native network per vector step
//!     ([`kernels::DenseActorCritic::step`]); the truncation bootstrap and GAE's
//!     last value run its critic alone ([`kernels::DenseActorCritic::value_of`]).
//! 13. Recurrent actors: rollouts carry `(h, c)` through the episode, store it per
//!     step, and reset it at episode boundaries; training runs on chunks of
//!     `seq_len` steps per env, starting from the stored state, with the state
//!     zeroed inside a chunk where an episode starts. Minibatches hold
//!     `minibatch_size / seq_len` chunks.
//! 14. Every actor (MLP and recurrent) trains, rolls out, evaluates and is
//!     checkpointed on hand-written kernels ([`kernels`]): forward and truncated
//!     BPTT on gemm, PPO's loss written out once, one Adam; with the `burn`
//!     feature a test checks every gradient against burn's autodiff to 1e-5.
//!
//! The files, in the order of the algorithm: [`config`] (the hyperparameters),
//! [`policy`] (the actor-critic's shape), [`rollout`] and `trainer` (collecting
//! experience), [`gae`] (advantages), `minibatch` and `update` (the gradient
//! steps), [`kernels`] (the actor-critic, its loss and its step), [`normalize`],
//! [`necsa`] (the state-abstraction bonus),
//! `agent` (the trained policy), [`checkpoint`] and `warm_start` (behaviour
//! cloning from demonstrations).

pub(crate) mod agent;
pub mod checkpoint;
pub mod config;
pub mod gae;
pub mod kernels;
#[cfg(feature = "burn")]
pub mod loss;
pub(crate) mod minibatch;
#[cfg(feature = "burn")]
pub mod module;
pub mod necsa;
pub mod normalize;
pub mod policy;
pub mod rollout;
pub(crate) mod trainer;
pub(crate) mod update;
pub(crate) mod warm_start;

pub use agent::Agent;
pub use config::{MAX_ENVS, MAX_ROLLOUT, PPO_CAUSES, PpoConfig};
#[cfg(feature = "burn")]
pub use module::ActorCritic;
pub use necsa::{Necsa, NecsaConfig};
pub use policy::{ActorKind, Squash};
pub use trainer::{Trainer, train};
pub use update::{PpoLearner, UpdateStats};

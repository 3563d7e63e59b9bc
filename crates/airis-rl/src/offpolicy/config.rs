//! An off-policy learner's config: the loop's knobs ([`LoopConfig`], shared by every
//! off-policy algorithm) and the algorithm's own ([`OffPolicyParams`]: [`DdpgConfig`],
//! [`Td3Config`], [`SacConfig`], [`TqcConfig`]), read from and written to one flat
//! table.
//!
//! Implementation details:
//! 1. The TOML and JSON form is flat, as before the split: `learning_starts = 1000`
//!    and `actor_lr = 3e-4` sit side by side under `[learner]`. Each key goes to the
//!    part that names it: a part's keys are those its default serialises to, so they
//!    cannot drift from the struct; a missing key takes that part's default.
//! 2. The flat config of airis 0.1 wrote every off-policy field for every algorithm
//!    (SAC's files held `policy_delay`, never read). Such a key is dropped when it
//!    holds that old default (it never changed a run); any other value is an error
//!    naming the key and the algorithms that read it. An unknown key is an error
//!    naming the allowed ones.

use crate::device::BackendKind;
use crate::error::RlError;
use crate::memory::Estimate;
use airis_validate::{at_least_one, fraction, unit_interval};
use serde::de::DeserializeOwned;
use serde::{Deserialize, Deserializer, Serialize, Serializer};
use serde_json::{Map, Value};

pub use super::ddpg::DdpgConfig;
pub use super::sac::SacConfig;
pub use super::td3::Td3Config;
pub use super::tqc::TqcConfig;

/// The off-policy loop's knobs: budget, warm-up, replay, batch, discount, targets
/// and the training frequency (SB3's `train_freq` and `gradient_steps`). The
/// defaults are rl-zoo's Pendulum-v1 settings for SAC.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LoopConfig {
    /// burn's backend for conversions to burn modules (default `flex`, see
    /// [`crate::device`]); the networks are the hand-written dense nets of
    /// [`super::nets`], on the CPU, whatever it says.
    pub backend: BackendKind,
    /// Seed of init, exploration, sampling and env resets (default 1).
    pub seed: u64,
    /// Env steps, the budget (default 20000).
    pub total_steps: usize,
    /// Uniform-random warm-up steps before learning (default 100).
    pub learning_starts: usize,
    /// Replay capacity, in transitions (default 1000000).
    pub buffer_size: usize,
    /// Minibatch size, in transitions (default 256).
    pub batch_size: usize,
    /// Discount per env step (default 0.98).
    pub gamma: f64,
    /// Polyak coefficient of the target networks (default 0.005).
    pub tau: f64,
    /// Env steps between trainings (default 1): after every `train_freq`-th env step
    /// from `learning_starts` on, [`LoopConfig::gradient_steps`] gradient steps run.
    pub train_freq: usize,
    /// Gradient steps per training (default 1).
    pub gradient_steps: usize,
    /// Env steps per training iteration, the unit at which a run logs its update
    /// metrics and can checkpoint (default 1000).
    pub steps_per_iteration: usize,
}

impl Default for LoopConfig {
    fn default() -> Self {
        Self {
            backend: BackendKind::Flex,
            seed: 1,
            total_steps: 20_000,
            learning_starts: 100,
            buffer_size: 1_000_000,
            batch_size: 256,
            gamma: 0.98,
            tau: 0.005,
            train_freq: 1,
            gradient_steps: 1,
            steps_per_iteration: 1000,
        }
    }
}

impl LoopConfig {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), RlError> {
        self.backend.check()?;
        for (f, v) in [
            ("total_steps", self.total_steps),
            ("buffer_size", self.buffer_size),
            ("batch_size", self.batch_size),
            ("train_freq", self.train_freq),
            ("gradient_steps", self.gradient_steps),
            ("steps_per_iteration", self.steps_per_iteration),
        ] {
            at_least_one(f, v)?;
        }
        unit_interval("gamma", self.gamma)?;
        fraction("tau", self.tau)?;
        for (f, v, max) in [
            ("buffer_size", self.buffer_size, 100_000_000),
            ("batch_size", self.batch_size, 1_000_000),
            ("train_freq", self.train_freq, 1_000_000),
            ("gradient_steps", self.gradient_steps, 10_000),
        ] {
            if v > max {
                return Err(crate::error::cfg_err(f, v, format!("at most {max}")));
            }
        }
        Ok(())
    }

    /// The gradient steps that `steps` env steps make: `gradient_steps` after each
    /// env step `s >= max(learning_starts, 1)` with `s % train_freq == 0`.
    ///
    /// ```
    /// let c = airis_rl::offpolicy::LoopConfig { learning_starts: 10, train_freq: 4, gradient_steps: 2, ..Default::default() };
    /// assert_eq!(c.updates_after(9), 0);
    /// assert_eq!(c.updates_after(12), 2); // step 12
    /// assert_eq!(c.updates_after(20), 6); // steps 12, 16, 20
    /// ```
    pub fn updates_after(&self, steps: usize) -> usize {
        let first = self.learning_starts.max(1);
        if steps < first {
            return 0;
        }
        let f = self.train_freq.max(1);
        (steps / f - (first - 1) / f).saturating_mul(self.gradient_steps)
    }
}

/// One off-policy algorithm's own config: its networks, learning rates and
/// exploration. Implementing it (and [`super::OffPolicyAlgorithm`] for
/// [`OffPolicyParams::Algo`]) is what adding an off-policy algorithm takes.
pub trait OffPolicyParams:
    Clone + std::fmt::Debug + PartialEq + Default + Serialize + DeserializeOwned + Send + Sync + 'static
{
    /// The algorithm these settings are for.
    type Algo: super::OffPolicyAlgorithm<Params = Self> + 'static;
    /// Checks every field.
    fn validate(&self) -> Result<(), RlError>;

    /// Hidden widths of the actor and critics.
    fn hidden(&self) -> &[usize];

    /// The actor's output width for `act_dim` actions (a mean and a log-std per
    /// action for a stochastic actor).
    fn actor_outputs(&self, act_dim: usize) -> usize;

    /// The number of critics and each one's output width.
    fn critics(&self) -> (usize, usize);
}

/// An off-policy learner's config: the loop's part and the algorithm's, as one flat
/// table (the module docs say how it is read).
///
/// ```
/// use airis_rl::offpolicy::{OffPolicyConfig, SacConfig};
/// let c: OffPolicyConfig<SacConfig> = toml::from_str("batch_size = 64\nalpha_init = 0.5").unwrap();
/// assert_eq!((c.run.batch_size, c.algo.alpha_init), (64, 0.5));
/// let e = toml::from_str::<OffPolicyConfig<SacConfig>>("policy_delay = 3").unwrap_err().to_string();
/// assert!(e.contains("`policy_delay`") && e.contains("td3"), "{e}");
/// ```
#[derive(Debug, Clone, PartialEq, Default)]
pub struct OffPolicyConfig<P> {
    /// The loop's knobs.
    pub run: LoopConfig,
    /// The algorithm's own.
    pub algo: P,
}

impl<P: OffPolicyParams> OffPolicyConfig<P> {
    /// Checks every field.
    pub fn validate(&self) -> Result<(), RlError> {
        self.run.validate()?;
        self.algo.validate()
    }

    /// The estimate for this learner (an actor, its critics and every target and
    /// Adam moment) on an env of `obs_dim` observations and `act_dim` actions, or an
    /// error naming the fields when it passes [`crate::memory::MAX_MEMORY_BYTES`].
    ///
    /// ```
    /// use airis_rl::offpolicy::{OffPolicyConfig, SacConfig};
    /// let c = OffPolicyConfig::<SacConfig>::default();
    /// assert!(c.memory_estimate(3, 1).is_ok());
    /// let mut big = c.clone();
    /// (big.algo.hidden, big.run.batch_size) = (vec![16384, 16384], 100_000);
    /// assert!(big.memory_estimate(108, 103).unwrap_err().to_string().contains("batch_size"));
    /// ```
    pub fn memory_estimate(&self, obs_dim: usize, act_dim: usize) -> Result<Estimate, RlError> {
        let (od, ad) = (obs_dim as u64, act_dim as u64);
        let hidden = self.algo.hidden();
        let (n_critics, q_out) = self.algo.critics();
        let actor =
            crate::memory::mlp_params(&crate::memory::widths(obs_dim, hidden, self.algo.actor_outputs(act_dim)));
        let critic = crate::memory::mlp_params(&crate::memory::widths(obs_dim + act_dim, hidden, q_out));
        // Online and target copies, each with gradients and two Adam moments.
        let critics = critic.saturating_mul(2 * n_critics.max(1) as u64);
        let networks = actor.saturating_mul(2).saturating_add(critics).saturating_mul(4 * 4);
        let cap = self.run.buffer_size.min(self.run.total_steps.max(1)) as u64;
        let data = cap.saturating_mul(2 * od + ad + 2).saturating_mul(4);
        let width: u64 = hidden.iter().map(|w| *w as u64).sum::<u64>() + od + 2 * ad + q_out as u64;
        let rows = (self.run.batch_size as u64).saturating_mul(n_critics.max(1) as u64 + 1);
        let activations = rows.saturating_mul(width).saturating_mul(6 * 4);
        Estimate { networks, data, activations }.check("hidden, batch_size, buffer_size")
    }
}

/// The keys of airis 0.1's flat off-policy config with the defaults it wrote, and
/// the algorithms that read each.
const OLD_FLAT: &[(&str, &str, &str)] = &[
    ("exploration_noise", "0.1", "ddpg and td3"),
    ("noise", "\"gaussian\"", "ddpg and td3"),
    ("policy_delay", "2", "td3"),
    ("target_noise", "0.2", "td3"),
    ("noise_clip", "0.5", "td3"),
    ("autotune", "true", "sac and tqc"),
    ("alpha_init", "1.0", "sac and tqc"),
    ("target_entropy_per_dim", "-1.0", "sac and tqc"),
];

/// Whether two JSON values are equal, numbers by value (`1` equals `1.0`).
fn same(a: &Value, b: &Value) -> bool {
    match (a.as_f64(), b.as_f64()) {
        (Some(x), Some(y)) => x == y,
        _ => a == b,
    }
}

/// The keys of a part of the flat table: those its default serialises to.
fn keys_of<T: Default + Serialize>() -> Vec<String> {
    match serde_json::to_value(T::default()) {
        Ok(Value::Object(m)) => m.into_iter().map(|(k, _)| k).collect(),
        _ => Vec::new(),
    }
}

/// Whether `v` holds a null anywhere.
fn has_null(v: &Value) -> bool {
    match v {
        Value::Null => true,
        Value::Array(a) => a.iter().any(has_null),
        Value::Object(m) => m.values().any(has_null),
        _ => false,
    }
}

/// Splits a flat table into the loop's part and the algorithm's.
fn split<P: OffPolicyParams>(map: Map<String, Value>) -> Result<OffPolicyConfig<P>, String> {
    let name = <P::Algo as super::OffPolicyAlgorithm>::NAME;
    let (loop_keys, own_keys) = (keys_of::<LoopConfig>(), keys_of::<P>());
    let (mut run, mut own) = (Map::new(), Map::new());
    for (k, v) in map {
        // TOML has no null: a null here is a NaN or an infinity that the JSON form
        // could not hold. Name the field, never a bare type error.
        if has_null(&v) {
            return Err(format!("invalid `{k}`: must be a finite number (NaN and inf are not allowed)"));
        }
        if loop_keys.contains(&k) {
            run.insert(k, v);
        } else if own_keys.contains(&k) {
            own.insert(k, v);
        } else if let Some((_, old, readers)) = OLD_FLAT.iter().find(|(name, ..)| *name == k) {
            // A default of the old flat shape: it never changed a run.
            if !serde_json::from_str::<Value>(old).is_ok_and(|o| same(&o, &v)) {
                return Err(format!("`{k}` = {v} is not a {name} setting (only {readers} read it): remove it"));
            }
        } else {
            return Err(format!(
                "unknown field `{k}` of {name}: the loop's fields are {}; {name}'s own are {}",
                loop_keys.join(", "),
                own_keys.join(", ")
            ));
        }
    }
    let run = serde_json::from_value(Value::Object(run)).map_err(|e| e.to_string())?;
    let algo = serde_json::from_value(Value::Object(own)).map_err(|e| format!("{name}: {e}"))?;
    Ok(OffPolicyConfig { run, algo })
}

impl<'de, P: OffPolicyParams> Deserialize<'de> for OffPolicyConfig<P> {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        let map = Map::<String, Value>::deserialize(d)?;
        split(map).map_err(serde::de::Error::custom)
    }
}

impl<P: Serialize> Serialize for OffPolicyConfig<P> {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        use serde::ser::Error;
        let mut map = match serde_json::to_value(&self.run).map_err(S::Error::custom)? {
            Value::Object(m) => m,
            _ => return Err(S::Error::custom("the loop config is not a table")),
        };
        match serde_json::to_value(&self.algo).map_err(S::Error::custom)? {
            Value::Object(m) => map.extend(m),
            _ => return Err(S::Error::custom("the algorithm config is not a table")),
        }
        map.serialize(s)
    }
}

/// Checks the learning rates and hidden widths every actor-critic has.
pub(crate) fn check_actor_critic(actor_lr: f64, critic_lr: f64, hidden: &[usize]) -> Result<(), RlError> {
    airis_validate::positive("actor_lr", actor_lr)?;
    airis_validate::positive("critic_lr", critic_lr)?;
    crate::nn::limits::check_hidden(hidden)
}

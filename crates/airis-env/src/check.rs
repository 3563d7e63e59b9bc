//! `check_env`: Gymnasium's env checker, for airis envs.
//!
//! It checks, in order:
//! 1. both spaces are valid boxes (equal bound lengths, no NaN, `low <= high`);
//! 2. reset observations have the space's dimension, are finite and lie in the space;
//! 3. under seeded random actions, every step's observation lies in the space and
//!    every observation, reward and info scalar is finite;
//! 4. two resets with the same seed, followed by the same actions, give identical
//!    observations, rewards and flags (bit for bit);
//! 5. a wrong-length and a NaN action are rejected with an error.

use crate::env::{Env, StepInfo};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Why an env failed [`check_env`].
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
#[non_exhaustive]
pub enum CheckError {
    /// A space is malformed.
    #[error("{0} space is invalid (bounds of unequal length, NaN, or low > high)")]
    BadSpace(&'static str),
    /// An observation is outside its space or has the wrong length.
    #[error("observation at step {step} lies outside the observation space: {obs:?}")]
    ObsOutOfSpace {
        /// Step index (0 = reset).
        step: usize,
        /// The observation.
        obs: Vec<f64>,
    },
    /// A value is NaN or infinite.
    #[error("non-finite {what} at step {step}")]
    NonFinite {
        /// What: observation, reward or an info scalar's name.
        what: String,
        /// Step index.
        step: usize,
    },
    /// Equal seeds gave different trajectories. The usual cause is state that
    /// outlives `reset(Some(seed))`: a normalising wrapper's running statistics
    /// (the second rollout sees statistics the first one updated), a counter, or an
    /// RNG that the seed does not reseed.
    #[error(
        "equal seeds gave different {what} at step {step}: something outlives reset(Some(seed)). \
         A NormalizeObservation wrapper (or any with running statistics) updates them in every rollout, \
         so a stack with one differs from step 0: check the inner env, or set the wrapper's \
         `training = false` first. Otherwise, look for a counter or an RNG that reset does not reseed"
    )]
    NotDeterministic {
        /// What differed.
        what: &'static str,
        /// Step index.
        step: usize,
    },
    /// A bad action was accepted.
    #[error("step accepted a bad action ({0})")]
    AcceptedBadAction(&'static str),
}

/// What [`check_env`] saw.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckReport {
    /// Steps taken per rollout.
    pub steps: usize,
    /// Episodes finished in the first rollout.
    pub episodes: usize,
}

/// One recorded rollout: observations, rewards and flags.
type Trace = (Vec<f64>, Vec<f64>, Vec<(bool, bool)>);

fn rollout<E: Env>(env: &mut E, seed: u64, steps: usize) -> Result<(Trace, usize), CheckError> {
    let obs_space = env.observation_space().clone();
    let act_space = env.action_space().clone();
    let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
    let mut action = vec![0.0; act_space.dim()];
    let (mut obs_log, mut rew_log, mut flag_log) = (Vec::new(), Vec::new(), Vec::new());
    let mut episodes = 0;
    let (obs, info) = env.reset(Some(seed));
    let names = info.scalar_names();
    let mut scalars = vec![0.0; names.len()];
    let check_obs = |step: usize, obs: &[f64]| {
        if obs.iter().any(|v| !v.is_finite()) {
            return Err(CheckError::NonFinite { what: "observation".into(), step });
        }
        if !obs_space.contains(obs) {
            return Err(CheckError::ObsOutOfSpace { step, obs: obs.to_vec() });
        }
        Ok(())
    };
    check_obs(0, obs)?;
    obs_log.extend_from_slice(obs);
    for step in 1..=steps {
        act_space.sample_into(&mut rng, &mut action);
        let s = env.step(&action).map_err(|_| CheckError::AcceptedBadAction("a valid action was rejected"))?;
        check_obs(step, s.obs)?;
        if !s.reward.is_finite() {
            return Err(CheckError::NonFinite { what: "reward".into(), step });
        }
        s.info.scalars(&mut scalars);
        if let Some(k) = scalars.iter().position(|v| !v.is_finite()) {
            return Err(CheckError::NonFinite { what: names[k].clone(), step });
        }
        obs_log.extend_from_slice(s.obs);
        rew_log.push(s.reward);
        flag_log.push((s.terminated, s.truncated));
        if s.terminated || s.truncated {
            episodes += 1;
            let (o, _) = env.reset(None);
            check_obs(step, o)?;
            obs_log.extend_from_slice(o);
        }
    }
    Ok(((obs_log, rew_log, flag_log), episodes))
}

/// Runs the checks of the module docs over `steps` random steps from `seed`.
///
/// ```
/// use airis_env::{Pendulum, check_env};
/// let report = check_env(&mut Pendulum::new(), 0, 500).unwrap();
/// assert_eq!(report.episodes, 2);
/// ```
pub fn check_env<E: Env>(env: &mut E, seed: u64, steps: usize) -> Result<CheckReport, CheckError> {
    if !env.observation_space().is_valid() {
        return Err(CheckError::BadSpace("observation"));
    }
    if !env.action_space().is_valid() {
        return Err(CheckError::BadSpace("action"));
    }
    let (a, episodes) = rollout(env, seed, steps)?;
    let (b, _) = rollout(env, seed, steps)?;
    for (what, eq) in [
        ("observations", a.0.len() == b.0.len() && a.0.iter().zip(&b.0).all(|(x, y)| x.to_bits() == y.to_bits())),
        ("rewards", a.1.iter().zip(&b.1).all(|(x, y)| x.to_bits() == y.to_bits())),
        ("done flags", a.2 == b.2),
    ] {
        if !eq {
            let step = a.1.iter().zip(&b.1).position(|(x, y)| x.to_bits() != y.to_bits()).unwrap_or(0);
            return Err(CheckError::NotDeterministic { what, step });
        }
    }
    let dim = env.action_space().dim();
    env.reset(Some(seed));
    if env.step(&vec![0.0; dim + 1]).is_ok() {
        return Err(CheckError::AcceptedBadAction("wrong length"));
    }
    let mut nan = vec![0.0; dim];
    if let Some(v) = nan.first_mut() {
        *v = f64::NAN;
    }
    if dim > 0 && env.step(&nan).is_ok() {
        return Err(CheckError::AcceptedBadAction("NaN entry"));
    }
    Ok(CheckReport { steps, episodes })
}

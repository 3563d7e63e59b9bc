//! Pendulum-v1, an exact port of Gymnasium's `classic_control/pendulum.py`.
//!
//! Implementation details:
//! 1. State `(theta, theta_dot)`; `theta = 0` is upright.
//! 2. `u = clip(a, -2, 2)`; cost `angle_normalize(theta)^2 + 0.1 theta_dot^2 + 0.001 u^2`
//!    uses the state before the update; reward = -cost.
//! 3. `theta_dot' = clip(theta_dot + (3 g / (2 l) sin(theta) + 3 / (m l^2) u) dt, -8, 8)`,
//!    `theta' = theta + theta_dot' dt`, with g = 10, m = 1, l = 1, dt = 0.05.
//! 4. Observation `(cos theta, sin theta, theta_dot)` in `[-1,-1,-8] x [1,1,8]`.
//! 5. `angle_normalize(x) = ((x + pi) mod 2 pi) - pi`, with Python's floored modulo.
//! 6. Reset draws `theta ~ U[-pi, pi]`, then `theta_dot ~ U[-1, 1]`, from the env's
//!    `ChaCha8Rng` (Gymnasium draws both with one numpy call; only this RNG stream
//!    differs). [`Pendulum::set_state`] sets the state explicitly, so a trace can be
//!    compared step by step with Gymnasium's.
//! 7. The episode truncates after 200 steps (Gymnasium's registered `TimeLimit`),
//!    and never terminates.
//! 8. Gymnasium computes in float64 and returns float32 observations; this port
//!    stays in f64 throughout.

use crate::env::{Env, NoInfo, Step};
use crate::error::{EnvError, check_action};
use crate::snapshot::{Snapshot, state_err};
use crate::space::BoxSpace;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

/// Maximum angular speed, in rad/s.
pub const MAX_SPEED: f64 = 8.0;
/// Maximum torque, in N m.
pub const MAX_TORQUE: f64 = 2.0;

/// `((x + pi) mod 2 pi) - pi` with a floored modulo, as Gymnasium's `angle_normalize`.
pub fn angle_normalize(x: f64) -> f64 {
    let y = x + PI;
    let m = 2.0 * PI;
    (y - m * (y / m).floor()) - PI
}

/// Gymnasium's Pendulum-v1.
///
/// ```
/// use airis_env::{Env, Pendulum};
/// let mut env = Pendulum::new();
/// env.reset(Some(0));
/// env.set_state(0.0, 0.0); // upright and still
/// let s = env.step(&[0.0]).unwrap();
/// assert_eq!(s.reward, 0.0);
/// assert_eq!(s.obs, &[1.0, 0.0, 0.0]);
/// ```
#[derive(Debug, Clone)]
pub struct Pendulum {
    /// Gravity, in m/s^2 (default 10).
    pub g: f64,
    /// Mass, in kg (1).
    pub m: f64,
    /// Length, in m (1).
    pub l: f64,
    /// Time step, in s (0.05).
    pub dt: f64,
    /// Episode length before truncation (200).
    pub max_episode_steps: usize,
    theta: f64,
    theta_dot: f64,
    t: usize,
    obs: [f64; 3],
    rng: ChaCha8Rng,
    obs_space: BoxSpace,
    act_space: BoxSpace,
    started: bool,
}

impl Default for Pendulum {
    fn default() -> Self {
        Self::new()
    }
}

impl Pendulum {
    /// The env with Gymnasium's defaults.
    pub fn new() -> Self {
        Self {
            g: 10.0,
            m: 1.0,
            l: 1.0,
            dt: 0.05,
            max_episode_steps: 200,
            theta: 0.0,
            theta_dot: 0.0,
            t: 0,
            obs: [1.0, 0.0, 0.0],
            rng: ChaCha8Rng::seed_from_u64(0),
            obs_space: BoxSpace::new(vec![-1.0, -1.0, -MAX_SPEED], vec![1.0, 1.0, MAX_SPEED]),
            act_space: BoxSpace::new(vec![-MAX_TORQUE], vec![MAX_TORQUE]),
            started: false,
        }
    }

    /// Sets the internal state `(theta, theta_dot)` (radians, rad/s); returns the observation.
    pub fn set_state(&mut self, theta: f64, theta_dot: f64) -> &[f64] {
        self.theta = theta;
        self.theta_dot = theta_dot;
        self.started = true;
        self.write_obs();
        &self.obs
    }

    /// The internal state `(theta, theta_dot)`.
    pub fn state(&self) -> (f64, f64) {
        (self.theta, self.theta_dot)
    }

    fn write_obs(&mut self) {
        self.obs = [self.theta.cos(), self.theta.sin(), self.theta_dot];
    }
}

impl Env for Pendulum {
    type Info = NoInfo;

    fn observation_space(&self) -> &BoxSpace {
        &self.obs_space
    }

    fn action_space(&self) -> &BoxSpace {
        &self.act_space
    }

    fn reset(&mut self, seed: Option<u64>) -> (&[f64], &NoInfo) {
        if let Some(s) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(s);
        }
        self.theta = self.rng.random_range(-PI..=PI);
        self.theta_dot = self.rng.random_range(-1.0..=1.0);
        self.t = 0;
        self.started = true;
        self.write_obs();
        (&self.obs, &NoInfo)
    }

    fn step(&mut self, action: &[f64]) -> Result<Step<'_, NoInfo>, EnvError> {
        check_action(action, 1)?;
        if !self.started {
            return Err(EnvError::NeedsReset("before the first reset"));
        }
        let u = action[0].clamp(-MAX_TORQUE, MAX_TORQUE);
        let (th, thdot) = (self.theta, self.theta_dot);
        let cost = angle_normalize(th).powi(2) + 0.1 * thdot * thdot + 0.001 * u * u;
        let mut new_thdot =
            thdot + (3.0 * self.g / (2.0 * self.l) * th.sin() + 3.0 / (self.m * self.l * self.l) * u) * self.dt;
        new_thdot = new_thdot.clamp(-MAX_SPEED, MAX_SPEED);
        self.theta = th + new_thdot * self.dt;
        self.theta_dot = new_thdot;
        self.t += 1;
        self.write_obs();
        Ok(Step {
            obs: &self.obs,
            reward: -cost,
            terminated: false,
            truncated: self.t >= self.max_episode_steps,
            info: &NoInfo,
        })
    }
}

/// The dynamic state of a [`Pendulum`] (see [`Snapshot`]).
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct PendulumState {
    /// Angle, in radians (0 is upright).
    pub theta: f64,
    /// Angular velocity, in rad/s.
    pub theta_dot: f64,
    /// Steps done in this episode.
    pub t: usize,
    /// Whether an episode has started.
    pub started: bool,
    /// The RNG (seed, stream and word position).
    pub rng: ChaCha8Rng,
}

impl Snapshot for Pendulum {
    type State = PendulumState;

    fn snapshot(&self) -> PendulumState {
        PendulumState {
            theta: self.theta,
            theta_dot: self.theta_dot,
            t: self.t,
            started: self.started,
            rng: self.rng.clone(),
        }
    }

    fn restore(&mut self, s: &PendulumState) -> Result<(), EnvError> {
        if !(s.theta.is_finite() && s.theta_dot.is_finite()) {
            return Err(state_err("theta/theta_dot", "must be finite"));
        }
        if s.t > self.max_episode_steps {
            return Err(state_err("t", format!("{} is past max_episode_steps {}", s.t, self.max_episode_steps)));
        }
        self.theta = s.theta;
        self.theta_dot = s.theta_dot;
        self.t = s.t;
        self.started = s.started;
        self.rng = s.rng.clone();
        self.write_obs();
        Ok(())
    }
}

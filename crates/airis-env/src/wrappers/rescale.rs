use crate::env::{Env, Step};
use crate::error::{EnvError, check_action};
use crate::space::BoxSpace;

/// Exposes the action space `[low, high]` (default `[-1, 1]^n`), clips actions
/// into it, and maps them affinely onto the inner env's (finite) action space.
///
/// ```
/// use airis_env::{Env, Pendulum, wrappers::RescaleAction};
/// let mut env = RescaleAction::new(Pendulum::new(), -1.0, 1.0).unwrap();
/// env.reset(Some(0));
/// assert_eq!(env.action_space().high, vec![1.0]);
/// env.step(&[5.0]).unwrap(); // clipped to 1, i.e. torque 2
/// ```
#[derive(Debug, Clone)]
pub struct RescaleAction<E> {
    env: E,
    space: BoxSpace,
    buf: Vec<f64>,
}

impl<E: Env> RescaleAction<E> {
    /// Wraps `env` with the action space `[low, high]^n`; the inner space must be finite.
    pub fn new(env: E, low: f64, high: f64) -> Result<Self, EnvError> {
        let inner = env.action_space();
        if !(low.is_finite() && high.is_finite() && low < high) {
            return Err(EnvError::Config {
                field: "low/high".into(),
                reason: format!("[{low}, {high}] must be finite with low < high"),
            });
        }
        if inner.low.iter().chain(&inner.high).any(|v| !v.is_finite()) {
            return Err(EnvError::Config {
                field: "action_space".into(),
                reason: "the inner action space must be finite".into(),
            });
        }
        let n = inner.dim();
        Ok(Self { space: BoxSpace::uniform(n, low, high), buf: vec![0.0; n], env })
    }
}

impl<E: Env> Env for RescaleAction<E> {
    type Info = E::Info;

    fn observation_space(&self) -> &BoxSpace {
        self.env.observation_space()
    }

    fn action_space(&self) -> &BoxSpace {
        &self.space
    }

    fn reset(&mut self, seed: Option<u64>) -> (&[f64], &E::Info) {
        self.env.reset(seed)
    }

    fn step(&mut self, action: &[f64]) -> Result<Step<'_, E::Info>, EnvError> {
        check_action(action, self.space.dim())?;
        let inner = self.env.action_space();
        for (i, (b, &a)) in self.buf.iter_mut().zip(action).enumerate() {
            let (lo, hi) = (self.space.low[i], self.space.high[i]);
            let f = (a.clamp(lo, hi) - lo) / (hi - lo);
            *b = inner.low[i] + f * (inner.high[i] - inner.low[i]);
        }
        self.env.step(&self.buf)
    }
}

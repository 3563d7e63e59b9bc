use crate::env::{Env, Step};
use crate::error::EnvError;
use crate::space::BoxSpace;

/// Truncates episodes after `max_steps` steps (Gymnasium's `TimeLimit`).
///
/// ```
/// use airis_env::{Env, Pendulum, wrappers::TimeLimit};
/// let mut env = TimeLimit::new(Pendulum::new(), 3);
/// env.reset(Some(0));
/// assert!(!env.step(&[0.0]).unwrap().truncated);
/// assert!(!env.step(&[0.0]).unwrap().truncated);
/// assert!(env.step(&[0.0]).unwrap().truncated);
/// ```
#[derive(Debug, Clone)]
pub struct TimeLimit<E> {
    env: E,
    max_steps: usize,
    t: usize,
}

impl<E: Env> TimeLimit<E> {
    /// Wraps `env` with a limit of `max_steps` steps per episode.
    pub fn new(env: E, max_steps: usize) -> Self {
        Self { env, max_steps, t: 0 }
    }

    /// The inner env.
    pub fn inner(&self) -> &E {
        &self.env
    }
}

impl<E: Env> Env for TimeLimit<E> {
    type Info = E::Info;

    fn observation_space(&self) -> &BoxSpace {
        self.env.observation_space()
    }

    fn action_space(&self) -> &BoxSpace {
        self.env.action_space()
    }

    fn reset(&mut self, seed: Option<u64>) -> (&[f64], &E::Info) {
        self.t = 0;
        self.env.reset(seed)
    }

    fn step(&mut self, action: &[f64]) -> Result<Step<'_, E::Info>, EnvError> {
        let mut s = self.env.step(action)?;
        self.t += 1;
        if self.t >= self.max_steps {
            s.truncated = true;
        }
        Ok(s)
    }
}

use crate::env::{Env, Step};
use crate::error::EnvError;
use crate::space::BoxSpace;

/// Records each episode's return and length (Gymnasium's `RecordEpisodeStatistics`).
///
/// ```
/// use airis_env::{Env, Pendulum, wrappers::EpisodeStatistics};
/// let mut env = EpisodeStatistics::new(Pendulum::new());
/// env.reset(Some(0));
/// for _ in 0..200 { env.step(&[0.0]).unwrap(); }
/// let (ret, len) = env.last_episode().unwrap();
/// assert_eq!(len, 200);
/// assert!(ret < 0.0);
/// ```
#[derive(Debug, Clone)]
pub struct EpisodeStatistics<E> {
    env: E,
    ret: f64,
    len: usize,
    last: Option<(f64, usize)>,
    episodes: usize,
}

impl<E: Env> EpisodeStatistics<E> {
    /// Wraps `env`.
    pub fn new(env: E) -> Self {
        Self { env, ret: 0.0, len: 0, last: None, episodes: 0 }
    }

    /// `(return, length)` of the last finished episode.
    pub fn last_episode(&self) -> Option<(f64, usize)> {
        self.last
    }

    /// Number of finished episodes.
    pub fn episodes(&self) -> usize {
        self.episodes
    }
}

impl<E: Env> Env for EpisodeStatistics<E> {
    type Info = E::Info;

    fn observation_space(&self) -> &BoxSpace {
        self.env.observation_space()
    }

    fn action_space(&self) -> &BoxSpace {
        self.env.action_space()
    }

    fn reset(&mut self, seed: Option<u64>) -> (&[f64], &E::Info) {
        self.ret = 0.0;
        self.len = 0;
        self.env.reset(seed)
    }

    fn step(&mut self, action: &[f64]) -> Result<Step<'_, E::Info>, EnvError> {
        let s = self.env.step(action)?;
        self.ret += s.reward;
        self.len += 1;
        if s.terminated || s.truncated {
            self.last = Some((self.ret, self.len));
            self.episodes += 1;
        }
        Ok(s)
    }
}

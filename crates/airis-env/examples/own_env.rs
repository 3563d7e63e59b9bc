//! A researcher's own env, written outside airis's crates, checked by `check_env`
//! (docs/architecture.md, "Recipe: your own env").
//!
//! `Corridor` is a point on a line that must reach a goal: observation (position,
//! goal) in [-1, 1]^2, action a velocity in [-1, 1], reward minus the distance,
//! terminated at the goal, truncated after `horizon` steps. A bad config is an
//! `EnvError::custom` naming the field. The example checks the env, then shows the
//! hint `check_env` gives for a normalised wrapper stack, and the stack passing once
//! its statistics are frozen.
//!
//! ```text
//! cargo run -p airis-env --example own_env
//! ```

use airis_env::wrappers::NormalizeObservation;
use airis_env::{BoxSpace, Env, EnvError, NoInfo, Step, check_env, error::check_action};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A point on [-1, 1] that must reach a goal drawn at each reset.
struct Corridor {
    horizon: usize,
    speed: f64,
    rng: ChaCha8Rng,
    x: f64,
    goal: f64,
    t: usize,
    obs: [f64; 2],
    obs_space: BoxSpace,
    act_space: BoxSpace,
}

impl Corridor {
    /// `horizon` steps of at most `speed` per step (in (0, 1]).
    fn new(horizon: usize, speed: f64) -> Result<Self, EnvError> {
        if horizon == 0 {
            return Err(EnvError::custom("Corridor", "horizon: 0: must be at least 1 step"));
        }
        if !(speed > 0.0 && speed <= 1.0) {
            return Err(EnvError::custom("Corridor", format!("speed: {speed}: must be in (0, 1]")));
        }
        Ok(Self {
            horizon,
            speed,
            rng: ChaCha8Rng::seed_from_u64(0),
            x: 0.0,
            goal: 0.0,
            t: 0,
            obs: [0.0; 2],
            obs_space: BoxSpace::uniform(2, -1.0, 1.0),
            act_space: BoxSpace::uniform(1, -1.0, 1.0),
        })
    }
}

impl Env for Corridor {
    type Info = NoInfo;

    fn observation_space(&self) -> &BoxSpace {
        &self.obs_space
    }

    fn action_space(&self) -> &BoxSpace {
        &self.act_space
    }

    fn reset(&mut self, seed: Option<u64>) -> (&[f64], &NoInfo) {
        // Reseed on Some(seed), continue the stream on None: check_env tests this.
        if let Some(s) = seed {
            self.rng = ChaCha8Rng::seed_from_u64(s);
        }
        self.x = self.rng.random_range(-1.0..=1.0);
        self.goal = self.rng.random_range(-1.0..=1.0);
        self.t = 0;
        self.obs = [self.x, self.goal];
        (&self.obs, &NoInfo)
    }

    fn step(&mut self, action: &[f64]) -> Result<Step<'_, NoInfo>, EnvError> {
        check_action(action, 1)?; // wrong length or NaN: a typed error, as check_env requires
        self.x = (self.x + self.speed * action[0].clamp(-1.0, 1.0)).clamp(-1.0, 1.0);
        self.t += 1;
        self.obs = [self.x, self.goal];
        let d = (self.x - self.goal).abs();
        Ok(Step { obs: &self.obs, reward: -d, terminated: d < 0.05, truncated: self.t >= self.horizon, info: &NoInfo })
    }
}

/// Checks the env, the bad config and the two wrapper stacks (`tests/own_env.rs` runs it).
pub fn main() -> Result<(), Box<dyn std::error::Error>> {
    let report = check_env(&mut Corridor::new(50, 0.1)?, 0, 2000)?;
    println!("Corridor passes check_env: {} steps, {} episodes", report.steps, report.episodes);
    println!("a bad config: {}", Corridor::new(50, 2.0).err().ok_or("speed 2 was accepted")?);
    let mut stack = NormalizeObservation::new(Corridor::new(50, 0.1)?);
    match check_env(&mut stack, 0, 2000) {
        Err(e) => println!("normalised, learning: {e}"),
        Ok(_) => return Err("a normalising stack passed the determinism check".into()),
    }
    stack.training = false;
    check_env(&mut stack, 0, 2000)?;
    println!("normalised, statistics frozen: passes");
    Ok(())
}

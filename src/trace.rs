//! Step-by-step traces of an env as JSON lines, for cross-checking airis against
//! other implementations (the `trace` example is its command line).
//!
//! Format, one JSON object per line:
//! - a **reset line** `{"t": 0, "reset": true, "obs": [...], "info": {...}}` first and
//!   after every episode's end: the start state (for the UAV-IRS env the info holds
//!   the UAV's and the users' positions and the start's line-of-sight flags; its rates
//!   and energy are 0, since no slot has been served yet), so an episode whose first
//!   move is clipped still has a known start;
//! - a **step line** `{"t", "action", "obs", "reward", "terminated", "truncated",
//!   "info"}` per step, `t` counting from 1 within the episode; `action` is the action
//!   as given (the env clips it).
//!
//! Action files: CSV (one action per line, comma-separated; a non-numeric first line
//! is a header; a UTF-8 byte-order mark is dropped) or JSON (an array of arrays).
//! Every error names the row and line; non-finite values are errors.

use airis_env::Env;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use serde::Serialize;
use std::io::Write;
use std::path::Path;

/// Where a trace's actions come from.
#[derive(Debug, Clone, PartialEq)]
pub enum Actions {
    /// Rows read from a file ([`read_actions`]); the trace ends with them.
    Rows(Vec<Vec<f64>>),
    /// All zeros (the UAV hovers; learned phases zero; Pendulum zero torque).
    Zero,
    /// Uniform over the action space, from its own stream
    /// `child_seed(seed, Baseline, 0)`, disjoint from every stream of the env's
    /// episode (so the first action is not the env's start draw).
    Random,
}

#[derive(Serialize)]
struct Line<'a, I: Serialize> {
    t: usize,
    action: &'a [f64],
    obs: &'a [f64],
    reward: f64,
    terminated: bool,
    truncated: bool,
    info: &'a I,
}

/// The line of a reset state (t = 0).
#[derive(Serialize)]
struct ResetLine<'a, I: Serialize> {
    t: usize,
    reset: bool,
    obs: &'a [f64],
    info: &'a I,
}

/// Reads an action file (CSV or JSON) of `dim`-wide actions.
pub fn read_actions(path: &Path, dim: usize) -> Result<Vec<Vec<f64>>, String> {
    let text = airis_validate::read_input_file(path).map_err(|e| format!("--actions {}: {e}", path.display()))?;
    // (file line, values) per action row.
    let rows: Vec<(usize, Vec<f64>)> = if path.extension().is_some_and(|e| e == "json") {
        let rows: Vec<Vec<f64>> = serde_json::from_str(&text)
            .map_err(|e| format!("--actions {}: not a JSON array of arrays of numbers: {e}", path.display()))?;
        rows.into_iter().enumerate().map(|(i, r)| (i + 1, r)).collect()
    } else {
        let mut rows = Vec::new();
        for (i, line) in text.lines().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let parsed: Result<Vec<f64>, _> = line.split(',').map(|v| v.trim().parse::<f64>()).collect();
            match parsed {
                Ok(r) => rows.push((i + 1, r)),
                Err(_) if i == 0 => continue, // header
                Err(e) => return Err(format!("--actions {} line {}: {e}", path.display(), i + 1)),
            }
        }
        rows
    };
    for (k, (line, r)) in rows.iter().enumerate() {
        if r.len() != dim {
            return Err(format!(
                "--actions {} row {} (line {line}) has {} values; the action space has {dim}",
                path.display(),
                k + 1,
                r.len()
            ));
        }
        if let Some(j) = r.iter().position(|v| !v.is_finite()) {
            return Err(format!(
                "--actions {} row {} (line {line}), value {}: {} is not finite",
                path.display(),
                k + 1,
                j + 1,
                r[j]
            ));
        }
    }
    Ok(rows.into_iter().map(|(_, r)| r).collect())
}

fn write_reset<I: Serialize>(out: &mut dyn Write, obs: &[f64], info: &I) -> Result<(), Box<dyn std::error::Error>> {
    serde_json::to_writer(&mut *out, &ResetLine { t: 0, reset: true, obs, info })?;
    out.write_all(b"\n")?;
    Ok(())
}

/// Writes `steps` steps of `env` from a reset with `seed` (resetting after each
/// episode) to `out` as JSON lines; returns the number of steps written.
pub fn trace<E: Env>(
    env: &mut E,
    actions: &Actions,
    steps: usize,
    seed: u64,
    out: &mut dyn Write,
) -> Result<usize, Box<dyn std::error::Error>>
where
    E::Info: Serialize,
{
    let dim = env.action_space().dim();
    let mut rng = ChaCha8Rng::seed_from_u64(airis_env::child_seed(seed, airis_env::SeedPurpose::Baseline, 0));
    let space = env.action_space().clone();
    let mut action = vec![0.0; dim];
    let (obs, info) = env.reset(Some(seed));
    write_reset(out, obs, info)?;
    let mut t_ep = 0;
    let mut done_steps = 0;
    for t in 0..steps {
        match actions {
            Actions::Rows(rows) if t >= rows.len() => break,
            Actions::Rows(rows) => action.copy_from_slice(&rows[t]),
            Actions::Zero => action.fill(0.0),
            Actions::Random => space.sample_into(&mut rng, &mut action),
        }
        let s = env.step(&action).map_err(|e| format!("step {} (action row {}): {e}", t + 1, t + 1))?;
        t_ep += 1;
        done_steps += 1;
        let line = Line {
            t: t_ep,
            action: &action,
            obs: s.obs,
            reward: s.reward,
            terminated: s.terminated,
            truncated: s.truncated,
            info: s.info,
        };
        serde_json::to_writer(&mut *out, &line)?;
        out.write_all(b"\n")?;
        if s.terminated || s.truncated {
            let (obs, info) = env.reset(None);
            write_reset(out, obs, info)?;
            t_ep = 0;
        }
    }
    out.flush()?;
    Ok(done_steps)
}

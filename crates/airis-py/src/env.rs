//! One env, reset and stepped from Python.
//!
//! Implementation details:
//! 1. [`AnyEnv`] is the UAV-IRS env or Pendulum-v1; both keep their own
//!    `ChaCha8Rng`, reseeded by `reset(seed)` and continued by `reset(None)`, exactly
//!    as in Rust, so a Python trajectory equals the `trace` example's bit for bit.
//! 2. Actions arrive as any float sequence or array, are copied into a reused
//!    buffer as `f64`, and are checked by the env (length, finiteness); entries
//!    outside the box are clipped by the env, as in Rust.
//! 3. The info dict of a UAV-IRS step: `t`, `rates_mbps` (per user, Mbit/s),
//!    `rate_sum_mbps`, `energy_j` (J), `violation`, `full_move`, `speed_m_s` (m/s),
//!    `fairness` (Jain's index), `rate_term` (Mbit/s per J), `user_los` (per user),
//!    `source_los`, `uav_m` and `users_m` (m). Pendulum's info is empty.

use crate::config::scenario;
use crate::error::{arg_error, value_error};
use airis_env::{Env, EnvError, Pendulum, Snapshot, UavIrsEnv, UavIrsInfo};
use numpy::{PyArray1, PyArray2};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The envs the package exposes.
#[derive(Debug, Clone)]
pub enum AnyEnv {
    /// The paper's MDP.
    UavIrs(Box<UavIrsEnv>),
    /// Gymnasium's Pendulum-v1, ported.
    Pendulum(Box<Pendulum>),
}

/// What one step returned, copied out of the env's buffers.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Outcome {
    /// The reward.
    pub reward: f64,
    /// Terminated.
    pub terminated: bool,
    /// Truncated by the time limit.
    pub truncated: bool,
}

impl AnyEnv {
    /// Builds the env `kind` ("uav_irs" or "pendulum"); the scenario arguments are
    /// those of [`scenario`].
    pub fn build(
        kind: &str,
        path: Option<&str>,
        users: Option<usize>,
        config: Option<&str>,
        overrides: Option<&str>,
    ) -> PyResult<Self> {
        match kind {
            "uav_irs" => {
                let cfg = scenario(path, users, config, overrides)?;
                Ok(Self::UavIrs(Box::new(UavIrsEnv::new(cfg).map_err(value_error)?)))
            }
            "pendulum" => {
                if path.is_some() || users.is_some() || config.is_some() || overrides.is_some() {
                    return Err(arg_error("config", "Pendulum-v1 takes no scenario config"));
                }
                Ok(Self::Pendulum(Box::new(Pendulum::new())))
            }
            other => Err(arg_error("kind", format!("{other:?}: must be \"uav_irs\" or \"pendulum\""))),
        }
    }

    /// `(low, high)` of the observation space.
    pub fn observation_bounds(&self) -> (&[f64], &[f64]) {
        let s = match self {
            Self::UavIrs(e) => e.observation_space(),
            Self::Pendulum(e) => e.observation_space(),
        };
        (&s.low, &s.high)
    }

    /// `(low, high)` of the action space.
    pub fn action_bounds(&self) -> (&[f64], &[f64]) {
        let s = match self {
            Self::UavIrs(e) => e.action_space(),
            Self::Pendulum(e) => e.action_space(),
        };
        (&s.low, &s.high)
    }

    /// Resets; returns the first observation.
    pub fn reset(&mut self, seed: Option<u64>) -> &[f64] {
        match self {
            Self::UavIrs(e) => e.reset(seed).0,
            Self::Pendulum(e) => e.reset(seed).0,
        }
    }

    /// Steps with `action`, writing the next observation into `obs`.
    pub fn step(&mut self, action: &[f64], obs: &mut [f64]) -> Result<Outcome, EnvError> {
        fn copy<I>(s: airis_env::Step<'_, I>, obs: &mut [f64]) -> Outcome {
            obs.copy_from_slice(s.obs);
            Outcome { reward: s.reward, terminated: s.terminated, truncated: s.truncated }
        }
        match self {
            Self::UavIrs(e) => e.step(action).map(|s| copy(s, obs)),
            Self::Pendulum(e) => e.step(action).map(|s| copy(s, obs)),
        }
    }

    /// The UAV-IRS info of the last reset or step (`None` for Pendulum).
    pub fn uav_info(&self) -> Option<&UavIrsInfo> {
        match self {
            Self::UavIrs(e) => Some(e.info()),
            Self::Pendulum(_) => None,
        }
    }
}

/// The info dict of `info` (see the module docs).
pub fn info_dict<'py>(py: Python<'py>, info: Option<&UavIrsInfo>) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    let Some(i) = info else { return Ok(d) };
    d.set_item("t", i.t)?;
    d.set_item("rates_mbps", PyArray1::from_slice(py, &i.rates_mbps))?;
    d.set_item("rate_sum_mbps", i.rates_mbps.iter().sum::<f64>())?;
    d.set_item("energy_j", i.energy_j)?;
    d.set_item("violation", i.violation)?;
    d.set_item("full_move", i.full_move)?;
    d.set_item("speed_m_s", i.speed_m_s)?;
    d.set_item("fairness", i.fairness)?;
    d.set_item("rate_term", i.rate_term)?;
    d.set_item("user_los", PyArray1::from_slice(py, &i.user_los))?;
    d.set_item("source_los", i.source_los)?;
    d.set_item("uav_m", PyArray1::from_slice(py, &i.uav_m))?;
    let users: Vec<Vec<f64>> = i.users_m.iter().map(|p| p.to_vec()).collect();
    d.set_item("users_m", PyArray2::from_vec2(py, &users).map_err(value_error)?)?;
    Ok(d)
}

/// Reads an action from any float sequence or array into `buf`.
pub fn read_action(action: &Bound<'_, PyAny>, buf: &mut Vec<f64>) -> PyResult<()> {
    buf.clear();
    if let Ok(a) = action.extract::<numpy::PyReadonlyArrayDyn<'_, f64>>() {
        buf.extend(a.as_array().iter());
        return Ok(());
    }
    if let Ok(x) = action.extract::<f64>() {
        buf.push(x);
        return Ok(());
    }
    let v: Vec<f64> = action
        .extract()
        .map_err(|_| arg_error("action", "must be a float sequence or a numpy array of the action space's shape"))?;
    buf.extend(v);
    Ok(())
}

/// Rebuilds an [`EnvCore`] from the text of its `state_json` method (pickle's
/// constructor); a text that does not fit is a `ValueError` naming the field.
#[pyfunction]
#[pyo3(name = "_env_core_from_state")]
pub fn env_core_from_state(json: &str) -> PyResult<EnvCore> {
    #[derive(serde::Deserialize)]
    struct Doc {
        kind: String,
        #[serde(default)]
        config: Option<serde_json::Value>,
        state: serde_json::Value,
    }
    let doc: Doc = serde_json::from_str(json).map_err(|e| arg_error("state", e))?;
    let env = match doc.kind.as_str() {
        "uav_irs" => {
            let cfg: airis_env::UavIrsConfig =
                serde_json::from_value(doc.config.unwrap_or_default()).map_err(|e| arg_error("config", e))?;
            let mut e = UavIrsEnv::new(cfg).map_err(value_error)?;
            let st: airis_env::UavIrsState = serde_json::from_value(doc.state).map_err(|e| arg_error("state", e))?;
            e.restore(&st).map_err(value_error)?;
            AnyEnv::UavIrs(Box::new(e))
        }
        "pendulum" => {
            let mut p = Pendulum::new();
            let st = serde_json::from_value(doc.state).map_err(|e| arg_error("state", e))?;
            p.restore(&st).map_err(value_error)?;
            AnyEnv::Pendulum(Box::new(p))
        }
        other => return Err(arg_error("kind", format!("{other:?}: must be \"uav_irs\" or \"pendulum\""))),
    };
    let obs = vec![0.0; env.observation_bounds().0.len()];
    Ok(EnvCore { env, action: Vec::new(), obs })
}

/// One env for Python: `EnvCore(kind, path=None, users=None, config=None, overrides=None)`.
///
/// `kind` is `"uav_irs"` or `"pendulum"`; `path` a TOML or JSON scenario file;
/// `users` a number of users at the default starts; `config` and `overrides` JSON
/// objects merged on top (see [`crate::config`]).
#[pyclass(module = "airis._airis")]
#[derive(Debug)]
pub struct EnvCore {
    env: AnyEnv,
    action: Vec<f64>,
    obs: Vec<f64>,
}

#[pymethods]
impl EnvCore {
    #[new]
    #[pyo3(signature = (kind, path=None, users=None, config=None, overrides=None))]
    fn new(
        kind: &str,
        path: Option<&str>,
        users: Option<usize>,
        config: Option<&str>,
        overrides: Option<&str>,
    ) -> PyResult<Self> {
        let env = AnyEnv::build(kind, path, users, config, overrides)?;
        let obs = vec![0.0; env.observation_bounds().0.len()];
        Ok(Self { env, action: Vec::new(), obs })
    }

    /// `(low, high)` of the observation space, as float64 arrays.
    fn observation_bounds<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let (lo, hi) = self.env.observation_bounds();
        (PyArray1::from_slice(py, lo), PyArray1::from_slice(py, hi))
    }

    /// `(low, high)` of the action space, as float64 arrays.
    fn action_bounds<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let (lo, hi) = self.env.action_bounds();
        (PyArray1::from_slice(py, lo), PyArray1::from_slice(py, hi))
    }

    /// The city's geometry as JSON text (`None` for Pendulum): `size_m` (the area,
    /// metres), `boxes` (`{"min", "max"}`), `prisms` (`{"outer", "holes", "base_m",
    /// "roof_m"}`) and `streets` (a real district's street edges, `[[x0, y0], [x1,
    /// y1]]`; empty on the street grid, whose roads are `road_x_m`, `road_y_m`).
    fn city_json(&self) -> Option<String> {
        let AnyEnv::UavIrs(e) = &self.env else { return None };
        let city = e.city();
        let streets: Vec<[[f64; 2]; 2]> = city
            .roads()
            .graph()
            .map(|g| {
                let n = g.nodes();
                g.edges().map(|(a, b)| [[n[a].x, n[a].y], [n[b].x, n[b].y]]).collect()
            })
            .unwrap_or_default();
        let doc = serde_json::json!({
            "size_m": [city.config().size_x_m, city.config().size_y_m],
            "boxes": city.buildings(),
            "prisms": city.prisms(),
            "streets": streets,
            "road_x_m": city.roads().road_x(),
            "road_y_m": city.roads().road_y(),
        });
        serde_json::to_string(&doc).ok()
    }

    /// The scenario config as JSON text, every field, the defaults included (`None`
    /// for Pendulum; [`crate::config::full_config`]).
    fn config_json(&self) -> Option<String> {
        match &self.env {
            AnyEnv::UavIrs(e) => serde_json::to_string(&crate::config::full_config(e.config())).ok(),
            AnyEnv::Pendulum(_) => None,
        }
    }

    /// Line of sight of the segments `a[k] -> b[k]` (`[K, 3]` each, metres) through
    /// the city's buildings, by the env's own index (`airis_geom::LineOfSight`, exact
    /// for boxes and prisms): `true` where the segment is clear. The GIL is released
    /// while the batch runs.
    fn line_of_sight<'py>(
        &self,
        py: Python<'py>,
        a: numpy::PyReadonlyArray2<'py, f64>,
        b: numpy::PyReadonlyArray2<'py, f64>,
    ) -> PyResult<Bound<'py, PyArray1<bool>>> {
        let AnyEnv::UavIrs(e) = &self.env else { return Err(arg_error("env", "Pendulum-v1 has no city")) };
        let (a, b) = (crate::physics::points(&a, "a")?, crate::physics::points(&b, "b")?);
        crate::physics::same_rows(a.len(), &[("b", b.len())])?;
        let los = e.city().los();
        let clear: Vec<bool> = py.detach(|| a.iter().zip(&b).map(|(p, q)| !los.is_blocked(p, q)).collect());
        Ok(PyArray1::from_vec(py, clear))
    }

    /// The env as JSON text, everything needed to rebuild it exactly: its kind, its
    /// scenario and its state (positions, the RNG streams, the fading, the slot).
    fn state_json(&self) -> PyResult<String> {
        let doc = match &self.env {
            AnyEnv::UavIrs(e) => serde_json::json!({"kind": "uav_irs", "config": e.config(), "state": e.snapshot()}),
            AnyEnv::Pendulum(p) => serde_json::json!({"kind": "pendulum", "state": p.snapshot()}),
        };
        serde_json::to_string(&doc).map_err(value_error)
    }

    /// Pickle (and `copy.deepcopy`): rebuilt by [`env_core_from_state`] from
    /// [`EnvCore::state_json`], so the copy continues exactly where this env is.
    fn __reduce__<'py>(&self, py: Python<'py>) -> PyResult<(Bound<'py, PyAny>, (String,))> {
        let rebuild = py.import("airis._airis")?.getattr("_env_core_from_state")?;
        Ok((rebuild, (self.state_json()?,)))
    }

    /// Pendulum's internal state `(theta, theta_dot)`, in rad and rad/s.
    fn pendulum_state(&self) -> PyResult<(f64, f64)> {
        match &self.env {
            AnyEnv::Pendulum(p) => Ok(p.state()),
            AnyEnv::UavIrs(_) => Err(arg_error("pendulum_state", "only for the Pendulum env")),
        }
    }

    /// Sets Pendulum's state (rad, rad/s); returns the observation.
    fn set_pendulum_state<'py>(
        &mut self,
        py: Python<'py>,
        theta: f64,
        theta_dot: f64,
    ) -> PyResult<Bound<'py, PyArray1<f64>>> {
        match &mut self.env {
            AnyEnv::Pendulum(p) => Ok(PyArray1::from_slice(py, p.set_state(theta, theta_dot))),
            AnyEnv::UavIrs(_) => Err(arg_error("set_pendulum_state", "only for the Pendulum env")),
        }
    }

    /// `reset(seed=None) -> (obs, info)`.
    #[pyo3(signature = (seed=None))]
    fn reset<'py>(
        &mut self,
        py: Python<'py>,
        seed: Option<u64>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyDict>)> {
        let obs = PyArray1::from_slice(py, self.env.reset(seed));
        Ok((obs, info_dict(py, self.env.uav_info())?))
    }

    /// `step(action) -> (obs, reward, terminated, truncated, info)`.
    #[allow(clippy::type_complexity)]
    fn step<'py>(
        &mut self,
        py: Python<'py>,
        action: &Bound<'py, PyAny>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64, bool, bool, Bound<'py, PyDict>)> {
        read_action(action, &mut self.action)?;
        let out = self.env.step(&self.action, &mut self.obs).map_err(value_error)?;
        let info = info_dict(py, self.env.uav_info())?;
        Ok((PyArray1::from_slice(py, &self.obs), out.reward, out.terminated, out.truncated, info))
    }
}

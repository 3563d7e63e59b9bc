//! N envs stepped in Rust, written into numpy arrays.
//!
//! Implementation details:
//! 1. N copies of one env ([`AnyEnv`]), each with its own RNG; `reset(seeds)` takes
//!    one optional seed per copy (the Python side gives `seed + i`, as Gymnasium's
//!    `SyncVectorEnv`).
//! 2. `step` reads the `[N, A]` actions, releases the GIL, steps every copy and
//!    writes the observations `[N, O]`, rewards, termination and truncation flags
//!    into the caller's arrays. It allocates nothing.
//! 3. Autoreset, as Gymnasium 1.x:
//!    - `next_step` (Gymnasium's default): a copy whose episode ended returns its
//!      final observation; on the next `step` it is reset instead of stepped (its
//!      action is ignored) and returns reward 0, not terminated, not truncated.
//!    - `same_step`: a copy whose episode ended is reset at once; the returned
//!      observation is the reset one and the final observation is written to
//!      `final_obs`, flagged in `ended`; the final step's info is kept apart
//!      (`final_infos`), as Gymnasium's `final_info`.
//! 4. Infos of the UAV-IRS env are kept as arrays (`[N]` or `[N, U]`), the info of
//!    each copy's last step or reset, for Gymnasium's vector info dict.

use crate::env::AnyEnv;
use crate::error::{arg_error, value_error};
use numpy::{PyArray1, PyArrayMethods, PyReadonlyArray2, PyReadwriteArray1, PyReadwriteArray2, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Gymnasium's autoreset modes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Autoreset {
    /// Reset on the step after the episode's end.
    NextStep,
    /// Reset in the step that ends the episode; keep its final observation.
    SameStep,
}

/// The per-copy info arrays of the UAV-IRS env.
#[derive(Debug, Clone, Default)]
struct InfoArrays {
    users: usize,
    rates_mbps: Vec<f64>,
    user_los: Vec<bool>,
    energy_j: Vec<f64>,
    violation: Vec<bool>,
    fairness: Vec<f64>,
    source_los: Vec<bool>,
    speed_m_s: Vec<f64>,
    rate_term: Vec<f64>,
    uav_m: Vec<f64>,
}

impl InfoArrays {
    fn new(n: usize, users: usize) -> Self {
        Self {
            users,
            rates_mbps: vec![0.0; n * users],
            user_los: vec![false; n * users],
            energy_j: vec![0.0; n],
            violation: vec![false; n],
            fairness: vec![0.0; n],
            source_los: vec![false; n],
            speed_m_s: vec![0.0; n],
            rate_term: vec![0.0; n],
            uav_m: vec![0.0; n * 3],
        }
    }

    fn write(&mut self, i: usize, env: &AnyEnv) {
        let Some(info) = env.uav_info() else { return };
        let u = self.users;
        self.rates_mbps[i * u..(i + 1) * u].copy_from_slice(&info.rates_mbps);
        self.user_los[i * u..(i + 1) * u].copy_from_slice(&info.user_los);
        self.energy_j[i] = info.energy_j;
        self.violation[i] = info.violation;
        self.fairness[i] = info.fairness;
        self.source_los[i] = info.source_los;
        self.speed_m_s[i] = info.speed_m_s;
        self.rate_term[i] = info.rate_term;
        self.uav_m[i * 3..(i + 1) * 3].copy_from_slice(&info.uav_m);
    }
}

/// N copies of one env: `VectorCore(kind, n, path=None, users=None, config=None,
/// overrides=None, autoreset="next_step")`.
#[pyclass(module = "airis._airis")]
#[derive(Debug)]
pub struct VectorCore {
    envs: Vec<AnyEnv>,
    mode: Autoreset,
    obs_dim: usize,
    act_dim: usize,
    pending_reset: Vec<bool>,
    info: InfoArrays,
    final_info: InfoArrays,
}

/// Borrows a writable 1-D array of length `n` as a slice.
fn slice_mut<'a, T: numpy::Element>(
    a: &'a mut PyReadwriteArray1<'_, T>,
    n: usize,
    field: &str,
) -> PyResult<&'a mut [T]> {
    let s = a.as_slice_mut().map_err(|_| arg_error(field, "must be a contiguous array"))?;
    if s.len() != n {
        return Err(arg_error(field, format!("has {} entries, expected {n}", s.len())));
    }
    Ok(s)
}

/// Borrows a writable 2-D array of shape `[n, d]` as a slice.
fn slice2_mut<'a>(a: &'a mut PyReadwriteArray2<'_, f64>, n: usize, d: usize, field: &str) -> PyResult<&'a mut [f64]> {
    if a.shape() != [n, d] {
        return Err(arg_error(field, format!("has shape {:?}, expected [{n}, {d}]", a.shape())));
    }
    a.as_slice_mut().map_err(|_| arg_error(field, "must be a C-contiguous float64 array"))
}

#[pymethods]
impl VectorCore {
    #[new]
    #[pyo3(signature = (kind, n, path=None, users=None, config=None, overrides=None, autoreset="next_step"))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        kind: &str,
        n: usize,
        path: Option<&str>,
        users: Option<usize>,
        config: Option<&str>,
        overrides: Option<&str>,
        autoreset: &str,
    ) -> PyResult<Self> {
        if n == 0 || n > 65_536 {
            return Err(arg_error("num_envs", format!("{n}: must be 1 to 65536")));
        }
        let mode = match autoreset {
            "next_step" => Autoreset::NextStep,
            "same_step" => Autoreset::SameStep,
            other => {
                return Err(arg_error("autoreset_mode", format!("{other:?}: must be \"next_step\" or \"same_step\"")));
            }
        };
        let first = AnyEnv::build(kind, path, users, config, overrides)?;
        let obs_dim = first.observation_bounds().0.len();
        let act_dim = first.action_bounds().0.len();
        let n_users = first.uav_info().map_or(0, |i| i.rates_mbps.len());
        Ok(Self {
            envs: vec![first; n],
            mode,
            obs_dim,
            act_dim,
            pending_reset: vec![false; n],
            info: InfoArrays::new(n, n_users),
            final_info: InfoArrays::new(n, n_users),
        })
    }

    /// Number of copies N.
    #[getter]
    fn num_envs(&self) -> usize {
        self.envs.len()
    }

    /// `(low, high)` of one copy's observation space.
    fn observation_bounds<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let (lo, hi) = self.envs[0].observation_bounds();
        (PyArray1::from_slice(py, lo), PyArray1::from_slice(py, hi))
    }

    /// `(low, high)` of one copy's action space.
    fn action_bounds<'py>(&self, py: Python<'py>) -> (Bound<'py, PyArray1<f64>>, Bound<'py, PyArray1<f64>>) {
        let (lo, hi) = self.envs[0].action_bounds();
        (PyArray1::from_slice(py, lo), PyArray1::from_slice(py, hi))
    }

    /// Resets every copy, copy `i` with `seeds[i]` (None continues its stream), and
    /// writes the observations into `obs` (`[N, O]`).
    fn reset(&mut self, seeds: Vec<Option<u64>>, mut obs: PyReadwriteArray2<'_, f64>) -> PyResult<()> {
        let (n, od) = (self.envs.len(), self.obs_dim);
        if seeds.len() != n {
            return Err(arg_error("seed", format!("{} seeds given for {n} envs", seeds.len())));
        }
        let obs = slice2_mut(&mut obs, n, od, "obs")?;
        for (i, (e, s)) in self.envs.iter_mut().zip(seeds).enumerate() {
            obs[i * od..(i + 1) * od].copy_from_slice(e.reset(s));
            self.info.write(i, e);
        }
        self.pending_reset.fill(false);
        Ok(())
    }

    /// Steps every copy (see the module docs) and writes into the arrays; with
    /// `same_step` autoreset, `final_obs` (`[N, O]`) receives the final observations
    /// and `ended` (`[N]`) flags the copies that were reset.
    #[allow(clippy::too_many_arguments)]
    fn step(
        &mut self,
        py: Python<'_>,
        actions: PyReadonlyArray2<'_, f64>,
        mut obs: PyReadwriteArray2<'_, f64>,
        mut rewards: PyReadwriteArray1<'_, f64>,
        mut terminated: PyReadwriteArray1<'_, bool>,
        mut truncated: PyReadwriteArray1<'_, bool>,
        mut final_obs: PyReadwriteArray2<'_, f64>,
        mut ended: PyReadwriteArray1<'_, bool>,
    ) -> PyResult<()> {
        let (n, od, ad) = (self.envs.len(), self.obs_dim, self.act_dim);
        if actions.shape() != [n, ad] {
            return Err(arg_error("actions", format!("has shape {:?}, expected [{n}, {ad}]", actions.shape())));
        }
        let act = actions.as_slice().map_err(|_| arg_error("actions", "must be a C-contiguous float64 array"))?;
        // Every action is checked before any copy steps, so a bad one leaves all
        // copies where they were.
        if let Some(k) = act.iter().position(|a| !a.is_finite()) {
            return Err(value_error(format!("env {}: action[{}] = {} is not finite", k / ad, k % ad, act[k])));
        }
        let obs = slice2_mut(&mut obs, n, od, "obs")?;
        let final_obs = slice2_mut(&mut final_obs, n, od, "final_obs")?;
        let rew = slice_mut(&mut rewards, n, "rewards")?;
        let term = slice_mut(&mut terminated, n, "terminated")?;
        let trunc = slice_mut(&mut truncated, n, "truncated")?;
        let ended = slice_mut(&mut ended, n, "ended")?;
        let (envs, pending, mode) = (&mut self.envs, &mut self.pending_reset, self.mode);
        let (info, final_info) = (&mut self.info, &mut self.final_info);
        py.detach(move || {
            for (i, e) in envs.iter_mut().enumerate() {
                let o = &mut obs[i * od..(i + 1) * od];
                ended[i] = false;
                if pending[i] {
                    pending[i] = false;
                    o.copy_from_slice(e.reset(None));
                    (rew[i], term[i], trunc[i]) = (0.0, false, false);
                    info.write(i, e);
                    continue;
                }
                let out = e.step(&act[i * ad..(i + 1) * ad], o).map_err(|err| (i, err))?;
                (rew[i], term[i], trunc[i]) = (out.reward, out.terminated, out.truncated);
                info.write(i, e);
                if out.terminated || out.truncated {
                    match mode {
                        Autoreset::NextStep => pending[i] = true,
                        Autoreset::SameStep => {
                            final_obs[i * od..(i + 1) * od].copy_from_slice(o);
                            final_info.write(i, e);
                            o.copy_from_slice(e.reset(None));
                            info.write(i, e);
                            ended[i] = true;
                        }
                    }
                }
            }
            Ok(())
        })
        .map_err(|(i, err)| value_error(format!("env {i}: {err}")))
    }

    /// The UAV-IRS info arrays of each copy's last step or reset (empty for Pendulum):
    /// `rates_mbps` and `user_los` `[N, U]`; `energy_j`, `violation`, `fairness`,
    /// `source_los`, `speed_m_s` and `rate_term` `[N]`; `uav_m` `[N, 3]`.
    fn infos<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        info_dict(py, &self.info, self.envs.len())
    }

    /// The same arrays for the final steps of the copies that `same_step` autoreset
    /// reset in the last step (the other rows are stale).
    fn final_infos<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        info_dict(py, &self.final_info, self.envs.len())
    }
}

/// The dict of info arrays (see `VectorCore.infos`).
fn info_dict<'py>(py: Python<'py>, i: &InfoArrays, n: usize) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    if i.users == 0 {
        return Ok(d);
    }
    let u = i.users;
    d.set_item("rates_mbps", PyArray1::from_slice(py, &i.rates_mbps).reshape([n, u])?)?;
    d.set_item("user_los", PyArray1::from_slice(py, &i.user_los).reshape([n, u])?)?;
    for (k, v) in
        [("energy_j", &i.energy_j), ("fairness", &i.fairness), ("speed_m_s", &i.speed_m_s), ("rate_term", &i.rate_term)]
    {
        d.set_item(k, PyArray1::from_slice(py, v))?;
    }
    for (k, v) in [("violation", &i.violation), ("source_los", &i.source_los)] {
        d.set_item(k, PyArray1::from_slice(py, v))?;
    }
    d.set_item("uav_m", PyArray1::from_slice(py, &i.uav_m).reshape([n, 3])?)?;
    Ok(d)
}

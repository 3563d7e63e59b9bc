//! The channel and energy models on numpy arrays, for users who want the model
//! without the MDP. The Python wrappers (`airis.physics`) broadcast their arguments
//! to the `[K, 3]` and `[K, M]` shapes these functions take.
//!
//! Implementation details (`docs/model.md`; paper equation numbers):
//! 1. `steering_vectors`: the UPA steering vector `[a(u)]_i = exp(j 2 pi (l/lambda)
//!    (m_c u_y + m_r u_z))` towards each unit direction `u` (Eqs. 1-2, C3);
//!    directions are normalised here, and a zero one is an error.
//! 2. `links`: the IRS-node channel vector with the config's path loss and fading
//!    (Eqs. 1-2 with model.md's C1-C2); fading is drawn from
//!    `ChaCha8Rng::seed_from_u64(seed)`, link after link; a hop the path-loss model
//!    rules out is all zeros.
//! 3. `phase_control`: the phases that the env would set (geometric, paper Eq. 15
//!    as corrected; or CSI-optimal), per (source, IRS, user) triple, in radians, on
//!    the config's IRS hardware (`irs`: rounded to its levels; aligned to estimates
//!    whose errors are drawn from `ChaCha8Rng::seed_from_u64(child_seed(seed,
//!    CsiError, 0))`; refined for the practical amplitude when asked).
//! 4. `cascaded_gain`: `c = g^T diag(beta(omega) exp(j omega)) h` (Eq. 3, with the
//!    hardware's amplitude `beta`, 1 on the ideal surface); `rates_bps`:
//!    `B log2(1 + P |c|^2 / (B sigma^2))` (Eqs. 4-5), 0 when a hop is absent; given
//!    phases are realised on the hardware (rounded, then the amplitude);
//!    `reflection` returns that diagonal.
//! 5. `propulsion_power`: the rotary-wing power `P(v_h, v_v)` of Zeng et al. 2019
//!    (paper Eq. 9, with the vertical term of model.md), in watts.

use crate::config::merge;
use crate::error::{arg_error, value_error};
use airis_channel::{ChannelConfig, ChannelModel, Link, PhaseControl, PhaseShifts, cascaded_gain};
use airis_energy::{PropulsionConfig, PropulsionModel};
use airis_geom::{Point3, Vector3};
use num_complex::Complex64;
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::prelude::*;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// Registers the physics functions on the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(steering_vectors, m)?)?;
    m.add_function(wrap_pyfunction!(links, m)?)?;
    m.add_function(wrap_pyfunction!(phase_control, m)?)?;
    m.add_function(wrap_pyfunction!(cascaded_gains, m)?)?;
    m.add_function(wrap_pyfunction!(reflection, m)?)?;
    m.add_function(wrap_pyfunction!(rates_bps, m)?)?;
    m.add_function(wrap_pyfunction!(propulsion_power, m)?)?;
    Ok(())
}

/// A model from the defaults merged with the JSON object `json`, validated.
fn from_json<T: serde::Serialize + serde::de::DeserializeOwned + Default>(
    json: Option<&str>,
    what: &str,
) -> PyResult<T> {
    let mut doc = serde_json::to_value(T::default()).map_err(value_error)?;
    if let Some(j) = json {
        let over: serde_json::Value =
            serde_json::from_str(j).map_err(|e| arg_error(what, format!("not valid JSON: {e}")))?;
        merge(&mut doc, over);
    }
    serde_json::from_value(doc).map_err(|e| arg_error(what, e))
}

/// The channel model of `json` (a partial `ChannelConfig`).
fn channel(json: Option<&str>) -> PyResult<ChannelModel> {
    ChannelModel::new(from_json::<ChannelConfig>(json, "channel")?).map_err(value_error)
}

/// The rows of a `[K, 3]` array as points, checked finite.
pub(crate) fn points(a: &PyReadonlyArray2<'_, f64>, field: &str) -> PyResult<Vec<Point3>> {
    let v = a.as_array();
    if v.ncols() != 3 {
        return Err(arg_error(field, format!("has shape {:?}, expected [K, 3] (metres)", v.shape())));
    }
    v.rows()
        .into_iter()
        .enumerate()
        .map(|(k, r)| {
            if r.iter().all(|x| x.is_finite()) {
                Ok(Point3::new(r[0], r[1], r[2]))
            } else {
                Err(arg_error(&format!("{field}[{k}]"), "every coordinate must be finite"))
            }
        })
        .collect()
}

/// Checks that every array has `k` rows.
pub(crate) fn same_rows(k: usize, others: &[(&str, usize)]) -> PyResult<()> {
    for (f, n) in others {
        if *n != k {
            return Err(arg_error(f, format!("has {n} rows, expected {k} (one per link)")));
        }
    }
    Ok(())
}

/// `[K, M]` complex array from row vectors.
fn complex_rows<'py>(py: Python<'py>, rows: &[Vec<Complex64>], m: usize) -> PyResult<Bound<'py, PyArray2<Complex64>>> {
    let flat: Vec<Complex64> = rows.iter().flatten().copied().collect();
    PyArray1::from_vec(py, flat).reshape([rows.len(), m])
}

/// Steering vectors `[K, M]` towards the directions `[K, 3]` (IRS to node).
#[pyfunction]
#[pyo3(signature = (directions, channel_json=None))]
fn steering_vectors<'py>(
    py: Python<'py>,
    directions: PyReadonlyArray2<'py, f64>,
    channel_json: Option<&str>,
) -> PyResult<Bound<'py, PyArray2<Complex64>>> {
    let model = channel(channel_json)?;
    let m = model.elements();
    let mut out = Vec::new();
    for (k, p) in points(&directions, "directions")?.iter().enumerate() {
        let u = Vector3::new(p.x, p.y, p.z);
        let n = u.norm();
        if n <= 0.0 {
            return Err(arg_error(&format!("directions[{k}]"), "must be a non-zero vector"));
        }
        let mut a = vec![Complex64::new(0.0, 0.0); m];
        model.upa().steering(&(u / n), &mut a);
        out.push(a);
    }
    complex_rows(py, &out, m)
}

/// The links between the IRS positions `irs` and the nodes `nodes` (both `[K, 3]`,
/// m), with line of sight `los` (`[K]`).
fn build_links(
    model: &ChannelModel,
    irs: &[Point3],
    nodes: &[Point3],
    los: &[bool],
    rng: &mut ChaCha8Rng,
) -> PyResult<Vec<Link>> {
    same_rows(irs.len(), &[("nodes", nodes.len()), ("los", los.len())])?;
    let mut out = Vec::with_capacity(irs.len());
    for k in 0..irs.len() {
        if irs[k] == nodes[k] {
            return Err(arg_error(&format!("nodes[{k}]"), "coincides with the IRS (the distance must be > 0)"));
        }
        let mut l = model.link();
        model.update_link(&mut l, &irs[k], &nodes[k], los[k], rng);
        out.push(l);
    }
    Ok(out)
}

/// Channel vectors `[K, M]` of the hops `irs[k] -> nodes[k]`.
#[pyfunction]
#[pyo3(signature = (irs, nodes, los, channel_json=None, seed=0))]
fn links<'py>(
    py: Python<'py>,
    irs: PyReadonlyArray2<'py, f64>,
    nodes: PyReadonlyArray2<'py, f64>,
    los: Vec<bool>,
    channel_json: Option<&str>,
    seed: u64,
) -> PyResult<Bound<'py, PyArray2<Complex64>>> {
    let model = channel(channel_json)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let ls = build_links(&model, &points(&irs, "irs")?, &points(&nodes, "nodes")?, &los, &mut rng)?;
    let rows: Vec<Vec<Complex64>> = ls.iter().map(|l| l.channel().to_vec()).collect();
    complex_rows(py, &rows, model.elements())
}

/// Parses a phase-control name.
fn control(mode: &str) -> PyResult<PhaseControl> {
    match mode {
        "geometric" => Ok(PhaseControl::Geometric),
        "csi_optimal" => Ok(PhaseControl::CsiOptimal),
        "zero" => Ok(PhaseControl::Zero),
        other => Err(arg_error("mode", format!("{other:?}: must be \"geometric\", \"csi_optimal\" or \"zero\""))),
    }
}

/// The source, IRS and user triples as links `g` (IRS-source) and `h` (IRS-user),
/// with the line of sight `los = (source hops, user hops)` (both in view when
/// `None`), fading from `seed`.
fn cascades(
    model: &ChannelModel,
    source: &PyReadonlyArray2<'_, f64>,
    irs: &PyReadonlyArray2<'_, f64>,
    users: &PyReadonlyArray2<'_, f64>,
    los: Option<(&[bool], &[bool])>,
    seed: u64,
) -> PyResult<(Vec<Link>, Vec<Link>)> {
    let (s, i, u) = (points(source, "source")?, points(irs, "irs")?, points(users, "users")?);
    same_rows(i.len(), &[("source", s.len()), ("users", u.len())])?;
    let all = vec![true; i.len()];
    let (los_g, los_h) = los.unwrap_or((&all, &all));
    same_rows(i.len(), &[("source_los", los_g.len()), ("user_los", los_h.len())])?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut g = Vec::with_capacity(i.len());
    let mut h = Vec::with_capacity(i.len());
    for k in 0..i.len() {
        g.extend(build_links(model, &i[k..=k], &s[k..=k], &los_g[k..=k], &mut rng)?);
        h.extend(build_links(model, &i[k..=k], &u[k..=k], &los_h[k..=k], &mut rng)?);
    }
    Ok((g, h))
}

/// The phases `[K, M]` (radians) that `mode` sets for each (source, IRS, user)
/// triple (`[K, 3]` each, m), both hops in line of sight.
#[pyfunction]
#[pyo3(signature = (source, irs, users, mode="geometric", channel_json=None, seed=0))]
fn phase_control<'py>(
    py: Python<'py>,
    source: PyReadonlyArray2<'py, f64>,
    irs: PyReadonlyArray2<'py, f64>,
    users: PyReadonlyArray2<'py, f64>,
    mode: &str,
    channel_json: Option<&str>,
    seed: u64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let model = channel(channel_json)?;
    let c = control(mode)?;
    let (g, h) = cascades(&model, &source, &irs, &users, None, seed)?;
    let (mut rng, mut csi) = rngs(seed);
    let mut theta = model.phases();
    let mut flat = Vec::with_capacity(g.len() * model.elements());
    for (gk, hk) in g.iter().zip(&h) {
        model.set_phases(&mut theta, c, gk, hk, &mut rng, &mut csi);
        flat.extend_from_slice(theta.angles());
    }
    PyArray1::from_vec(py, flat).reshape([g.len(), model.elements()])
}

/// The random-phase stream and the CSI-error stream of `seed` (module docs, item 3).
fn rngs(seed: u64) -> (ChaCha8Rng, ChaCha8Rng) {
    let csi = airis_env::child_seed(seed, airis_env::SeedPurpose::CsiError, 0);
    (ChaCha8Rng::seed_from_u64(seed), ChaCha8Rng::seed_from_u64(csi))
}

/// The diagonal entries `beta(omega) exp(j omega)` `[K, M]` of the phases `[K, M]`
/// (radians) on the IRS hardware of `channel_json` (rounded to its levels first).
#[pyfunction]
#[pyo3(signature = (phases, channel_json=None))]
fn reflection<'py>(
    py: Python<'py>,
    phases: PyReadonlyArray2<'py, f64>,
    channel_json: Option<&str>,
) -> PyResult<Bound<'py, PyArray2<Complex64>>> {
    let model = channel(channel_json)?;
    let m = phases.as_array().ncols();
    let rows: Vec<Vec<Complex64>> = phase_rows(&phases, m, &model)?.iter().map(|p| p.unit().to_vec()).collect();
    complex_rows(py, &rows, m)
}

/// The phase angles `[K, M]` realised on `model`'s IRS hardware.
fn phase_rows(phases: &PyReadonlyArray2<'_, f64>, m: usize, model: &ChannelModel) -> PyResult<Vec<PhaseShifts>> {
    let v = phases.as_array();
    if v.ncols() != m {
        return Err(arg_error("phases", format!("has {} columns, expected M = {m}", v.ncols())));
    }
    v.rows()
        .into_iter()
        .enumerate()
        .map(|(k, r)| {
            let mut p = PhaseShifts::zeros(m);
            p.set_angles(&r.to_vec()).map_err(|e| arg_error(&format!("phases[{k}]"), e))?;
            p.realise(&model.config().irs);
            Ok(p)
        })
        .collect()
}

/// Cascaded gains `c_k = g_k^T diag(beta(omega_k) exp(j omega_k)) h_k` (`[K]`) of
/// channel rows `g`, `h` (`[K, M]`, complex) and phases `[K, M]` (radians), on the
/// IRS hardware of `channel_json` (ideal by default).
#[pyfunction]
#[pyo3(signature = (g, phases, h, channel_json=None))]
fn cascaded_gains<'py>(
    py: Python<'py>,
    g: PyReadonlyArray2<'py, Complex64>,
    phases: PyReadonlyArray2<'py, f64>,
    h: PyReadonlyArray2<'py, Complex64>,
    channel_json: Option<&str>,
) -> PyResult<Bound<'py, PyArray1<Complex64>>> {
    let model = channel(channel_json)?;
    let (gv, hv) = (g.as_array(), h.as_array());
    if gv.shape() != hv.shape() {
        return Err(arg_error("h", format!("has shape {:?}, expected that of g, {:?}", hv.shape(), gv.shape())));
    }
    same_rows(gv.nrows(), &[("phases", phases.as_array().nrows())])?;
    let th = phase_rows(&phases, gv.ncols(), &model)?;
    let out: Vec<Complex64> = gv
        .rows()
        .into_iter()
        .zip(hv.rows())
        .zip(&th)
        .map(|((gr, hr), t)| cascaded_gain(&gr.to_vec(), t.unit(), &hr.to_vec()))
        .collect();
    Ok(PyArray1::from_vec(py, out))
}

/// Rates `[K]` in bit/s of the cascades source -> IRS -> user (`[K, 3]` each, m),
/// with the hops' line of sight `source_los`, `user_los` (`[K]` each; both in view
/// when absent), with the phases `phases` (`[K, M]`, radians) or, if absent, those of
/// `mode`; fading drawn from `seed`. A hop the path loss rules out (blocked, under
/// `log_distance` and `free_space`) gives rate 0.
#[pyfunction]
#[pyo3(signature = (source, irs, users, phases=None, mode="geometric", channel_json=None, seed=0, source_los=None, user_los=None))]
#[allow(clippy::too_many_arguments)]
fn rates_bps<'py>(
    py: Python<'py>,
    source: PyReadonlyArray2<'py, f64>,
    irs: PyReadonlyArray2<'py, f64>,
    users: PyReadonlyArray2<'py, f64>,
    phases: Option<PyReadonlyArray2<'py, f64>>,
    mode: &str,
    channel_json: Option<&str>,
    seed: u64,
    source_los: Option<Vec<bool>>,
    user_los: Option<Vec<bool>>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let model = channel(channel_json)?;
    let los = match (&source_los, &user_los) {
        (Some(g), Some(h)) => Some((g.as_slice(), h.as_slice())),
        (None, None) => None,
        _ => return Err(arg_error("source_los", "give source_los and user_los together, or neither")),
    };
    let (g, h) = cascades(&model, &source, &irs, &users, los, seed)?;
    let given = match &phases {
        Some(p) => {
            same_rows(g.len(), &[("phases", p.as_array().nrows())])?;
            Some(phase_rows(p, model.elements(), &model)?)
        }
        None => None,
    };
    let c = control(mode)?;
    let (mut rng, mut csi) = rngs(seed);
    let mut theta = model.phases();
    let mut out = Vec::with_capacity(g.len());
    for k in 0..g.len() {
        let t = match &given {
            Some(ps) => &ps[k],
            None => {
                model.set_phases(&mut theta, c, &g[k], &h[k], &mut rng, &mut csi);
                &theta
            }
        };
        out.push(model.rate_bps(&g[k], t, &h[k]));
    }
    Ok(PyArray1::from_vec(py, out))
}

/// Propulsion power in watts at horizontal speeds `v_h` and vertical speeds `v_v`
/// (`[K]` each, m/s).
#[pyfunction]
#[pyo3(signature = (v_h, v_v, energy_json=None))]
fn propulsion_power<'py>(
    py: Python<'py>,
    v_h: PyReadonlyArray1<'py, f64>,
    v_v: PyReadonlyArray1<'py, f64>,
    energy_json: Option<&str>,
) -> PyResult<Bound<'py, PyArray1<f64>>> {
    let model = PropulsionModel::new(from_json::<PropulsionConfig>(energy_json, "energy")?).map_err(value_error)?;
    let (a, b) = (v_h.as_array(), v_v.as_array());
    same_rows(a.len(), &[("v_v", b.len())])?;
    let out = a
        .iter()
        .zip(b.iter())
        .enumerate()
        .map(|(k, (h, v))| model.power_w(*h, *v).map_err(|e| arg_error(&format!("speeds[{k}]"), e)))
        .collect::<PyResult<Vec<f64>>>()?;
    Ok(PyArray1::from_vec(py, out))
}

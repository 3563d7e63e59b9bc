//! Rotary-wing propulsion power (paper Eq. 6): Zeng, Xu and Zhang (2019) plus a
//! vertical term.
//!
//! Implementation details (model.md, "UAV propulsion energy"):
//! 1. `P(v_h, v_v) = P_B (1 + 3 v_h^2 / U_tip^2)
//!    + P_I (sqrt(1 + v_h^4 / (4 v0^4)) - v_h^2 / (2 v0^2))^(1/2)
//!    + 0.5 d0 rho s G v_h^3 + m g |v_v|` (model.md Eq. E1).
//! 2. The induced term is evaluated in the cancellation-free form
//!    `sqrt(1 + q^2) - q = 1 / (sqrt(1 + q^2) + q)` with `q = v_h^2 / (2 v0^2)`,
//!    so it stays accurate (and positive) at high speed.
//! 3. The slot energy is `E = P t_d` (model.md Eq. E2).
//! 4. The optimal speeds are found by a coarse scan on a 0.01 m/s grid followed by
//!    golden-section refinement inside the best bracket; the power curve is
//!    unimodal for every physical parameter set, and the scan makes the search
//!    robust even where it is not.
//! 5. G defaults to 0.503 m^2, not the paper table's 0.53: the paper's reported
//!    minimum of about 248.1 W near 9.8 m/s fits 0.503 (0.53 gives 248.5 W).

use crate::error::EnergyError;
use serde::{Deserialize, Serialize};

/// Parameters of the rotary-wing power model. Defaults: the paper's table, with
/// G = 0.503 m^2 (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PropulsionConfig {
    /// Blade profile power in hover P_B, in watts (default 199.4).
    pub blade_profile_power_w: f64,
    /// Induced power in hover P_I, in watts (default 88.66).
    pub induced_power_w: f64,
    /// Rotor blade tip speed U_tip, in m/s (default 120).
    pub tip_speed_m_s: f64,
    /// Mean rotor induced velocity in hover v0, in m/s (default 4.03).
    pub induced_velocity_m_s: f64,
    /// Fuselage drag ratio d0, dimensionless (default 0.6).
    pub fuselage_drag_ratio: f64,
    /// Air density rho, in kg/m^3 (default 1.225).
    pub air_density_kg_m3: f64,
    /// Rotor solidity s, dimensionless (default 0.05).
    pub rotor_solidity: f64,
    /// Rotor disc area G, in m^2 (default 0.503).
    pub rotor_disc_area_m2: f64,
    /// UAV mass m, in kg (default 2).
    pub mass_kg: f64,
    /// Gravitational acceleration g, in m/s^2 (default 9.8).
    pub gravity_m_s2: f64,
}

impl Default for PropulsionConfig {
    fn default() -> Self {
        Self {
            blade_profile_power_w: 199.4,
            induced_power_w: 88.66,
            tip_speed_m_s: 120.0,
            induced_velocity_m_s: 4.03,
            fuselage_drag_ratio: 0.6,
            air_density_kg_m3: 1.225,
            rotor_solidity: 0.05,
            rotor_disc_area_m2: 0.503,
            mass_kg: 2.0,
            gravity_m_s2: 9.8,
        }
    }
}

impl PropulsionConfig {
    /// The original constants of Zeng, Xu and Zhang (2019): P0 = 79.86 W,
    /// Pi = 88.63 W, A = 0.503 m^2, the rest as the defaults.
    pub fn zeng_2019() -> Self {
        Self { blade_profile_power_w: 79.86, induced_power_w: 88.63, rotor_disc_area_m2: 0.503, ..Self::default() }
    }

    /// Checks every field: powers, speeds, density, solidity, area and mass finite
    /// and > 0 (the drag ratio and gravity may be 0).
    pub fn validate(&self) -> Result<(), EnergyError> {
        use airis_validate::{non_negative as nonneg, positive as pos};
        pos("blade_profile_power_w", self.blade_profile_power_w)?;
        pos("induced_power_w", self.induced_power_w)?;
        pos("tip_speed_m_s", self.tip_speed_m_s)?;
        pos("induced_velocity_m_s", self.induced_velocity_m_s)?;
        nonneg("fuselage_drag_ratio", self.fuselage_drag_ratio)?;
        pos("air_density_kg_m3", self.air_density_kg_m3)?;
        pos("rotor_solidity", self.rotor_solidity)?;
        pos("rotor_disc_area_m2", self.rotor_disc_area_m2)?;
        pos("mass_kg", self.mass_kg)?;
        nonneg("gravity_m_s2", self.gravity_m_s2)?;
        Ok(())
    }
}

/// A validated rotary-wing power model.
///
/// ```
/// use airis_energy::{PropulsionConfig, PropulsionModel};
/// let m = PropulsionModel::new(PropulsionConfig::default()).unwrap();
/// // Hover costs exactly P_B + P_I.
/// assert_eq!(m.hover_power_w(), 199.4 + 88.66);
/// let (v, p) = m.min_power_speed();
/// assert!((v - 9.8).abs() < 0.3 && (p - 248.1).abs() < 1.0);
/// // Energy of a 1 s slot at 10 m/s, climbing at 1 m/s.
/// let e = m.slot_energy_j(10.0, 1.0, 1.0).unwrap();
/// assert!((e - (m.power_w(10.0, 0.0).unwrap() + 2.0 * 9.8)).abs() < 1e-9);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PropulsionModel {
    cfg: PropulsionConfig,
    inv_tip2: f64,
    inv_2v02: f64,
    parasite: f64,
    weight_n: f64,
}

/// Highest speed the optimal-speed searches consider, in m/s.
pub const SEARCH_MAX_SPEED_M_S: f64 = 60.0;

impl PropulsionModel {
    /// Validates `cfg` and precomputes the constant factors.
    pub fn new(cfg: PropulsionConfig) -> Result<Self, EnergyError> {
        cfg.validate()?;
        Ok(Self {
            cfg,
            inv_tip2: 1.0 / (cfg.tip_speed_m_s * cfg.tip_speed_m_s),
            inv_2v02: 1.0 / (2.0 * cfg.induced_velocity_m_s * cfg.induced_velocity_m_s),
            parasite: 0.5
                * cfg.fuselage_drag_ratio
                * cfg.air_density_kg_m3
                * cfg.rotor_solidity
                * cfg.rotor_disc_area_m2,
            weight_n: cfg.mass_kg * cfg.gravity_m_s2,
        })
    }

    /// The parameters.
    pub fn config(&self) -> &PropulsionConfig {
        &self.cfg
    }

    /// Power at horizontal speed `v_h` and vertical speed `v_v` (m/s), in watts.
    /// `v_h` must be finite and >= 0; `v_v` finite (its sign is ignored).
    pub fn power_w(&self, v_h: f64, v_v: f64) -> Result<f64, EnergyError> {
        if !(v_h.is_finite() && v_h >= 0.0) {
            return Err(EnergyError::InvalidValue { field: "v_h", value: v_h, allowed: "finite and >= 0 (m/s)" });
        }
        if !v_v.is_finite() {
            return Err(EnergyError::InvalidValue { field: "v_v", value: v_v, allowed: "finite (m/s)" });
        }
        Ok(self.power_unchecked(v_h, v_v))
    }

    /// [`PropulsionModel::power_w`] without the argument checks, for hot loops whose
    /// speeds are finite by construction. Watts.
    #[inline]
    pub fn power_unchecked(&self, v_h: f64, v_v: f64) -> f64 {
        let v2 = v_h * v_h;
        let q = v2 * self.inv_2v02;
        let induced = (1.0 / ((1.0 + q * q).sqrt() + q)).sqrt();
        self.cfg.blade_profile_power_w * (1.0 + 3.0 * v2 * self.inv_tip2)
            + self.cfg.induced_power_w * induced
            + self.parasite * v2 * v_h
            + self.weight_n * v_v.abs()
    }

    /// Energy of one slot of `t_d` seconds at constant speeds, in joules.
    pub fn slot_energy_j(&self, v_h: f64, v_v: f64, t_d: f64) -> Result<f64, EnergyError> {
        if !(t_d.is_finite() && t_d > 0.0) {
            return Err(EnergyError::InvalidValue { field: "t_d", value: t_d, allowed: "finite and > 0 (s)" });
        }
        Ok(self.power_w(v_h, v_v)? * t_d)
    }

    /// Hover power `P_B + P_I`, in watts.
    pub fn hover_power_w(&self) -> f64 {
        self.power_unchecked(0.0, 0.0)
    }

    /// The level-flight speed of minimum power (maximum endurance) and that power:
    /// `(m/s, W)`.
    pub fn min_power_speed(&self) -> (f64, f64) {
        let v = minimise(|v| self.power_unchecked(v, 0.0), 0.0, SEARCH_MAX_SPEED_M_S);
        (v, self.power_unchecked(v, 0.0))
    }

    /// The level-flight speed of minimum energy per metre (maximum range) and that
    /// energy: `(m/s, J/m)`.
    pub fn min_energy_per_metre_speed(&self) -> (f64, f64) {
        let f = |v: f64| self.power_unchecked(v, 0.0) / v;
        let v = minimise(f, 0.1, SEARCH_MAX_SPEED_M_S);
        (v, f(v))
    }
}

/// Minimises `f` on `[lo, hi]`: a scan on a 0.01 grid, then golden-section search in
/// the bracket around the best grid point.
fn minimise(f: impl Fn(f64) -> f64, lo: f64, hi: f64) -> f64 {
    let n = ((hi - lo) / 0.01).ceil() as usize;
    let h = (hi - lo) / n as f64;
    let mut best = 0;
    let mut best_f = f64::INFINITY;
    for i in 0..=n {
        let y = f(lo + h * i as f64);
        if y < best_f {
            best_f = y;
            best = i;
        }
    }
    let (mut a, mut b) = (lo + h * best.saturating_sub(1) as f64, (lo + h * (best + 1) as f64).min(hi));
    let r = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (b - r * (b - a), a + r * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..100 {
        if (b - a).abs() < 1e-10 {
            break;
        }
        if fc < fd {
            b = d;
            d = c;
            fd = fc;
            c = b - r * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + r * (b - a);
            fd = f(d);
        }
    }
    0.5 * (a + b)
}

//! The planner's model of one slot: the env's step without its randomness.
//!
//! Implementation details (model.md, "Reference planners"; the env's module docs):
//! 1. The UAV flies from `from` to `to` (inside the flight box, so no violation);
//!    the energy is the propulsion power at the flown horizontal and vertical speeds
//!    times `t_d` (Eq. E2).
//! 2. Line of sight on both hops from the city, as the env computes it, with the
//!    users at their positions after the slot's walk.
//! 3. Each user's rate is the mean-gain rate of the LoS-aligned cascade
//!    ([`airis_channel::ChannelModel::mean_aligned_rate_bps`]): the env's fading is
//!    replaced by its mean power, and the phases by geometric control.
//! 4. The reward is `xi sum R / E` (Eq. M1), 0 when no user has a link.

use crate::uav_irs::env::UavIrsEnv;
use crate::uav_irs::fairness::jain_index;
use airis_channel::Hop;
use airis_geom::{Point2, Point3};

/// The deterministic slot reward of a [`UavIrsEnv`]'s scenario (module docs).
#[derive(Debug, Clone, Copy)]
pub struct SlotModel<'a> {
    env: &'a UavIrsEnv,
    source: Point3,
}

impl<'a> SlotModel<'a> {
    /// The model of `env`'s scenario (city, channel, propulsion, source).
    pub fn new(env: &'a UavIrsEnv) -> Self {
        Self { env, source: Point3::from(env.config().source_m) }
    }

    /// The env.
    pub fn env(&self) -> &'a UavIrsEnv {
        self.env
    }

    /// Propulsion energy, in joules, of flying from `from` to `to` in one slot.
    pub fn energy_j(&self, from: &Point3, to: &Point3) -> f64 {
        let cfg = self.env.config();
        let d = to - from;
        let v_h = (d.x * d.x + d.y * d.y).sqrt() / cfg.slot_s;
        let v_v = d.z.abs() / cfg.slot_s;
        self.env.energy().power_unchecked(v_h, v_v) * cfg.slot_s
    }

    /// The modelled reward of the slot that flies `from -> to` with the users at
    /// `users` (ground positions after the walk, metres); `rates` (one per user)
    /// receives each user's modelled rate in Mbit/s.
    ///
    /// With deterministic fading the model is the env's reward exactly:
    ///
    /// ```
    /// use airis_channel::Fading;
    /// use airis_env::{Env, UavIrsConfig, UavIrsEnv};
    /// use airis_env::uav_irs::planner::SlotModel;
    /// let mut cfg = UavIrsConfig::single_user();
    /// cfg.channel.fading = Fading::LosOnly;
    /// let mut env = UavIrsEnv::new(cfg)?;
    /// env.reset(Some(5));
    /// let (from, users) = (env.uav(), env.future_user_paths(1).remove(0));
    /// let mut rates = [0.0];
    /// let modelled = SlotModel::new(&env).reward(&from, &from, &users, &mut rates);
    /// let s = env.step(&[0.0, 0.0, 0.0])?; // hover
    /// assert!((s.reward - modelled).abs() < 1e-12 && (s.info.rates_mbps[0] - rates[0]).abs() < 1e-9);
    /// # Ok::<(), airis_env::EnvError>(())
    /// ```
    pub fn reward(&self, from: &Point3, to: &Point3, users: &[Point2], rates: &mut [f64]) -> f64 {
        let energy = self.energy_j(from, to);
        self.rate_term(to, users, rates) / energy
    }

    /// The source hop of a UAV at `to`: its geometry and whether it is in line of
    /// sight. It depends on `to` only, so a planner over a fixed lattice computes it
    /// once per point.
    pub fn source_hop(&self, to: &Point3) -> (Hop, bool) {
        (Hop::between(&self.source, to), !self.env.city().los().is_blocked(&self.source, to))
    }

    /// The numerator of the slot's reward at `to`: `xi sum R` in Mbit/s (Eq. M1
    /// before the division by the energy), 0 when no user has a link; `rates`
    /// receives each user's modelled rate in Mbit/s. `reward` is this over
    /// [`SlotModel::energy_j`], bit for bit.
    pub fn rate_term(&self, to: &Point3, users: &[Point2], rates: &mut [f64]) -> f64 {
        let (g, src_los) = self.source_hop(to);
        self.rate_term_via(to, &g, src_los, users, rates)
    }

    /// [`SlotModel::rate_term`] with the source hop given ([`SlotModel::source_hop`]
    /// of `to`). Without a source link no user is served, and the users' line of
    /// sight is not queried.
    pub fn rate_term_via(&self, to: &Point3, g: &Hop, src_los: bool, users: &[Point2], rates: &mut [f64]) -> f64 {
        let ch = self.env.channel();
        if !ch.link_exists(src_los) {
            rates.iter_mut().for_each(|r| *r = 0.0);
            return 0.0;
        }
        let los = self.env.city().los();
        let mut any = false;
        for (r, u) in rates.iter_mut().zip(users) {
            let user = Point3::new(u.x, u.y, 0.0);
            let user_los = !los.is_blocked(&user, to);
            *r = ch.mean_aligned_rate_bps(g, src_los, &Hop::between(to, &user), user_los) / 1e6;
            any |= ch.link_exists(user_los);
        }
        if !any {
            return 0.0;
        }
        jain_index(rates) * rates.iter().sum::<f64>()
    }
}

//! The UAV-IRS scenario config: serde, from TOML or JSON, validated once.

use crate::error::EnvError;
use airis_channel::{ChannelConfig, PhaseControl};
use airis_energy::PropulsionConfig;
use airis_geom::CityConfig;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};

/// Where the IRS phases come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum PhaseMode {
    /// Phase control: the env sets the phases by `phase_control` (geometric by
    /// default); the action is the 3-D displacement.
    #[default]
    Control,
    /// Learned phases: the action is `3 + M`-dimensional; entries `3..` map to
    /// `omega_i = pi a_i`.
    Learned,
}

/// The fastest a rotary-wing UAV may fly in a scenario, in m/s: the speed of sound.
/// The propulsion model (model.md E1: blade profile, induced and parasite power)
/// assumes subsonic rotor tips and a forward speed far below them; a config whose
/// `D_max / slot_s`, or whose speed of least power, passes it is refused.
pub const MAX_SPEED_M_S: f64 = 343.0;

/// How the first three action entries move the UAV.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "snake_case")]
pub enum ActionMode {
    /// The paper's: a 3-D displacement `D_max a` (C1).
    #[default]
    Displacement,
    /// An airis extension for the learning-gap study: heading, speed and climb.
    /// `a_0` is the horizontal heading `pi a_0` (radians from +x); `a_1` the horizontal
    /// speed `v* (1 + a_1)`, with `v*` the speed of least power, so the zero action
    /// flies at `v*`; `a_2` the climb `D_max a_2 / 3` per slot. The move is capped at
    /// `D_max` (C1) in two stages: the horizontal distance at `D_max` first, then the
    /// 3-D move (docs/model.md 4.2). The space stays `[-1, 1]^3`.
    Velocity,
}

impl ActionMode {
    /// Whether this is the paper's displacement mode (the default, not serialised).
    pub fn is_displacement(&self) -> bool {
        *self == Self::Displacement
    }
}

/// The default user starts, in metres on the ground: the paper's three
/// ((305, 205), (305, 405), (305, 105)), then our choices for users 4 to 8.
pub const DEFAULT_USER_STARTS_M: [[f64; 2]; 8] = [
    [305.0, 205.0],
    [305.0, 405.0],
    [305.0, 105.0],
    [105.0, 305.0],
    [505.0, 305.0],
    [105.0, 105.0],
    [505.0, 505.0],
    [205.0, 505.0],
];

/// The longest episode, in slots.
pub const MAX_HORIZON: usize = 10_000_000;

/// Most users a scenario may have.
pub const MAX_USERS: usize = 8;

/// A UAV-IRS scenario. Defaults: the paper's single-user scenario (model.md).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct UavIrsConfig {
    /// The city: area, flight box, roads and building draw.
    pub city: CityConfig,
    /// Optional buildings JSON file that replaces the drawn buildings.
    pub buildings_file: Option<PathBuf>,
    /// The channel.
    pub channel: ChannelConfig,
    /// The propulsion model.
    pub energy: PropulsionConfig,
    /// Source user position (x, y, z), in metres (default (-200, 0, 25)).
    pub source_m: [f64; 3],
    /// Ground users' start positions (x, y), in metres, on road centre lines
    /// (default one user at (305, 205)). 1 to 8 users.
    pub users_m: Vec<[f64; 2]>,
    /// Users' walking speed, in m/s (default 2).
    pub user_speed_m_s: f64,
    /// Largest UAV displacement per slot D_max, in metres (default 30).
    pub max_displacement_m: f64,
    /// Slot length t_d, in seconds (default 1).
    pub slot_s: f64,
    /// Episode length T, in slots, then truncation (default 300; at most
    /// [`MAX_HORIZON`]).
    pub horizon: usize,
    /// Out-of-bounds penalty p_o, in reward units (default 0.04).
    pub penalty: f64,
    /// Phase source (default control).
    pub phase_mode: PhaseMode,
    /// Strategy in control mode (default geometric; also csi_optimal, random, zero).
    pub phase_control: PhaseControl,
    /// Append the time fraction t / T to the observation (default false).
    pub time_in_obs: bool,
    /// Append each user's position relative to the UAV, `(x_u - x) / (x_hi - x_lo)`
    /// and the same in y (each in [-1, 1]), to the observation (default false). An
    /// airis extension for the learning-gap study, not in the paper; absent from the
    /// serialised config while false, so configs without it read and compare as before.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub obs_relative: bool,
    /// Append the line-of-sight flags of the current position to the observation: the
    /// source hop, then each user's hop, +1 clear and -1 blocked (default false). An
    /// airis extension, serialised only when true.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub obs_los: bool,
    /// Append the last slot's moves to the observation: the UAV's flown displacement
    /// (x, y, z), then each user's step (x, y), each over `max_displacement_m` (so in
    /// [-1, 1]); zero after a reset (default false). An airis extension, serialised
    /// only when true.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub obs_velocity: bool,
    /// How the action moves the UAV (default the paper's displacement; see
    /// [`ActionMode`]). Serialised only when not the default.
    #[serde(default, skip_serializing_if = "ActionMode::is_displacement")]
    pub action_mode: ActionMode,
    /// How each slot's fading is drawn (default keyed by episode, slot and link; see
    /// [`FadingStream`]). Serialised only when not the default.
    #[serde(default, skip_serializing_if = "FadingStream::is_keyed")]
    pub fading_stream: FadingStream,
}

/// Where each slot's fading, random phases and estimate errors come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum FadingStream {
    /// A counter-based stream per (episode, slot, link) (since issue 45): the same
    /// slot of the same episode sees the same draws whatever the UAV did before, so
    /// policies on one episode share their fading (common random numbers).
    #[default]
    Keyed,
    /// One stream per episode, drawn in order, and only in slots with a link: the
    /// draws of a slot depend on how many earlier slots had a link. The stream of the
    /// results committed before issue 45; kept to reproduce them.
    Sequential,
}

impl FadingStream {
    /// Whether this is the default keyed stream (not serialised).
    pub fn is_keyed(&self) -> bool {
        *self == Self::Keyed
    }
}

impl Default for UavIrsConfig {
    fn default() -> Self {
        Self {
            city: CityConfig::default(),
            buildings_file: None,
            channel: ChannelConfig::default(),
            energy: PropulsionConfig::default(),
            source_m: [-200.0, 0.0, 25.0],
            users_m: vec![DEFAULT_USER_STARTS_M[0]],
            user_speed_m_s: 2.0,
            max_displacement_m: 30.0,
            slot_s: 1.0,
            horizon: 300,
            fading_stream: FadingStream::Keyed,
            penalty: 0.04,
            phase_mode: PhaseMode::Control,
            phase_control: PhaseControl::Geometric,
            time_in_obs: false,
            obs_relative: false,
            obs_los: false,
            obs_velocity: false,
            action_mode: ActionMode::Displacement,
        }
    }
}

fn cfg_err(field: impl Into<String>, reason: impl Into<String>) -> EnvError {
    EnvError::Config { field: field.into(), reason: airis_validate::clip(&reason.into()) }
}

impl UavIrsConfig {
    /// The paper's single-user scenario.
    pub fn single_user() -> Self {
        Self::default()
    }

    /// `n` users (1 to 8) at the default starts.
    pub fn multi_user(n: usize) -> Result<Self, EnvError> {
        if n == 0 || n > MAX_USERS {
            return Err(cfg_err("users_m", format!("{n} users requested: must be 1 to {MAX_USERS}")));
        }
        Ok(Self { users_m: DEFAULT_USER_STARTS_M[..n].to_vec(), ..Self::default() })
    }

    /// Parses a TOML document.
    pub fn from_toml_str(s: &str) -> Result<Self, EnvError> {
        let c: Self = toml::from_str(s).map_err(|e| EnvError::File { path: "<toml>".into(), reason: e.to_string() })?;
        c.validate()?;
        Ok(c)
    }

    /// Parses a JSON document.
    pub fn from_json_str(s: &str) -> Result<Self, EnvError> {
        let c: Self =
            serde_json::from_str(s).map_err(|e| EnvError::File { path: "<json>".into(), reason: e.to_string() })?;
        c.validate()?;
        Ok(c)
    }

    /// Reads a `.toml` or `.json` file (by extension; anything else is read as TOML).
    ///
    /// A relative `buildings_file` in it is resolved against the folder of the config
    /// file that names it, not the working directory, and stored so resolved: the
    /// same file then names the same city from any working directory. (A config
    /// parsed from a string, [`UavIrsConfig::from_toml_str`], has no folder: its
    /// relative paths are the caller's, against the working directory.)
    ///
    /// ```
    /// # let dir = std::env::temp_dir().join(format!("airis-doc-buildings-{}", std::process::id()));
    /// # std::fs::create_dir_all(&dir).unwrap();
    /// std::fs::write(dir.join("city.toml"), "buildings_file = \"blocks.json\"\n").unwrap();
    /// # std::fs::write(dir.join("blocks.json"), "{\"buildings\": []}").unwrap();
    /// let cfg = airis_env::UavIrsConfig::from_file(dir.join("city.toml")).unwrap();
    /// assert_eq!(cfg.buildings_file, Some(dir.join("blocks.json")));
    /// # std::fs::remove_dir_all(&dir).unwrap();
    /// ```
    pub fn from_file(path: impl AsRef<Path>) -> Result<Self, EnvError> {
        let path = path.as_ref();
        let text = airis_validate::read_input_file(path).map_err(|e| EnvError::File {
            path: airis_validate::clip(&path.display().to_string()),
            reason: e.to_string(),
        })?;
        let r = if path.extension().is_some_and(|e| e == "json") {
            Self::from_json_str(&text)
        } else {
            Self::from_toml_str(&text)
        };
        let mut cfg = r.map_err(|e| match e {
            EnvError::File { reason, .. } => EnvError::File {
                path: airis_validate::clip(&path.display().to_string()),
                reason: airis_validate::clip(&reason),
            },
            other => other,
        })?;
        let folder = path.parent().unwrap_or(Path::new(""));
        if let Some(b) = cfg.buildings_file.as_mut()
            && b.is_relative()
        {
            *b = folder.join(&*b);
        }
        if let Some(o) = cfg.city.osm.as_mut()
            && o.file.is_relative()
        {
            o.file = folder.join(&o.file);
        }
        Ok(cfg)
    }

    /// The config as TOML, or an error if a value has no TOML form (never an empty
    /// document in its place).
    pub fn to_toml(&self) -> Result<String, EnvError> {
        toml::to_string_pretty(self).map_err(|e| EnvError::File { path: "<toml>".into(), reason: e.to_string() })
    }

    /// Checks the fields this struct owns and those of its parts (city, channel,
    /// energy). Users must start on a road centre line inside the area.
    pub fn validate(&self) -> Result<(), EnvError> {
        self.city.validate()?;
        if self.buildings_file.is_some() && self.city.osm.is_some() {
            return Err(cfg_err(
                "buildings_file",
                "a real district (`[city.osm]`) brings its own buildings: give one or the other",
            ));
        }
        self.channel.validate()?;
        self.energy.validate()?;
        if self.source_m.iter().any(|v| !v.is_finite()) {
            return Err(cfg_err("source_m", "every coordinate must be finite"));
        }
        if self.users_m.is_empty() || self.users_m.len() > MAX_USERS {
            return Err(cfg_err("users_m", format!("{} users: must be 1 to {MAX_USERS}", self.users_m.len())));
        }
        for (i, u) in self.users_m.iter().enumerate() {
            if u.iter().any(|v| !v.is_finite()) {
                return Err(cfg_err(format!("users_m[{i}]"), "coordinates must be finite"));
            }
            if u[0] < 0.0 || u[0] > self.city.size_x_m || u[1] < 0.0 || u[1] > self.city.size_y_m {
                return Err(cfg_err(
                    format!("users_m[{i}]"),
                    format!(
                        "({}, {}) lies outside the area [0, {}] x [0, {}]",
                        u[0], u[1], self.city.size_x_m, self.city.size_y_m
                    ),
                ));
            }
        }
        airis_validate::positive("max_displacement_m", self.max_displacement_m)?;
        airis_validate::positive("slot_s", self.slot_s)?;
        airis_validate::non_negative("user_speed_m_s", self.user_speed_m_s)?;
        airis_validate::non_negative("penalty", self.penalty)?;
        if self.horizon == 0 || self.horizon > MAX_HORIZON {
            return Err(cfg_err("horizon", format!("{}: must be 1 to {MAX_HORIZON} slots", self.horizon)));
        }
        if self.phase_mode == PhaseMode::Control && self.phase_control == PhaseControl::External {
            return Err(cfg_err("phase_control", "external needs phase_mode = \"learned\""));
        }
        self.check_derived()
    }

    /// The quantities the env derives from several fields, each of which may be in
    /// range while their product overflows: the hover power, the power and slot
    /// energy at the largest move and over a whole episode, the noise power, the
    /// longest link's path loss, the largest SNR, the largest episode return, and the
    /// best-placed link's SNR (a channel in which no link can ever exist is an error).
    /// A non-finite (or non-positive) one is an error naming the fields it comes from.
    pub fn check_derived(&self) -> Result<(), EnvError> {
        let bad = |fields: &str, what: &str, v: f64| cfg_err(fields, format!("{what} = {v}: must be finite and > 0"));
        let model = self.check_energy()?;
        self.check_observation_ranges()?;
        let noise = self.channel.noise_w();
        if !(noise.is_finite() && noise > 0.0) {
            return Err(bad("channel.noise_psd_dbm_hz, channel.bandwidth_hz", "the noise power B sigma^2 (W)", noise));
        }
        // The longest link: the source or any corner of the flight box to the far corner.
        let c = &self.city;
        let span = [
            c.size_x_m.max(self.source_m[0].abs()) + self.source_m[0].abs(),
            c.size_y_m.max(self.source_m[1].abs()) + self.source_m[1].abs(),
            c.z_max_m + self.source_m[2].abs(),
        ];
        let d_max = (span[0] * span[0] + span[1] * span[1] + span[2] * span[2]).sqrt();
        let longest = airis_channel::Hop { d3_m: d_max, d2_m: span[0].hypot(span[1]), high_m: span[2], low_m: 0.0 };
        let loss = self.channel.pathloss.loss_db(&longest, true, self.channel.carrier_hz).unwrap_or(0.0);
        if !(d_max.is_finite() && loss.is_finite()) {
            return Err(bad(
                "city.size_x_m, city.size_y_m, city.z_max_m, source_m, channel.pathloss",
                "the longest link's path loss (dB)",
                loss,
            ));
        }
        // The largest SNR: both hops at their shortest, every element aligned.
        let a = airis_channel::ChannelModel::new(self.channel)?;
        let mut link = a.link();
        let near = airis_geom::Point3::new(0.0, 0.0, 0.0);
        link.update_los(a.config(), a.upa(), &near, &airis_geom::Point3::new(1e-3, 0.0, 0.0));
        let m = a.elements() as f64;
        let snr = self.channel.tx_power_w * (link.amplitude() * link.amplitude() * m).powi(2) / noise;
        let rate = a.rate_of_snr_bps(snr);
        if !(snr.is_finite() && rate.is_finite()) {
            return Err(bad(
                "channel.tx_power_w, channel.rows, channel.cols, channel.pathloss, channel.noise_psd_dbm_hz",
                "the largest SNR",
                snr,
            ));
        }
        // The largest reward: every user at the largest rate, over the least slot energy
        // (level flight at the speed of least power), summed over an episode.
        let least_j = model.min_power_speed().1 * self.slot_s;
        let reward = self.users_m.len() as f64 * rate / 1e6 / least_j;
        if !(least_j > 0.0 && (reward * self.horizon as f64).is_finite()) {
            return Err(bad(
                "energy, slot_s, channel.tx_power_w, channel.pathloss, horizon",
                "the largest episode return (Mbit/J): the least slot energy is too small",
                least_j,
            ));
        }
        self.check_link_possible(&a, noise)
    }

    /// The observation options' ranges: with `obs_velocity` each user's step
    /// (`user_speed_m_s x slot_s`) is observed over `D_max`, so it must be at most
    /// `D_max` for the observation to stay in `[-1, 1]`.
    fn check_observation_ranges(&self) -> Result<(), EnvError> {
        let walk = self.user_speed_m_s * self.slot_s;
        if self.obs_velocity && (walk.is_nan() || walk > self.max_displacement_m) {
            return Err(cfg_err(
                "user_speed_m_s, slot_s, max_displacement_m",
                format!(
                    "with obs_velocity a user's step of {} m per slot is observed over D_max = {} m: it must be at most D_max",
                    airis_validate::show(walk),
                    airis_validate::show(self.max_displacement_m)
                ),
            ));
        }
        Ok(())
    }

    /// The propulsion model, once its hover power and its slot and episode energies
    /// at `D_max` are finite and positive, and once the fastest flight (`D_max` per
    /// slot) and the speed of least power are below [`MAX_SPEED_M_S`], where the
    /// rotary-wing model of model.md (E1) stops holding.
    fn check_energy(&self) -> Result<airis_energy::PropulsionModel, EnvError> {
        let bad = |fields: &str, what: &str, v: f64| cfg_err(fields, format!("{what} = {v}: must be finite and > 0"));
        let model = airis_energy::PropulsionModel::new(self.energy)?;
        let (v_star, _) = model.min_power_speed();
        let speeds = [
            ("max_displacement_m, slot_s", "D_max / slot_s", self.max_displacement_m / self.slot_s),
            ("energy", "the speed of least power (check the rotor powers)", v_star),
        ];
        for (fields, what, v) in speeds {
            if v.is_nan() || v > MAX_SPEED_M_S {
                return Err(cfg_err(
                    fields,
                    format!(
                        "{what} = {} m/s: the fastest flight must be at most {MAX_SPEED_M_S} m/s",
                        airis_validate::show(v)
                    ),
                ));
            }
        }
        let hover = model.power_unchecked(0.0, 0.0);
        if !(hover.is_finite() && hover > 0.0) {
            return Err(bad("energy", "the hover power (W)", hover));
        }
        let v = self.max_displacement_m / self.slot_s;
        for (vh, vv) in [(v, 0.0), (0.0, v), (v * std::f64::consts::FRAC_1_SQRT_2, v * std::f64::consts::FRAC_1_SQRT_2)]
        {
            let e = model.power_unchecked(vh, vv) * self.slot_s;
            if !(e.is_finite() && e > 0.0) {
                return Err(bad("energy, max_displacement_m, slot_s", "the slot energy at D_max (J)", e));
            }
            let episode = e * self.horizon as f64;
            if !episode.is_finite() {
                return Err(bad(
                    "energy, max_displacement_m, slot_s, horizon",
                    "the episode energy at D_max (J)",
                    episode,
                ));
            }
        }
        Ok(model)
    }

    /// A link must be possible: the best-placed hops (the flight box's point nearest
    /// the source, a user right below the UAV at the floor) must give an SNR above 0.
    fn check_link_possible(&self, a: &airis_channel::ChannelModel, noise: f64) -> Result<(), EnvError> {
        let c = &self.city;
        let nearest = [
            self.source_m[0].clamp(0.0, c.size_x_m),
            self.source_m[1].clamp(0.0, c.size_y_m),
            self.source_m[2].clamp(c.z_min_m, c.z_max_m),
        ];
        let d_g = (0..3).map(|k| (nearest[k] - self.source_m[k]).powi(2)).sum::<f64>().sqrt().max(1e-3);
        let d_h = c.z_min_m.max(1e-3);
        let src = airis_geom::Point3::new(self.source_m[0], self.source_m[1], self.source_m[2]);
        let near = airis_geom::Point3::new(nearest[0], nearest[1], nearest[2]);
        let g = airis_channel::Hop { d3_m: d_g, ..airis_channel::Hop::between(&src, &near) };
        let h = airis_channel::Hop { d3_m: d_h, d2_m: 0.0, high_m: d_h, low_m: 0.0 };
        let best = a.mean_aligned_gain(&g, true, &h, true).unwrap_or(0.0);
        let best_snr = self.channel.tx_power_w * best / noise;
        if !(best_snr > 0.0 && a.rate_of_snr_bps(best_snr) > 0.0) {
            return Err(cfg_err(
                "channel.pathloss, channel.tx_power_w, channel.noise_psd_dbm_hz",
                format!(
                    "no link can ever exist: the best-placed hops ({d_g:.3} m and {d_h:.3} m, both in line of \
                     sight) give an SNR of {best_snr:e}"
                ),
            ));
        }
        Ok(())
    }
}

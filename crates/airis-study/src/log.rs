//! CSV logs: per-episode rows and evaluation trajectories, written and read back.

use airis_env::UavIrsInfo;
use airis_rl::EpisodeLog;
use std::io::Write;
use std::path::Path;

/// One training episode, as `episodes.csv` stores it.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct EpisodeRow {
    /// Episode index.
    pub episode: usize,
    /// Env steps done when it finished.
    pub steps: usize,
    /// Undiscounted return.
    pub ret: f64,
    /// Length in slots.
    pub length: usize,
    /// Mean sum rate per slot, in Mbit/s.
    pub rate_mbps: f64,
    /// Episode propulsion energy, in joules (sum over slots).
    pub energy_j: f64,
    /// Number of boundary violations.
    pub violations: f64,
    /// Total penalty, in reward units (`p_o x violations`).
    pub penalty: f64,
    /// Mean Jain index per slot.
    pub fairness: f64,
    /// Fraction of slots with SU-UAV line of sight.
    pub source_los: f64,
    /// Fraction of slots whose sampled action had an entry outside [-1, 1] (clipped).
    pub clipped_frac: f64,
    /// Fraction of slots flown at the full `D_max` (displacement norm capped).
    pub full_move_frac: f64,
    /// Mean UAV speed per slot, in m/s.
    pub speed_m_s: f64,
    /// Each user's mean rate per slot, in Mbit/s.
    pub user_rates_mbps: Vec<f64>,
}

impl EpisodeRow {
    /// Builds a row from a trainer's episode log (metric names from `UavIrsInfo`).
    pub fn from_log(ep: &EpisodeLog, names: &[String], penalty: f64) -> Self {
        let get = |n: &str| names.iter().position(|x| x == n).map(|i| ep.metrics[i]).unwrap_or(f64::NAN);
        let len = ep.length as f64;
        let user_rates_mbps: Vec<f64> =
            names.iter().enumerate().filter(|(_, n)| n.starts_with("rate_u")).map(|(i, _)| ep.metrics[i]).collect();
        let violations = get("violation") * len;
        Self {
            episode: ep.episode,
            steps: ep.steps,
            ret: ep.ret,
            length: ep.length,
            rate_mbps: get("rate_sum_mbps"),
            energy_j: get("energy_j") * len,
            violations,
            penalty: penalty * violations,
            fairness: get("fairness"),
            source_los: get("source_los"),
            clipped_frac: ep.clipped_frac,
            full_move_frac: get("full_move"),
            speed_m_s: get("speed_m_s"),
            user_rates_mbps,
        }
    }

    /// The CSV header for `users` users.
    pub fn write_header(w: &mut impl Write, users: usize) -> std::io::Result<()> {
        write!(w, "{}", FIXED_COLUMNS.join(","))?;
        for u in 0..users {
            write!(w, ",rate_u{u}_mbps")?;
        }
        writeln!(w)
    }

    /// Writes the row.
    pub fn write(&self, w: &mut impl Write) -> std::io::Result<()> {
        write!(
            w,
            "{},{},{},{},{},{},{},{},{},{},{},{},{}",
            self.episode,
            self.steps,
            self.ret,
            self.length,
            self.rate_mbps,
            self.energy_j,
            self.violations,
            self.penalty,
            self.fairness,
            self.source_los,
            self.clipped_frac,
            self.full_move_frac,
            self.speed_m_s
        )?;
        for r in &self.user_rates_mbps {
            write!(w, ",{r}")?;
        }
        writeln!(w)
    }

    /// Reads an `episodes.csv`: the columns of [`FIXED_COLUMNS`] by name (files
    /// written before the action columns existed read them as NaN), then one
    /// `rate_u{k}_mbps` column per user.
    ///
    /// A path ending in `.gz` is read through gzip ([`read_text`]).
    pub fn read_all(path: &Path) -> Result<Vec<Self>, String> {
        let text = read_text(path)?;
        let mut lines = text.lines().enumerate();
        let header: Vec<&str> = lines.next().map(|(_, h)| h.split(',').collect()).unwrap_or_default();
        let col = |name: &str| header.iter().position(|h| *h == name);
        let fixed: Vec<Option<usize>> = FIXED_COLUMNS.iter().map(|n| col(n)).collect();
        if let Some(k) = fixed[..10].iter().position(Option::is_none) {
            return Err(format!("line 1: no `{}` column", FIXED_COLUMNS[k]));
        }
        let users: Vec<usize> =
            header.iter().enumerate().filter(|(_, h)| h.starts_with("rate_u")).map(|(i, _)| i).collect();
        let mut rows = Vec::new();
        for (n, line) in lines {
            let v: Result<Vec<f64>, _> = line.split(',').map(str::parse::<f64>).collect();
            let v = v.map_err(|e| format!("line {}: {e}", n + 1))?;
            if v.len() != header.len() {
                return Err(format!("line {}: {} columns, the header has {}", n + 1, v.len(), header.len()));
            }
            let f = |k: usize| fixed[k].map(|i| v[i]).unwrap_or(f64::NAN);
            rows.push(Self {
                episode: f(0) as usize,
                steps: f(1) as usize,
                ret: f(2),
                length: f(3) as usize,
                rate_mbps: f(4),
                energy_j: f(5),
                violations: f(6),
                penalty: f(7),
                fairness: f(8),
                source_los: f(9),
                clipped_frac: f(10),
                full_move_frac: f(11),
                speed_m_s: f(12),
                user_rates_mbps: users.iter().map(|&i| v[i]).collect(),
            });
        }
        Ok(rows)
    }

    /// Mean propulsion energy per slot, in joules.
    pub fn energy_per_slot_j(&self) -> f64 {
        self.energy_j / self.length.max(1) as f64
    }
}

/// The columns of `episodes.csv` before the per-user rates.
pub const FIXED_COLUMNS: [&str; 13] = [
    "episode",
    "steps",
    "return",
    "length",
    "rate_mbps",
    "energy_j",
    "violations",
    "penalty",
    "fairness",
    "source_los",
    "clipped_frac",
    "full_move_frac",
    "speed_m_s",
];

/// One slot of an evaluation trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct TrajectoryRow {
    /// Slot.
    pub t: usize,
    /// Reward of the slot.
    pub reward: f64,
    /// UAV position, in metres.
    pub uav_m: [f64; 3],
    /// Users' ground positions (x, y), in metres.
    pub users_m: Vec<[f64; 2]>,
    /// Users' rates, in Mbit/s.
    pub rates_mbps: Vec<f64>,
    /// Energy of the slot, in joules.
    pub energy_j: f64,
}

impl TrajectoryRow {
    /// From an env info.
    pub fn from_info(t: usize, reward: f64, info: &UavIrsInfo) -> Self {
        Self {
            t,
            reward,
            uav_m: info.uav_m,
            users_m: info.users_m.iter().map(|p| [p[0], p[1]]).collect(),
            rates_mbps: info.rates_mbps.clone(),
            energy_j: info.energy_j,
        }
    }
}

/// Writes a trajectory CSV: `t,reward,uav_x,uav_y,uav_z,energy_j,` then per user
/// `u{k}_x,u{k}_y,u{k}_rate_mbps`.
pub fn write_trajectory(path: &Path, rows: &[TrajectoryRow]) -> std::io::Result<()> {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path)?);
    let users = rows.first().map(|r| r.users_m.len()).unwrap_or(0);
    write!(w, "t,reward,uav_x,uav_y,uav_z,energy_j")?;
    for u in 0..users {
        write!(w, ",u{u}_x,u{u}_y,u{u}_rate_mbps")?;
    }
    writeln!(w)?;
    for r in rows {
        write!(w, "{},{},{},{},{},{}", r.t, r.reward, r.uav_m[0], r.uav_m[1], r.uav_m[2], r.energy_j)?;
        for (p, rate) in r.users_m.iter().zip(&r.rates_mbps) {
            write!(w, ",{},{},{}", p[0], p[1], rate)?;
        }
        writeln!(w)?;
    }
    w.flush()
}

/// Reads a trajectory CSV back.
pub fn read_trajectory(path: &Path) -> Result<Vec<TrajectoryRow>, String> {
    let text = read_text(path)?;
    let mut rows = Vec::new();
    for (n, line) in text.lines().enumerate().skip(1) {
        let v: Result<Vec<f64>, _> = line.split(',').map(str::parse::<f64>).collect();
        let v = v.map_err(|e| format!("line {}: {e}", n + 1))?;
        if v.len() < 6 || (v.len() - 6) % 3 != 0 {
            return Err(format!("line {}: bad column count {}", n + 1, v.len()));
        }
        let users = (v.len() - 6) / 3;
        rows.push(TrajectoryRow {
            t: v[0] as usize,
            reward: v[1],
            uav_m: [v[2], v[3], v[4]],
            energy_j: v[5],
            users_m: (0..users).map(|u| [v[6 + 3 * u], v[7 + 3 * u]]).collect(),
            rates_mbps: (0..users).map(|u| v[8 + 3 * u]).collect(),
        });
    }
    Ok(rows)
}

/// Reads a text file, decompressing it if its name ends in `.gz`.
pub fn read_text(path: &Path) -> Result<String, String> {
    let bytes = std::fs::read(path).map_err(|e| e.to_string())?;
    if path.extension().is_some_and(|e| e == "gz") {
        let mut text = String::new();
        std::io::Read::read_to_string(&mut flate2::read::GzDecoder::new(&bytes[..]), &mut text)
            .map_err(|e| format!("gzip: {e}"))?;
        Ok(text)
    } else {
        String::from_utf8(bytes).map_err(|e| e.to_string())
    }
}

/// Writes `text` gzip-compressed (best compression) to `path`, atomically
/// ([`airis_validate::write_file_atomic`]: a hard link at `path` is replaced, never
/// truncated).
pub fn write_gz(path: &Path, text: &str) -> std::io::Result<()> {
    let mut gz = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    gz.write_all(text.as_bytes())?;
    airis_validate::write_file_atomic(path, &gz.finish()?)
}

/// The text of `updates.csv`: one row per update of `log`, `update,steps` and then
/// the algorithm's metrics (`TrainLog::update_names`: for PPO `learning_rate,
/// policy_loss, value_loss, entropy, approx_kl, clip_frac, explained_variance, std,
/// rollout_s, update_s`; off-policy `gradient_steps, critic_loss, q_mean,
/// actor_loss, alpha, sps`, per iteration). Values print as Rust's shortest
/// round-trip form; a value an algorithm does not have (TD3's alpha) is `NaN`.
pub fn updates_csv(log: &airis_rl::TrainLog) -> String {
    use std::fmt::Write;
    let mut out = String::from("update,steps");
    for n in &log.update_names {
        let _ = write!(out, ",{n}");
    }
    out.push('\n');
    for u in &log.updates {
        let _ = write!(out, "{},{}", u.update, u.steps);
        for v in &u.values {
            let _ = write!(out, ",{v}");
        }
        out.push('\n');
    }
    out
}

//! The two path-loss models side by side: the rate at the paper's geometry and over
//! the user's distance from the point below the UAV, for LoS and blocked hops.
//!
//! Geometric phase control, M = 100, the paper's SU at (-200, 0, 25) m and UAV at
//! (305, 205, 100) m. "LoS-only" rows use the deterministic channel `a g_los`; the
//! "Rician / Rayleigh" rows average 2000 fading draws (Rician k = 10 in LoS,
//! Rayleigh without).
//!
//! ```text
//! cargo run --release -p airis-channel --example pathloss_models
//! ```

use airis_channel::{ChannelConfig, ChannelError, ChannelModel, Fading, PathLoss, PhaseControl};
use airis_geom::Point3;
use rand::SeedableRng;

const DRAWS: usize = 2000;

/// Mean rate in Mbit/s of the cascade SU -> IRS -> user with the given LoS flags.
fn rate_mbps(m: &ChannelModel, user: Point3, su_los: bool, user_los: bool, draws: usize) -> f64 {
    let su = Point3::new(-200.0, 0.0, 25.0);
    let irs = Point3::new(305.0, 205.0, 100.0);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let (mut g, mut h, mut th) = (m.link(), m.link(), m.phases());
    let mut sum = 0.0;
    for _ in 0..draws {
        m.update_link(&mut g, &irs, &su, su_los, &mut rng);
        m.update_link(&mut h, &irs, &user, user_los, &mut rng);
        if g.exists() && h.exists() {
            th.apply(PhaseControl::Geometric, &g, &h, m.upa().cols, &mut rng);
        }
        sum += m.rate_bps(&g, &th, &h) / 1e6;
    }
    sum / draws as f64
}

fn main() -> Result<(), ChannelError> {
    let models =
        [("log-distance (default)", PathLoss::default()), ("3GPP UMi street canyon", PathLoss::umi_street_canyon())];
    let build = |pathloss, fading| ChannelModel::new(ChannelConfig { pathloss, fading, ..Default::default() });
    println!("## Paper geometry (user below the UAV), rate in Mbit/s\n");
    println!("| path loss | fading | both LoS | user hop blocked | both blocked |");
    println!("|---|---|---|---|---|");
    let below = Point3::new(305.0, 205.0, 0.0);
    for (name, pl) in models {
        for (fname, fading, draws) in
            [("LoS-only", Fading::LosOnly, 1), ("Rician / Rayleigh", Fading::default(), DRAWS)]
        {
            let m = build(pl, fading)?;
            let cells: Vec<String> = [(true, true), (true, false), (false, false)]
                .iter()
                .map(|&(s, u)| format!("{:.3e}", rate_mbps(&m, below, s, u, draws)))
                .collect();
            println!("| {name} | {fname} | {} |", cells.join(" | "));
        }
    }
    println!("\n## Over the user's horizontal distance from below the UAV (LoS-only fading), rate in Mbit/s\n");
    println!("| distance (m) | log-distance, LoS | UMi, LoS | UMi, user hop NLoS |");
    println!("|---|---|---|---|");
    let (ld, umi) =
        (build(PathLoss::default(), Fading::LosOnly)?, build(PathLoss::umi_street_canyon(), Fading::LosOnly)?);
    for d in [0.0, 50.0, 100.0, 200.0, 400.0, 800.0] {
        let user = Point3::new(305.0 + d, 205.0, 0.0);
        println!(
            "| {d:.0} | {:.3e} | {:.3e} | {:.3e} |",
            rate_mbps(&ld, user, true, true, 1),
            rate_mbps(&umi, user, true, true, 1),
            rate_mbps(&umi, user, true, false, 1)
        );
    }
    println!("\n## Over the carrier (paper geometry, both hops LoS, LoS-only fading), rate in Mbit/s\n");
    println!("| carrier (GHz) | log-distance | free space (n = 2) | UMi | UMa |");
    println!("|---|---|---|---|---|");
    let free_space = PathLoss::FreeSpace { ref_distance_m: 1.0, exponent: 2.0 };
    let uma = PathLoss::Uma { min_ut_height_m: 1.5, min_distance_m: 10.0 };
    for carrier_hz in [2.4e9, 28e9, 60e9] {
        let cells: Vec<String> = [PathLoss::default(), free_space, PathLoss::umi_street_canyon(), uma]
            .into_iter()
            .map(|pathloss| {
                let cfg = ChannelConfig { pathloss, carrier_hz, fading: Fading::LosOnly, ..Default::default() };
                match ChannelModel::new(cfg) {
                    Ok(m) => format!("{:.3e}", rate_mbps(&m, below, true, true, 1)),
                    Err(_) => "refused (reads no carrier)".to_string(),
                }
            })
            .collect();
        println!("| {} | {} |", carrier_hz / 1e9, cells.join(" | "));
    }
    Ok(())
}

//! Prints the SNR and rate for the paper's geometry (SU at (-200, 0, 25), UAV-IRS at
//! (305, 205, 100), user at (305, 205, 0)), and a table over M.
//!
//! Run: `cargo run --release -p airis-channel --example paper_link`

use airis_channel::{ChannelConfig, ChannelModel, Fading, PhaseControl};
use airis_geom::Point3;
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

fn main() -> Result<(), airis_channel::ChannelError> {
    let su = Point3::new(-200.0, 0.0, 25.0);
    let irs = Point3::new(305.0, 205.0, 100.0);
    let user = Point3::new(305.0, 205.0, 0.0);
    println!("SU-IRS {:.1} m, IRS-user {:.1} m", (irs - su).norm(), (user - irs).norm());
    println!(
        "| M | SNR LoS-only, geometric (dB) | rate (Mbit/s) | Rician mean rate, geometric | Rician, CSI-optimal | zero phases |"
    );
    println!("|---|---|---|---|---|---|");
    for side in [4usize, 6, 8, 10, 12] {
        let los =
            ChannelModel::new(ChannelConfig { rows: side, cols: side, fading: Fading::LosOnly, ..Default::default() })?;
        let ric = ChannelModel::new(ChannelConfig { rows: side, cols: side, ..Default::default() })?;
        let mut rng = ChaCha8Rng::seed_from_u64(0);
        let (mut g, mut h) = (los.link(), los.link());
        los.update_link(&mut g, &irs, &su, true, &mut rng);
        los.update_link(&mut h, &irs, &user, true, &mut rng);
        let mut th = los.phases();
        th.apply(PhaseControl::Geometric, &g, &h, side, &mut rng);
        let snr_db = 10.0 * los.snr(&g, &th, &h).log10();
        let rate = los.rate_bps(&g, &th, &h) / 1e6;
        let mut mean = [0.0; 3];
        let n = 2000;
        for _ in 0..n {
            ric.update_link(&mut g, &irs, &su, true, &mut rng);
            ric.update_link(&mut h, &irs, &user, true, &mut rng);
            for (k, c) in
                [PhaseControl::Geometric, PhaseControl::CsiOptimal, PhaseControl::Zero].into_iter().enumerate()
            {
                th.apply(c, &g, &h, side, &mut rng);
                mean[k] += ric.rate_bps(&g, &th, &h) / 1e6 / n as f64;
            }
        }
        println!("| {} | {snr_db:.2} | {rate:.2} | {:.2} | {:.2} | {:.2} |", side * side, mean[0], mean[1], mean[2]);
    }
    Ok(())
}

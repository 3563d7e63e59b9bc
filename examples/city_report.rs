//! Builds the paper's city and prints its blockage statistics and the UAV power curve.
//!
//! Run: `cargo run --release --example city_report [-- SEED]`

use airis::energy::{PropulsionConfig, PropulsionModel};
use airis::geom::{City, CityConfig, Point3};
use clap::Parser;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// The paper's city: blockage statistics and the UAV power curve.
#[derive(Debug, Parser)]
struct Args {
    /// The city's seed.
    #[arg(default_value_t = 0)]
    seed: u64,
}

fn main() -> std::process::ExitCode {
    airis::cli::main(run_main)
}

fn run_main() -> Result<(), Box<dyn std::error::Error>> {
    let seed = Args::parse().seed;
    let cfg = CityConfig { seed, ..CityConfig::default() };
    let city = City::generate(&cfg)?;
    let b = city.buildings();
    let area = cfg.size_x_m * cfg.size_y_m;
    let covered: f64 = b.iter().map(|b| (b.max.x - b.min.x) * (b.max.y - b.min.y)).sum();
    let (hmin, hmax) = b.iter().fold((f64::MAX, f64::MIN), |(lo, hi), b| (lo.min(b.height()), hi.max(b.height())));
    let hmean = b.iter().map(|b| b.height()).sum::<f64>() / b.len() as f64;
    let (cell, nx, ny) = city.los().grid();
    println!("# The paper's city (seed {seed})");
    println!(
        "buildings: {}  ground covered: {:.1} %  heights: {hmin:.1}..{hmax:.1} m (mean {hmean:.1})",
        b.len(),
        100.0 * covered / area
    );
    println!("LoS grid: {nx} x {ny} cells of {cell:.1} m");

    let su = Point3::new(-200.0, 0.0, 25.0);
    let users = [(305.0, 205.0), (305.0, 405.0), (305.0, 105.0), (105.0, 305.0), (505.0, 305.0)];
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = 20_000;
    let (mut su_clear, mut user_clear, mut both) = (0usize, vec![0usize; users.len()], vec![0usize; users.len()]);
    for _ in 0..n {
        let uav = Point3::new(
            rng.random_range(0.0..cfg.size_x_m),
            rng.random_range(0.0..cfg.size_y_m),
            rng.random_range(cfg.z_min_m..cfg.z_max_m),
        );
        let s = !city.los().is_blocked(&su, &uav);
        su_clear += s as usize;
        for (k, &(x, y)) in users.iter().enumerate() {
            let u = !city.los().is_blocked(&Point3::new(x, y, 0.0), &uav);
            user_clear[k] += u as usize;
            both[k] += (u && s) as usize;
        }
    }
    println!("\n## Blockage over {n} uniform UAV positions in the flight box");
    println!("SU -> UAV line of sight: {:.1} %", 100.0 * su_clear as f64 / n as f64);
    println!("| user start | direct SU link | UAV -> user LoS | both hops LoS |");
    println!("|---|---|---|---|");
    for (k, &(x, y)) in users.iter().enumerate() {
        let direct = if city.los().is_blocked(&su, &Point3::new(x, y, 0.0)) { "blocked" } else { "clear" };
        println!(
            "| ({x}, {y}, 0) | {direct} | {:.1} % | {:.1} % |",
            100.0 * user_clear[k] as f64 / n as f64,
            100.0 * both[k] as f64 / n as f64
        );
    }

    let uav = PropulsionModel::new(PropulsionConfig::default())?;
    println!("\n## Rotary-wing power curve (G = 0.503 m^2)");
    println!("| v_h (m/s) | P (W) | P with v_v = 5 m/s (W) |");
    println!("|---|---|---|");
    for v in (0..=30).step_by(2) {
        let v = v as f64;
        println!("| {v:.0} | {:.2} | {:.2} |", uav.power_w(v, 0.0)?, uav.power_w(v, 5.0)?);
    }
    let (ve, pe) = uav.min_power_speed();
    let (vr, er) = uav.min_energy_per_metre_speed();
    println!(
        "hover: {:.2} W; max endurance: {ve:.2} m/s at {pe:.2} W; max range: {vr:.2} m/s at {er:.2} J/m",
        uav.hover_power_w()
    );
    Ok(())
}

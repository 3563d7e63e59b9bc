//! A coverage map: the rate a UAV at each point of the flight plane at one altitude
//! would give one user standing still (the planners' model: mean-aligned gain with
//! closed-form phases, the env's line of sight on both hops), as an SVG heat map over
//! the city, with the source and the user.
//!
//! `cargo run --release --example coverage_map -- --out coverage.svg` (the paper's city,
//! the first user's start, 100 m); `-- --scenario configs/scenarios/helsinki.toml --z 90`
//! for the real district.

use airis::env::uav_irs::planner::SlotModel;
use airis::env::{UavIrsConfig, UavIrsEnv};
use airis::geom::{Point2, Point3};
use clap::Parser;
use std::path::PathBuf;

#[derive(Parser)]
struct Args {
    /// A scenario file (default: the paper's single-user scenario).
    #[arg(long)]
    scenario: Option<PathBuf>,
    /// The UAV's altitude, in metres (default: the middle of the flight band).
    #[arg(long)]
    z: Option<f64>,
    /// The user's position `x,y` in metres (default: the scenario's first start).
    #[arg(long, value_delimiter = ',', num_args = 2)]
    user: Option<Vec<f64>>,
    /// Grid spacing, in metres.
    #[arg(long, default_value_t = 5.0)]
    cell_m: f64,
    /// The SVG file to write.
    #[arg(long, default_value = "coverage.svg")]
    out: PathBuf,
}

fn main() -> std::process::ExitCode {
    airis::cli::main(run_main)
}

fn run_main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let cfg = match &args.scenario {
        Some(p) => UavIrsConfig::from_file(p)?,
        None => UavIrsConfig::single_user(),
    };
    let env = UavIrsEnv::new(cfg.clone())?;
    let c = env.city().config();
    let z = args.z.unwrap_or(0.5 * (c.z_min_m + c.z_max_m));
    if !(z.is_finite() && z >= c.z_min_m && z <= c.z_max_m) {
        return Err(format!("--z {z}: must lie in the flight band [{}, {}] m", c.z_min_m, c.z_max_m).into());
    }
    if !(args.cell_m.is_finite() && args.cell_m >= 0.5 && args.cell_m <= 100.0) {
        return Err(format!("--cell-m {}: must be 0.5 to 100 m", args.cell_m).into());
    }
    let user = match &args.user {
        Some(v) => [v[0], v[1]],
        None => cfg.users_m[0],
    };
    if !(user.iter().all(|v| v.is_finite())
        && (0.0..=c.size_x_m).contains(&user[0])
        && (0.0..=c.size_y_m).contains(&user[1]))
    {
        return Err(format!("--user {user:?}: must lie in the area [0, {}] x [0, {}] m", c.size_x_m, c.size_y_m).into());
    }
    let model = SlotModel::new(&env);
    let (nx, ny) = ((c.size_x_m / args.cell_m).ceil() as usize, (c.size_y_m / args.cell_m).ceil() as usize);
    let users = [Point2::new(user[0], user[1])];
    let mut rates = [0.0];
    let mut grid = vec![vec![0.0; nx]; ny];
    let (mut best, mut served) = ((0.0, 0.0, 0.0), 0usize);
    for (j, row) in grid.iter_mut().enumerate() {
        for (i, v) in row.iter_mut().enumerate() {
            let p = Point3::new(
                ((i as f64 + 0.5) * args.cell_m).min(c.size_x_m),
                ((j as f64 + 0.5) * args.cell_m).min(c.size_y_m),
                z,
            );
            model.rate_term(&p, &users, &mut rates);
            *v = rates[0];
            served += usize::from(rates[0] > 0.0);
            if rates[0] > best.0 {
                best = (rates[0], p.x, p.y);
            }
        }
    }
    let title = format!("rate for a user at ({:.0}, {:.0}) m, UAV at {z:.0} m", user[0], user[1]);
    airis::study::map::coverage_map(&args.out, &title, env.city(), cfg.source_m, user, args.cell_m, &grid)?;
    println!(
        "{}: {} of {} points serve the user; the best rate {:.2} Mbit/s at ({:.0}, {:.0}, {z:.0}) m",
        args.out.display(),
        served,
        nx * ny,
        best.0,
        best.1,
        best.2
    );
    Ok(())
}

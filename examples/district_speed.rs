//! The cost of a real district against the box city: loading the Helsinki scenario
//! (parse, project, index, street graph), line-of-sight queries per second on its
//! prisms against boxes (the prisms' own bounding boxes, and a generated box city
//! with about as many buildings), and env steps per second with 1 and 5 users on the
//! district against the paper's box city. Medians of `--repeats`, release build, one
//! thread.
//!
//! `cargo run --release --example district_speed`

use airis::env::{Env, UavIrsConfig, UavIrsEnv};
use airis::geom::{City, CityConfig, LineOfSight, Point3};
use clap::Parser;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use std::path::PathBuf;
use std::time::Instant;

#[global_allocator]
static GLOBAL: mimalloc::MiMalloc = mimalloc::MiMalloc;

#[derive(Parser)]
struct Args {
    /// Repeats; the median is printed.
    #[arg(long, default_value_t = 5)]
    repeats: usize,
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn scenario(name: &str) -> Result<UavIrsConfig, Box<dyn std::error::Error>> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("configs/scenarios").join(name);
    Ok(UavIrsConfig::from_file(p)?)
}

/// Queries per second over `segs`, median of `repeats` passes.
fn qps(los: &LineOfSight, segs: &[(Point3, Point3)], repeats: usize) -> (f64, f64) {
    let mut rates = Vec::new();
    let mut blocked = 0;
    for _ in 0..repeats {
        let t = Instant::now();
        blocked = segs.iter().filter(|(a, b)| black_box(los.is_blocked(black_box(a), black_box(b)))).count();
        rates.push(segs.len() as f64 / t.elapsed().as_secs_f64());
    }
    (median(rates), blocked as f64 / segs.len() as f64)
}

/// Env steps per second of random actions, median of `repeats` passes of 20k steps,
/// and the fraction of user links (UAV to user, and source to UAV both) clear.
fn steps_per_s(cfg: &UavIrsConfig, repeats: usize) -> Result<(f64, f64), Box<dyn std::error::Error>> {
    let mut env = UavIrsEnv::new(cfg.clone())?;
    env.reset(Some(0));
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let actions: Vec<Vec<f64>> = (0..1024).map(|_| env.action_space().sample(&mut rng)).collect();
    let mut rates = Vec::new();
    let (mut clear, mut links) = (0usize, 0usize);
    for _ in 0..repeats {
        let t = Instant::now();
        for i in 0..20_000 {
            let s = env.step(&actions[i & 1023])?;
            links += s.info.user_los.len();
            clear += s.info.user_los.iter().filter(|&&l| l && s.info.source_los).count();
            if s.truncated || s.terminated {
                env.reset(None);
            }
        }
        rates.push(20_000.0 / t.elapsed().as_secs_f64());
    }
    Ok((median(rates), clear as f64 / links as f64))
}

fn main() -> std::process::ExitCode {
    airis::cli::main(run_main)
}

fn run_main() -> Result<(), Box<dyn std::error::Error>> {
    let args = Args::parse();
    let repeats = args.repeats.max(1);
    let one = scenario("helsinki.toml")?;
    let five = scenario("helsinki_five_users.toml")?;
    // Loading: the file read and parsed, projected, clipped, checked, indexed, and
    // the street graph built.
    let mut loads = Vec::new();
    let mut city = None;
    for _ in 0..repeats {
        let t = Instant::now();
        city = Some(City::generate(&one.city)?);
        loads.push(t.elapsed().as_secs_f64());
    }
    let city = city.ok_or("no load")?;
    let g = city.roads().graph().ok_or("no street graph")?;
    println!(
        "load the Helsinki district: {:.1} ms (median of {repeats}; {} prisms, {} street nodes)",
        1e3 * median(loads),
        city.prisms().len(),
        g.nodes().len()
    );
    // User-to-UAV links, as in the geometry bench: a ground point and a UAV within
    // 300 m, in the flight band.
    let (w, h) = (city.config().size_x_m, city.config().size_y_m);
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let segs: Vec<(Point3, Point3)> = (0..200_000)
        .map(|_| {
            let (x, y) = (rng.random_range(0.0..w), rng.random_range(0.0..h));
            let b = Point3::new(
                (x + rng.random_range(-300.0..300.0)).clamp(0.0, w),
                (y + rng.random_range(-300.0..300.0)).clamp(0.0, h),
                rng.random_range(80.0..120.0),
            );
            (Point3::new(x, y, 0.0), b)
        })
        .collect();
    let bounds: Vec<_> = city.prisms().iter().map(|p| *p.bounds()).collect();
    let n = bounds.len();
    let boxes_city = City::generate(&CityConfig { buildings_per_block: n.div_ceil(36), ..CityConfig::default() })?;
    let seg_box: Vec<(Point3, Point3)> = segs
        .iter()
        .map(|(a, b)| {
            let s = |p: &Point3| Point3::new(p.x * 620.0 / w, p.y * 620.0 / h, p.z);
            (s(a), s(b))
        })
        .collect();
    let rows = [
        ("Helsinki prisms", qps(city.los(), &segs, repeats), n),
        ("their bounding boxes", qps(&LineOfSight::new(bounds), &segs, repeats), n),
        ("box city (620 m, drawn)", qps(boxes_city.los(), &seg_box, repeats), boxes_city.buildings().len()),
    ];
    println!("\n| line of sight | buildings | queries per second | blocked |\n|---|---|---|---|");
    for (name, (q, blocked), n) in rows {
        println!("| {name} | {n} | {:.2} M | {:.0}% |", q / 1e6, 100.0 * blocked);
    }
    // The open city (no buildings: every link clear) bounds the channel's share: a
    // clear link costs its fading and phases, a blocked one much less.
    let open =
        |cfg: UavIrsConfig| UavIrsConfig { city: CityConfig { buildings_per_block: 0, ..cfg.city.clone() }, ..cfg };
    println!("\n| env | users | steps per second | user links clear |\n|---|---|---|---|");
    for (name, cfg) in [
        ("Helsinki", one),
        ("Helsinki", five),
        ("box city (paper)", UavIrsConfig::single_user()),
        ("box city (paper)", UavIrsConfig::multi_user(5)?),
        ("open city (no buildings)", open(UavIrsConfig::single_user())),
        ("open city (no buildings)", open(UavIrsConfig::multi_user(5)?)),
    ] {
        let (rate, clear) = steps_per_s(&cfg, repeats)?;
        println!("| {name} | {} | {:.0} k | {:.0}% |", cfg.users_m.len(), rate / 1e3, 100.0 * clear);
    }
    Ok(())
}

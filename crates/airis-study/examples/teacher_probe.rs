//! Issues 28 and 39's teacher diagnostic: how much of the causal planner's return a
//! policy cloned from a planner's flights keeps (with DAgger rounds if the variant or
//! the arguments ask), before any RL, on the 20 held-out episodes.
//!
//! `cargo run --release -p airis-study --example teacher_probe -- <variant.toml> <seed> [epochs] [episodes] [dagger_rounds] [--scenario FILE --planners CSV]`
//! prints the fit, the held-out return, the fraction of the causal planner's return
//! on the same episodes (by default results/planner_gap's single-user planners), the
//! flight (speed, energy, altitude, blocked fraction, users served per slot, wall
//! violations) and the cost of one decision.

use airis_env::Env;
use airis_rl::{Learner, Trainer};
use airis_study::Variant;
use airis_study::spec::RunSpec;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let all: Vec<String> = std::env::args().collect();
    let flag = |name: &str| all.iter().position(|a| a == name).and_then(|i| all.get(i + 1)).cloned();
    // Positional arguments: everything that is neither a flag nor a flag's value.
    let mut args = vec![all[0].clone()];
    let mut i = 1;
    while i < all.len() {
        if all[i].starts_with("--") {
            i += 2;
        } else {
            args.push(all[i].clone());
            i += 1;
        }
    }
    let variant = Variant::from_file(&args[1])?;
    let seed: u64 = args[2].parse()?;
    let mut teacher = variant.teacher.clone().ok_or("the variant has no [teacher]")?;
    if let Some(e) = args.get(3) {
        teacher.warm_start.epochs = e.parse()?;
    }
    if let Some(e) = args.get(4) {
        teacher.episodes = e.parse()?;
    }
    if let Some(e) = args.get(5) {
        teacher.dagger_rounds = e.parse()?;
    }
    let (scenario_name, scenario) = match flag("--scenario") {
        Some(f) => ("scenario".to_string(), airis_env::UavIrsConfig::from_file(&f)?),
        None => ("single_user".to_string(), airis_env::UavIrsConfig::single_user()),
    };
    let planners = flag("--planners").unwrap_or_else(|| "results/planner_gap/planners/single_user.csv".into());
    let spec =
        RunSpec { variant: variant.clone(), scenario_name, scenario, seed, episodes: 3000, eval: Default::default() };
    let env_cfg = spec.env_config();
    let airis_rl::AlgoConfig::Ppo(cfg) = spec.learner_config()? else { return Err("a ppo variant".into()) };
    let envs = (0..cfg.n_envs).map(|_| airis_env::UavIrsEnv::new(env_cfg.clone())).collect::<Result<Vec<_>, _>>()?;
    let mut t = Trainer::new(envs, cfg)?;
    let report = airis_study::teacher::warm_start(&mut t, &env_cfg, &teacher, seed)?;
    let (fit, teacher_ret) = (report.fit, report.mean_return);
    // The 20 held-out episodes, with the altitude and the users served per slot.
    let mut policy = Learner::policy(&t)?;
    let mut env = airis_env::UavIrsEnv::new(env_cfg.clone())?;
    let (mut alt, mut served, mut slots, mut decisions, mut decide_s) = (0.0, 0.0, 0usize, 0usize, 0.0);
    // Violations by the bound they pushed through: floor, ceiling, side.
    let (lo, hi) = env.city().flight_box();
    let mut walls = [0usize; 3];
    let rows = airis_study::eval::evaluate_policy(policy.as_mut(), &env_cfg, 20, 0)?;
    for k in 0..20 {
        let seed =
            airis_env::seeding::child_seed(airis_env::seeding::HELD_OUT_ROOT, airis_env::SeedPurpose::HeldOut, k);
        let mut obs = env.reset(Some(seed)).0.to_vec();
        let mut state = policy.initial_state();
        loop {
            let t0 = std::time::Instant::now();
            let (a, next) = policy.act(&obs, state);
            decide_s += t0.elapsed().as_secs_f64();
            decisions += 1;
            state = next;
            let s = env.step(&a)?;
            alt += s.info.uav_m[2];
            if s.info.violation {
                let (z, q) = (s.info.uav_m[2], s.info.uav_m);
                let side = q[0] <= lo.x || q[0] >= hi.x || q[1] <= lo.y || q[1] >= hi.y;
                walls[if side {
                    2
                } else if z <= lo.z {
                    0
                } else {
                    1
                }] += 1;
            }
            served += s.info.user_los.iter().filter(|l| s.info.source_los && **l).count() as f64;
            slots += 1;
            if s.done() {
                break;
            }
            obs = s.obs.to_vec();
        }
    }
    let mean = |f: &dyn Fn(&airis_study::eval::EvalRow) -> f64| rows.iter().map(f).sum::<f64>() / rows.len() as f64;
    let causal: f64 = std::fs::read_to_string(&planners)?
        .lines()
        .skip(1)
        .filter(|l| l.starts_with("causal,"))
        .take(20)
        .map(|l| l.split(',').nth(3).and_then(|x| x.parse::<f64>().ok()).unwrap_or(f64::NAN))
        .sum();
    let ret = mean(&|r| r.m.ret);
    println!(
        "seed {seed} epochs {} demos {} dagger {:?} (teacher {teacher_ret:.2}, {:.0} s, {} steps) fit actor mse {:.4} nll {:.3} value {:.3} | held-out {ret:.2}, fraction {:.3}, speed {:.2}, energy {:.1}, altitude {:.1}, blocked {:.3}, served {:.2}, violations {:.1} (floor {:.1}, ceiling {:.1}, side {:.1}), decision {:.1} us",
        teacher.warm_start.epochs,
        teacher.episodes,
        report.dagger_returns.iter().map(|r| (r * 100.0).round() / 100.0).collect::<Vec<_>>(),
        report.wall_s,
        report.steps,
        fit.actor_mse,
        fit.actor_nll,
        fit.value_mse,
        ret * 20.0 / causal,
        mean(&|r| r.m.speed_m_s),
        mean(&|r| r.m.energy_j),
        alt / slots as f64,
        mean(&|r| r.m.blocked),
        served / slots as f64,
        mean(&|r| r.m.violations),
        walls[0] as f64 / 20.0,
        walls[1] as f64 / 20.0,
        walls[2] as f64 / 20.0,
        1e6 * decide_s / decisions as f64,
    );
    Ok(())
}

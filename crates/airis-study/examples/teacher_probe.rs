//! Issue 28's teacher diagnostic: how much of the causal planner's return a policy
//! cloned from its flights keeps, before any RL, on the 20 held-out episodes.
//!
//! `cargo run --release -p airis-study --example teacher_probe -- <variant.toml> <seed> [epochs] [episodes] [dagger_rounds]`
//! prints the fit and the held-out return, and the fraction of the committed causal
//! planner's return on the same episodes (results/planner_gap).

use airis_rl::{Learner, Trainer};
use airis_study::Variant;
use airis_study::spec::RunSpec;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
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
    let spec = RunSpec {
        variant: variant.clone(),
        scenario_name: "single_user".into(),
        scenario: airis_env::UavIrsConfig::single_user(),
        seed,
        episodes: 3000,
        eval: Default::default(),
    };
    let env_cfg = spec.env_config();
    let airis_rl::AlgoConfig::Ppo(cfg) = spec.learner_config()? else { return Err("a ppo variant".into()) };
    let envs = (0..cfg.n_envs).map(|_| airis_env::UavIrsEnv::new(env_cfg.clone())).collect::<Result<Vec<_>, _>>()?;
    let mut t = Trainer::new(envs, cfg)?;
    let report = airis_study::teacher::warm_start(&mut t, &env_cfg, &teacher, seed)?;
    let (fit, teacher_ret) = (report.fit, report.mean_return);
    let rows = airis_study::eval::evaluate_policy(Learner::policy(&t)?.as_mut(), &env_cfg, 20, 0)?;
    let mean = |f: &dyn Fn(&airis_study::eval::EvalRow) -> f64| rows.iter().map(f).sum::<f64>() / rows.len() as f64;
    let causal: f64 = std::fs::read_to_string("results/planner_gap/planners/single_user.csv")?
        .lines()
        .skip(1)
        .filter(|l| l.starts_with("causal,"))
        .take(20)
        .map(|l| l.split(',').nth(3).and_then(|x| x.parse::<f64>().ok()).unwrap_or(f64::NAN))
        .sum();
    let ret = mean(&|r| r.m.ret);
    println!(
        "seed {seed} epochs {} demos {} dagger {:?} (teacher {teacher_ret:.2}, {:.0} s) fit actor {:.4} value {:.3} | held-out {ret:.2}, fraction {:.3}, speed {:.2}, energy {:.1}, blocked {:.3}",
        teacher.warm_start.epochs,
        teacher.episodes,
        report.dagger_returns.iter().map(|r| (r * 100.0).round() / 100.0).collect::<Vec<_>>(),
        report.wall_s,
        fit.actor_mse,
        fit.value_mse,
        ret * 20.0 / causal,
        mean(&|r| r.m.speed_m_s),
        mean(&|r| r.m.energy_j),
        mean(&|r| r.m.blocked),
    );
    Ok(())
}

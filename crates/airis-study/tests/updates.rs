//! Every run writes `updates.csv`: one row per update with the algorithm's metrics.

use airis_env::UavIrsConfig;
use airis_study::{RunSpec, Variant};
use indicatif::ProgressBar;

fn run(variant: &str, episodes: usize) -> Vec<Vec<String>> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let spec = RunSpec {
        variant: Variant::from_file(root.join("configs").join(variant)).unwrap(),
        scenario_name: "tiny".into(),
        scenario: UavIrsConfig { horizon: 50, ..UavIrsConfig::single_user() },
        seed: 3,
        episodes,
        eval: airis_study::eval::EvalProtocol { every: 0, episodes: 1 },
    };
    let dir = std::env::temp_dir().join(format!("airis-updates-{variant}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    airis_study::run_one(&spec, &dir, &ProgressBar::hidden(), None, Default::default()).unwrap();
    let text = std::fs::read_to_string(dir.join("updates.csv")).unwrap();
    std::fs::remove_dir_all(&dir).ok();
    text.lines().map(|l| l.split(',').map(String::from).collect()).collect()
}

#[test]
fn ppo_and_offpolicy_runs_write_their_update_metrics() {
    let ppo = run("ppo_pc.toml", 48);
    assert_eq!(ppo[0][..4], ["update", "steps", "learning_rate", "policy_loss"]);
    assert!(ppo[0].contains(&"explained_variance".to_string()) && ppo[0].contains(&"std".to_string()));
    // 48 episodes of 50 slots in rollouts of 2 x 600 steps: 2 updates.
    assert_eq!(ppo.len(), 1 + 2);
    let std_col = ppo[0].iter().position(|c| c == "std").unwrap();
    let std: f64 = ppo[1][std_col].parse().unwrap();
    assert!((std - (-2.0f64).exp()).abs() < 0.01, "the first update's std is the initial e^-2: {std}");
    let td3 = run("td3.toml", 30);
    assert_eq!(td3[0], ["update", "steps", "gradient_steps", "critic_loss", "q_mean", "actor_loss", "alpha", "sps"]);
    let last = td3.last().unwrap();
    assert!(last[3].parse::<f64>().unwrap().is_finite() && last[5].parse::<f64>().unwrap().is_finite());
    assert_eq!(last[6], "NaN", "TD3 has no alpha");
    let steps: Vec<usize> = td3[1..].iter().map(|r| r[1].parse().unwrap()).collect();
    assert!(steps.windows(2).all(|w| w[0] < w[1]) && *steps.last().unwrap() == 30 * 50);
}

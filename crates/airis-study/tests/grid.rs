//! A study's run grid: seeds from the study's first, and per-scenario variant lists.

use airis_env::UavIrsConfig;
use airis_study::{StudyDef, Variant};

fn variant(name: &str) -> Variant {
    Variant::from_toml_str(&format!(
        "name = \"{name}\"\nphase_mode = \"control\"\n[learner]\nalgo = \"ppo\"\nn_envs = 1\n"
    ))
    .unwrap()
}

#[test]
fn only_restricts_the_listed_scenarios_and_seeds_start_at_first_seed() {
    let def = StudyDef {
        name: "t".into(),
        variants: vec![variant("A"), variant("B")],
        scenarios: vec![
            ("big".into(), UavIrsConfig::multi_user(3).unwrap()),
            ("small".into(), UavIrsConfig::single_user()),
        ],
        quick_episodes: 1,
        first_seed: 101,
        only: vec![("small".into(), vec!["A".into()])],
    };
    let runs = def.runs(2, 7);
    let cells: Vec<(String, String, u64)> =
        runs.iter().map(|r| (r.variant.name.clone(), r.scenario_name.clone(), r.seed)).collect();
    let want: Vec<(String, String, u64)> = [
        ("A", "big", 101),
        ("A", "big", 102),
        ("A", "small", 101),
        ("A", "small", 102),
        ("B", "big", 101),
        ("B", "big", 102),
    ]
    .iter()
    .map(|(v, s, k)| (v.to_string(), s.to_string(), *k))
    .collect();
    assert_eq!(cells, want);
    assert!(runs.iter().all(|r| r.episodes == 7));
}

//! Learning and reproducibility tests. They assert learning results; CI runs these
//! short budgets, and `examples/ppo_pendulum.rs` runs the full ones.

use airis_env::Pendulum;
use airis_rl::ppo::checkpoint;
use airis_rl::ppo::rollout::Rollout;
use airis_rl::{ActorKind, NoCallback, PpoConfig, Trainer};

fn random_return(episodes: usize) -> f64 {
    airis_env::random_policy_return(&mut Pendulum::new(), episodes, 99).unwrap()
}

fn trainer(cfg: PpoConfig) -> Trainer<Pendulum> {
    Trainer::new((0..cfg.n_envs).map(|_| Pendulum::new()).collect(), cfg).unwrap()
}

#[test]
fn ppo_learns_pendulum_on_a_short_budget() {
    let cfg = PpoConfig { total_steps: 40_960, ..PpoConfig::pendulum() };
    let mut t = trainer(cfg);
    t.run(&mut NoCallback).unwrap();
    let eval = t.agent().evaluate(&mut Pendulum::new(), 10, 10_000).unwrap();
    let mean = eval.iter().sum::<f64>() / 10.0;
    let random = random_return(10);
    println!("ppo 40k: eval {mean:.1}, random {random:.1}");
    // Random play scores about -1200; a policy that swings up and balances beats -600.
    assert!(mean > -600.0, "eval mean {mean} (random {random})");
}

#[test]
fn recurrent_ppo_clearly_beats_a_random_policy_on_pendulum() {
    // LSTM: the Mogrifier costs about twice as much per step and learns alike;
    // `examples/ppo_pendulum.rs --actor mogrifier` runs it.
    {
        let actor = ActorKind::Lstm;
        let cfg = PpoConfig { total_steps: 61_440, actor, n_steps: 1024, seq_len: 16, ..PpoConfig::pendulum() };
        let mut t = trainer(cfg);
        t.run(&mut NoCallback).unwrap();
        let eval = t.agent().evaluate(&mut Pendulum::new(), 10, 10_000).unwrap();
        let mean = eval.iter().sum::<f64>() / 10.0;
        let random = random_return(10);
        println!("{actor:?} 61k: eval {mean:.1}, random {random:.1}");
        assert!(mean > random + 500.0, "{actor:?}: eval mean {mean} vs random {random}");
    }
}

#[test]
fn same_seed_gives_the_same_training_curve() {
    let cfg = PpoConfig { total_steps: 8192, n_steps: 512, ..PpoConfig::pendulum() };
    let mut a = trainer(cfg.clone());
    let mut b = trainer(cfg.clone());
    a.run(&mut NoCallback).unwrap();
    b.run(&mut NoCallback).unwrap();
    assert!(!a.log.episodes.is_empty());
    assert_eq!(a.log.episodes, b.log.episodes);
    // The update statistics agree too, apart from their wall times.
    assert!(!a.log.updates.is_empty() && a.log.update_names == b.log.update_names);
    for name in a.log.update_names.iter().filter(|n| !n.ends_with("_s")) {
        assert_eq!(a.log.column(name), b.log.column(name), "update metric {name}");
    }
    let mut c = trainer(PpoConfig { seed: 2, ..cfg });
    c.run(&mut NoCallback).unwrap();
    assert_ne!(a.log.episodes, c.log.episodes);
}

fn synthetic_rollout(od: usize, ad: usize, n: usize, t: usize) -> Rollout {
    let len = n * t;
    let f = |k: usize, s: f32| (0..k).map(|i| ((i as f32) * s).sin()).collect::<Vec<f32>>();
    Rollout {
        obs_dim: od,
        act_dim: ad,
        hidden: 0,
        n_envs: n,
        obs: f(len * od, 0.37),
        actions: f(len * ad, 0.91),
        logp: f(len, 0.13).iter().map(|v| v - 2.0).collect(),
        rewards: f(len, 0.05),
        dones: vec![false; len],
        starts: vec![false; len],
        values: f(len, 0.07),
        h: vec![],
        c: vec![],
        advantages: f(len, 0.29),
        returns: f(len, 0.17),
    }
}

#[test]
fn save_load_and_continue_yields_the_same_next_update() {
    let cfg = PpoConfig { n_envs: 2, n_steps: 64, minibatch_size: 32, epochs: 2, ..PpoConfig::pendulum() };
    let mut learner = airis_rl::PpoLearner::new(cfg.clone(), 3, 1).unwrap();
    let ro = synthetic_rollout(3, 1, 2, 64);
    let orders: Vec<Vec<usize>> = (0..2).map(|e| (0..128).map(|i| (i * 37 + e * 11) % 128).collect()).collect();
    learner.update(&ro, 1e-3, &orders, 0).unwrap();
    let dir = std::env::temp_dir().join(format!("airis-rl-ckpt-{}", std::process::id()));
    checkpoint::save(&dir, &learner, 3, 1, &serde_json::json!({"note": "test"})).unwrap();
    let (mut loaded, ck) = checkpoint::load(&dir, Some(&cfg)).unwrap();
    assert_eq!(ck.extra::<serde_json::Value>().unwrap()["note"], "test");
    let a = learner.update(&ro, 1e-3, &orders, 1).unwrap();
    let b = loaded.update(&ro, 1e-3, &orders, 1).unwrap();
    assert_eq!(a, b, "the next update differs after a save and load");
    // A checkpoint from another config is refused, naming the cause.
    let other = PpoConfig { learning_rate: 5e-4, ..cfg };
    let e = checkpoint::load(&dir, Some(&other)).unwrap_err().to_string();
    assert!(e.contains("another config"), "{e}");
    // A corrupted payload is detected by the checksum.
    let p = dir.join("model.bin");
    let mut bytes = std::fs::read(&p).unwrap();
    let k = bytes.len() / 2;
    bytes[k] ^= 0xff;
    std::fs::write(&p, bytes).unwrap();
    let e = checkpoint::load(&dir, None).unwrap_err().to_string();
    assert!(e.contains("checksum"), "{e}");
    std::fs::remove_dir_all(&dir).ok();
}

/// Runs `cfg` to its budget in one go, and again with a save after update `at`,
/// the trainer dropped and a new one resumed from the checkpoint; the two logs and
/// final policies must be identical.
fn assert_resume_is_exact(cfg: PpoConfig, at: usize, tag: &str) {
    let mut whole = trainer(cfg.clone());
    whole.run(&mut NoCallback).unwrap();
    let dir = std::env::temp_dir().join(format!("airis-rl-resume-{tag}-{}", std::process::id()));
    let mut first = trainer(cfg.clone());
    for _ in 0..at {
        first.rollout_and_update(&mut NoCallback).unwrap();
    }
    first.save_checkpoint(&dir, serde_json::json!({"rows": first.log.episodes.len()})).unwrap();
    drop(first);
    let envs = (0..cfg.n_envs).map(|_| Pendulum::new()).collect();
    let (mut resumed, user) = Trainer::resume(envs, cfg, &dir).unwrap();
    assert_eq!(resumed.updates(), at);
    assert!(user["rows"].as_u64().is_some());
    resumed.run(&mut NoCallback).unwrap();
    assert!(!whole.log.episodes.is_empty());
    assert_eq!(whole.log.episodes, resumed.log.episodes, "{tag}: episodes differ after resume");
    assert_eq!(whole.steps(), resumed.steps());
    let a = whole.agent().evaluate(&mut Pendulum::new(), 2, 77).unwrap();
    let b = resumed.agent().evaluate(&mut Pendulum::new(), 2, 77).unwrap();
    assert_eq!(a, b, "{tag}: final policies differ after resume");
    std::fs::remove_dir_all(&dir).ok();
}

#[test]
fn resumed_trainer_ends_exactly_like_an_uninterrupted_run() {
    // MLP with NECSA (table, bounds and half-finished episodes' traces in the state).
    let necsa = Some(airis_rl::NecsaConfig { step: 2, ..Default::default() });
    let cfg = PpoConfig { total_steps: 4 * 4 * 150, n_steps: 150, necsa, ..PpoConfig::pendulum() };
    assert_resume_is_exact(cfg, 2, "mlp-necsa");
    // LSTM: the recurrent states of the running episodes are in the state.
    let cfg = PpoConfig {
        total_steps: 2 * 4 * 128,
        n_steps: 128,
        actor: ActorKind::Lstm,
        seq_len: 16,
        ..PpoConfig::pendulum()
    };
    assert_resume_is_exact(cfg, 1, "lstm");
}

/// A config naming the ndarray backend in a build without it is refused by name
/// (the learners train on the native engine; the backend only serves burn's side).
#[cfg(not(feature = "ndarray"))]
#[test]
fn ndarray_backend_without_its_feature_is_a_clear_error() {
    let e = airis_rl::BackendKind::Ndarray.check().unwrap_err().to_string();
    assert!(e.contains("ndarray") && e.contains("feature"), "{e}");
    let cfg = PpoConfig { backend: airis_rl::BackendKind::Ndarray, ..PpoConfig::pendulum() };
    let e = Trainer::new(vec![Pendulum::new()], cfg).unwrap_err().to_string();
    assert!(e.contains("ndarray") && e.contains("feature"), "{e}");
}

/// The categorical head (21 torques from -2 to 2) learns Pendulum on the budget the
/// Gaussian head gets; its runs repeat exactly, and resume exactly.
#[test]
fn ppo_with_a_categorical_head_learns_pendulum_and_resumes_exactly() {
    let cfg = PpoConfig { total_steps: 40_960, action_bins: 21, ..PpoConfig::pendulum() };
    let mut t = trainer(cfg);
    t.run(&mut NoCallback).unwrap();
    let eval = t.agent().evaluate(&mut Pendulum::new(), 10, 10_000).unwrap();
    let mean = eval.iter().sum::<f64>() / 10.0;
    let random = random_return(10);
    println!("categorical ppo 40k: eval {mean:.1}, random {random:.1}");
    assert!(mean > -600.0, "eval mean {mean} (random {random})");
    let cfg = PpoConfig { total_steps: 3 * 2 * 256, n_steps: 256, action_bins: 9, ..PpoConfig::pendulum() };
    assert_resume_is_exact(cfg, 1, "categorical");
}

//! A table of bad inputs across the crates: each must give a typed error whose
//! message names the field, and none may panic.

use airis::channel::{ChannelConfig, ChannelModel, PhaseShifts};
use airis::energy::{PropulsionConfig, PropulsionModel};
use airis::env::{Env, Pendulum, Snapshot, UavIrsConfig, UavIrsEnv};
use airis::geom::{Building, City, CityConfig, Point3};
use airis::rl::ppo::checkpoint;
use airis::rl::{LoopConfig, NecsaConfig, OffPolicyConfig, PpoConfig, SacConfig, Trainer};
use airis::study::{Variant, parse_shard};

/// `(name, what the message must contain, the case)`; a case returns the error
/// message, or `None` if the input was accepted.
type Case = (&'static str, &'static str, Box<dyn Fn() -> Option<String>>);

fn err<T, E: std::fmt::Display>(r: Result<T, E>) -> Option<String> {
    r.err().map(|e| e.to_string())
}

/// A one-env PPO config small enough to build and checkpoint in milliseconds.
fn tiny_pendulum_ppo() -> PpoConfig {
    PpoConfig { n_envs: 1, n_steps: 32, minibatch_size: 32, ..PpoConfig::pendulum() }
}

/// Rewrites the checkpoint file `name` in `dir` with `bytes` and its entry in the
/// envelope, as a deliberate editor would.
fn reseal(dir: &std::path::Path, name: &str, bytes: &[u8]) {
    std::fs::write(dir.join(name), bytes).unwrap();
    let p = dir.join("state.json");
    let mut env: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(&p).unwrap()).unwrap();
    let files = env["files"].as_array_mut().unwrap();
    let entry = files.iter_mut().find(|f| f["name"] == name).unwrap();
    entry["bytes"] = serde_json::json!(bytes.len());
    entry["fnv"] = serde_json::json!(airis_validate::fnv1a_hex(bytes));
    std::fs::write(&p, serde_json::to_string(&env).unwrap()).unwrap();
}

/// Edits the JSON of the checkpoint file `name` in `dir` with `edit`, and reseals it.
fn edit_json(dir: &std::path::Path, name: &str, edit: impl FnOnce(&mut serde_json::Value)) {
    let mut v: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join(name)).unwrap()).unwrap();
    edit(&mut v);
    reseal(dir, name, &serde_json::to_vec(&v).unwrap());
}

/// Saves a tiny Pendulum trainer checkpoint, edits its trainer state with `edit`,
/// recomputes the checksum, and resumes it.
fn edited_resume(tag: &str, edit: fn(&mut serde_json::Value)) -> Option<String> {
    let cfg = tiny_pendulum_ppo();
    let mut t = Trainer::new(vec![Pendulum::new()], cfg.clone()).unwrap();
    t.rollout_and_update(&mut airis::rl::NoCallback).unwrap();
    let dir = std::env::temp_dir().join(format!("airis-edit-{tag}-{}", std::process::id()));
    t.save_checkpoint(&dir, serde_json::Value::Null).unwrap();
    edit_json(&dir, "extra.json", edit);
    let r = err(Trainer::resume(vec![Pendulum::new()], cfg, &dir));
    std::fs::remove_dir_all(&dir).ok();
    r
}

/// A small SAC learner on Pendulum for checkpoint edits: two episodes of 200 steps.
fn tiny_offpolicy() -> (OffPolicyConfig<SacConfig>, airis::rl::OffPolicy<Pendulum, airis::rl::Sac>) {
    let run = LoopConfig {
        total_steps: 1000,
        learning_starts: 50,
        buffer_size: 1000,
        batch_size: 16,
        steps_per_iteration: 200,
        ..Default::default()
    };
    let cfg = OffPolicyConfig { run, algo: SacConfig { hidden: vec![8, 8], ..Default::default() } };
    let mut t = airis::rl::OffPolicy::new(Pendulum::new(), cfg.clone()).unwrap();
    for _ in 0..2 {
        t.iterate(&mut airis::rl::NoCallback).unwrap();
    }
    (cfg, t)
}

/// Saves [`tiny_offpolicy`]'s checkpoint, lets `edit` change its loop state (the JSON
/// `extra`) and its `buffer.bin` bytes, recomputes the checksum as a deliberate
/// editor would, and resumes it.
fn edited_offpolicy_resume(tag: &str, edit: fn(&mut serde_json::Value, &mut Vec<u8>)) -> Option<String> {
    let (cfg, t) = tiny_offpolicy();
    let dir = std::env::temp_dir().join(format!("airis-offedit-{tag}-{}", std::process::id()));
    t.save_checkpoint(&dir, serde_json::Value::Null).unwrap();
    let mut buffer = std::fs::read(dir.join("buffer.bin")).unwrap();
    edit_json(&dir, "extra.json", |v| edit(v, &mut buffer));
    reseal(&dir, "buffer.bin", &buffer);
    let r = err(airis::rl::OffPolicy::<_, airis::rl::Sac>::resume(Pendulum::new(), cfg, &dir));
    std::fs::remove_dir_all(&dir).ok();
    r
}

/// [`tiny_offpolicy`]'s checkpoint with `buffer.bin` replaced by a link to `target`.
#[cfg(unix)]
fn linked_buffer_resume(target: &str) -> Option<String> {
    let (cfg, t) = tiny_offpolicy();
    let dir = std::env::temp_dir().join(format!("airis-offlink-{}", std::process::id()));
    t.save_checkpoint(&dir, serde_json::Value::Null).unwrap();
    std::fs::remove_file(dir.join("buffer.bin")).unwrap();
    std::os::unix::fs::symlink(target, dir.join("buffer.bin")).unwrap();
    let r = err(airis::rl::OffPolicy::<_, airis::rl::Sac>::resume(Pendulum::new(), cfg, &dir));
    std::fs::remove_dir_all(&dir).ok();
    r
}

/// A tiny study of seeds 1 and 2 whose shard 0 of 2 ran at 2 episodes, then shard
/// 1 of 2 at `episodes`.
fn other_shard_with_episodes(episodes: usize) -> Option<String> {
    let variant = Variant::from_toml_str(
        "name = \"t\"\nphase_mode = \"control\"\n[learner]\nalgo = \"ppo\"\nn_envs = 1\nn_steps = 10\nminibatch_size = 10\n",
    )
    .unwrap();
    let scenario = UavIrsConfig { horizon: 10, ..UavIrsConfig::single_user() };
    let grid = |e| airis::study::grid(std::slice::from_ref(&variant), &[("s".into(), scenario.clone())], &[1, 2], e);
    let out = std::env::temp_dir().join(format!("airis-shards-{episodes}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let opts = |shard| airis::study::RunOptions {
        out: out.clone(),
        jobs: 1,
        shard,
        progress: false,
        checkpoint_every: 0,
        fresh: false,
    };
    airis::study::run_study(&grid(2), &opts((0, 2))).unwrap();
    let r = err(airis::study::run_study(&grid(episodes), &opts((1, 2))));
    std::fs::remove_dir_all(&out).ok();
    r
}

/// A finished tiny run in a fresh folder, then `run_one` again with `seed`.
fn rerun_with_seed(seed: u64) -> Option<String> {
    let variant = Variant::from_toml_str(
        "name = \"t\"\nphase_mode = \"control\"\n[learner]\nalgo = \"ppo\"\nn_envs = 1\nn_steps = 10\nminibatch_size = 10\n",
    )
    .unwrap();
    let scenario = UavIrsConfig { horizon: 10, ..UavIrsConfig::single_user() };
    let spec = |seed| airis::study::RunSpec {
        variant: variant.clone(),
        scenario_name: "s".into(),
        scenario: scenario.clone(),
        seed,
        episodes: 1,
        eval: Default::default(),
    };
    let dir = std::env::temp_dir().join(format!("airis-rerun-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    let bar = indicatif::ProgressBar::hidden();
    airis::study::run_one(&spec(1), &dir, &bar, None, Default::default()).unwrap();
    let r = err(airis::study::run_one(&spec(seed), &dir, &bar, None, Default::default()));
    std::fs::remove_dir_all(&dir).ok();
    r
}

/// Saves a tiny recurrent (GRU) Pendulum PPO checkpoint after one update, edits its
/// `adam.json` with `edit` and reseals it, and resumes it.
fn edited_adam_resume(tag: &str, edit: fn(&mut serde_json::Value)) -> Option<String> {
    let cfg = PpoConfig { actor: airis::rl::ActorKind::Gru, rnn_hidden: 8, seq_len: 8, ..tiny_pendulum_ppo() };
    let mut t = Trainer::new(vec![Pendulum::new()], cfg.clone()).unwrap();
    t.rollout_and_update(&mut airis::rl::NoCallback).unwrap();
    let dir = std::env::temp_dir().join(format!("airis-adam-{tag}-{}", std::process::id()));
    t.save_checkpoint(&dir, serde_json::Value::Null).unwrap();
    edit_json(&dir, "adam.json", edit);
    let r = err(Trainer::resume(vec![Pendulum::new()], cfg, &dir));
    std::fs::remove_dir_all(&dir).ok();
    r
}

/// A run spec of the small PPO variant `variant_toml` on the single-user scenario
/// edited by `scenario`, checked as a run checks it before writing anything.
fn spec_check(variant_toml: &str, scenario: fn(&mut UavIrsConfig)) -> Option<String> {
    let variant = match Variant::from_toml_str(variant_toml) {
        Ok(v) => v,
        Err(e) => return Some(e.to_string()),
    };
    let mut sc = UavIrsConfig { horizon: 10, ..UavIrsConfig::single_user() };
    scenario(&mut sc);
    let spec = airis::study::RunSpec {
        variant,
        scenario_name: "s".into(),
        scenario: sc,
        seed: 1,
        episodes: 1,
        eval: Default::default(),
    };
    err(spec.validate())
}

/// A variant of PPO (with `learner` extra lines) and a teacher (`teacher` lines).
fn teacher_variant(learner: &str, teacher: &str) -> String {
    format!(
        "name = \"t\"\nphase_mode = \"control\"\n[teacher]\nepisodes = 2\n{teacher}\n[learner]\nalgo = \"ppo\"\nn_envs = 1\nn_steps = 10\nminibatch_size = 10\n{learner}\n"
    )
}

fn cases() -> Vec<Case> {
    let city = |f: fn(&mut CityConfig)| {
        let mut c = CityConfig::default();
        f(&mut c);
        err(City::generate(&c))
    };
    let scen = |f: fn(&mut UavIrsConfig)| {
        let mut c = UavIrsConfig::single_user();
        f(&mut c);
        err(UavIrsEnv::new(c))
    };
    let chan = |f: fn(&mut ChannelConfig)| {
        let mut c = ChannelConfig::default();
        f(&mut c);
        err(ChannelModel::new(c))
    };
    let energy = |f: fn(&mut PropulsionConfig)| {
        let mut c = PropulsionConfig::default();
        f(&mut c);
        err(PropulsionModel::new(c))
    };
    let ppo = |f: fn(&mut PpoConfig)| {
        let mut c = PpoConfig::default();
        f(&mut c);
        err(c.validate())
    };
    vec![
        ("NaN area", "size_x_m", Box::new(move || city(|c| c.size_x_m = f64::NAN))),
        ("negative road width", "road_width_m", Box::new(move || city(|c| c.road_width_m = -10.0))),
        ("infinite height", "height_max_m", Box::new(move || city(|c| c.height_max_m = f64::INFINITY))),
        ("min height > max", "height_min_m", Box::new(move || city(|c| c.height_min_m = 90.0))),
        ("empty road grid", "road_x_m", Box::new(move || city(|c| c.road_x_m.clear()))),
        ("too many buildings per block", "buildings_per_block", Box::new(move || city(|c| c.buildings_per_block = 60))),
        (
            "zero-size building",
            "min[0]",
            Box::new(|| err(Building::new(Point3::new(1.0, 1.0, 0.0), Point3::new(1.0, 2.0, 3.0)))),
        ),
        (
            "building on a road",
            "road",
            Box::new(|| {
                err(City::from_buildings(
                    &CityConfig::default(),
                    vec![Building::new(Point3::new(200.0, 20.0, 0.0), Point3::new(210.0, 30.0, 5.0)).unwrap()],
                ))
            }),
        ),
        (
            "truncated buildings file",
            "buildings file",
            Box::new(|| err(City::from_json_str(&CityConfig::default(), "{\"buildings\": [{\"min\": [0,0"))),
        ),
        ("empty buildings file", "buildings file", Box::new(|| err(City::from_json_str(&CityConfig::default(), "")))),
        ("zero carrier", "carrier_hz", Box::new(move || chan(|c| c.carrier_hz = 0.0))),
        ("M = 0", "rows", Box::new(move || chan(|c| c.rows = 0))),
        (
            "negative Rician k",
            "fading.k",
            Box::new(move || chan(|c| c.fading = airis::channel::Fading::Rician { k: -1.0 })),
        ),
        ("NaN bandwidth", "bandwidth_hz", Box::new(move || chan(|c| c.bandwidth_hz = f64::NAN))),
        ("wrong phase count", "phases", Box::new(|| err(PhaseShifts::zeros(4).set_angles(&[0.0; 5])))),
        ("negative mass", "mass_kg", Box::new(move || energy(|c| c.mass_kg = -2.0))),
        ("zero tip speed", "tip_speed_m_s", Box::new(move || energy(|c| c.tip_speed_m_s = 0.0))),
        (
            "NaN speed",
            "v_h",
            Box::new(|| err(PropulsionModel::new(PropulsionConfig::default()).unwrap().power_w(f64::NAN, 0.0))),
        ),
        ("user outside the area", "users_m[0]", Box::new(move || scen(|c| c.users_m = vec![[-5.0, 205.0]]))),
        ("user off road", "users_m[0]", Box::new(move || scen(|c| c.users_m = vec![[250.0, 250.0]]))),
        ("Z_min > Z_max", "z_min_m", Box::new(move || scen(|c| c.city.z_min_m = 150.0))),
        ("zero horizon", "horizon", Box::new(move || scen(|c| c.horizon = 0))),
        ("NaN penalty", "penalty", Box::new(move || scen(|c| c.penalty = f64::NAN))),
        ("nine users", "users_m", Box::new(move || scen(|c| c.users_m = vec![[305.0, 205.0]; 9]))),
        (
            "unknown scenario field",
            "unknown field",
            Box::new(|| err(UavIrsConfig::from_toml_str("horizon = 300\nhorizn = 3\n"))),
        ),
        ("wrong scenario type", "invalid type", Box::new(|| err(UavIrsConfig::from_toml_str("horizon = \"long\"\n")))),
        ("truncated scenario JSON", "EOF", Box::new(|| err(UavIrsConfig::from_json_str("{\"horizon\": 30")))),
        (
            "missing scenario file",
            "no-such-file",
            Box::new(|| err(UavIrsConfig::from_file("/nonexistent/no-such-file.toml"))),
        ),
        (
            "wrong action length",
            "length",
            Box::new(|| {
                let mut e = UavIrsEnv::new(UavIrsConfig::single_user()).unwrap();
                e.reset(Some(0));
                err(e.step(&[0.0; 4]))
            }),
        ),
        (
            "NaN action",
            "action[0]",
            Box::new(|| {
                let mut e = Pendulum::new();
                e.reset(Some(0));
                err(e.step(&[f64::NAN]))
            }),
        ),
        ("PPO zero epochs", "epochs", Box::new(move || ppo(|c| c.epochs = 0))),
        ("PPO gamma > 1", "gamma", Box::new(move || ppo(|c| c.gamma = 1.5))),
        ("PPO minibatch > rollout", "minibatch_size", Box::new(move || ppo(|c| c.minibatch_size = 1 << 30))),
        (
            "PPO seq_len not dividing n_steps",
            "seq_len",
            Box::new(move || {
                ppo(|c| {
                    c.actor = airis::rl::ActorKind::Lstm;
                    c.seq_len = 7;
                })
            }),
        ),
        (
            "NECSA grid 0",
            "necsa.grid_num",
            Box::new(move || ppo(|c| c.necsa = Some(NecsaConfig { grid_num: 0, ..Default::default() }))),
        ),
        (
            "SAC tau 0",
            "tau",
            Box::new(|| {
                let run = LoopConfig { tau: 0.0, ..Default::default() };
                err(OffPolicyConfig { run, algo: SacConfig::default() }.validate())
            }),
        ),
        (
            "unknown variant field",
            "unknown field",
            Box::new(|| {
                err(Variant::from_toml_str(
                    "name = \"x\"\nphase_mode = \"control\"\nfoo = 1\n[learner]\nalgo = \"ppo\"\n",
                ))
            }),
        ),
        ("bad shard", "--shard", Box::new(|| err(parse_shard("3/2")))),
        ("checkpoint missing", "state.json", Box::new(|| err(checkpoint::load("/nonexistent/ckpt", None)))),
        (
            "checkpoint from another config",
            "another config",
            Box::new(|| {
                let cfg = PpoConfig { n_envs: 1, n_steps: 64, minibatch_size: 32, ..PpoConfig::pendulum() };
                let learner = airis::rl::PpoLearner::new(cfg.clone(), 3, 1).unwrap();
                let dir = std::env::temp_dir().join(format!("airis-bad-ckpt-{}", std::process::id()));
                checkpoint::save(&dir, &learner, 3, 1, &serde_json::json!({})).unwrap();
                let r = err(checkpoint::load(&dir, Some(&PpoConfig { seed: 99, ..cfg })));
                std::fs::remove_dir_all(&dir).ok();
                r
            }),
        ),
        (
            "truncated checkpoint",
            "corrupt",
            Box::new(|| {
                let cfg = PpoConfig { n_envs: 1, n_steps: 64, minibatch_size: 32, ..PpoConfig::pendulum() };
                let learner = airis::rl::PpoLearner::new(cfg, 3, 1).unwrap();
                let dir = std::env::temp_dir().join(format!("airis-trunc-ckpt-{}", std::process::id()));
                checkpoint::save(&dir, &learner, 3, 1, &serde_json::json!({})).unwrap();
                let p = dir.join("state.json");
                let text = std::fs::read_to_string(&p).unwrap();
                std::fs::write(&p, &text[..text.len() / 2]).unwrap();
                let r = err(checkpoint::load(&dir, None));
                std::fs::remove_dir_all(&dir).ok();
                r
            }),
        ),
        (
            "trainer checkpoint resumed with another config",
            "another config",
            Box::new(|| {
                let cfg = tiny_pendulum_ppo();
                let t = Trainer::new(vec![Pendulum::new()], cfg.clone()).unwrap();
                let dir = std::env::temp_dir().join(format!("airis-resume-cfg-{}", std::process::id()));
                t.save_checkpoint(&dir, serde_json::Value::Null).unwrap();
                let r = err(Trainer::resume(vec![Pendulum::new()], PpoConfig { learning_rate: 5e-5, ..cfg }, &dir));
                std::fs::remove_dir_all(&dir).ok();
                r
            }),
        ),
        (
            "trainer resumed from a missing checkpoint",
            "state.json",
            Box::new(|| {
                let cfg = tiny_pendulum_ppo();
                let dir = std::env::temp_dir().join("airis-no-such-checkpoint");
                err(Trainer::resume(vec![Pendulum::new()], cfg, &dir))
            }),
        ),
        (
            "env snapshot of another user count",
            "walkers",
            Box::new(|| {
                let mut one = UavIrsEnv::new(UavIrsConfig::single_user()).unwrap();
                one.reset(Some(1));
                let mut two = UavIrsEnv::new(UavIrsConfig::multi_user(2).unwrap()).unwrap();
                err(two.restore(&one.snapshot()))
            }),
        ),
        (
            "env snapshot with a walker off the roads",
            "walkers[0]",
            Box::new(|| {
                let mut env = UavIrsEnv::new(UavIrsConfig::single_user()).unwrap();
                env.reset(Some(1));
                let mut s = env.snapshot();
                s.walkers[0].position.x += 3.3;
                s.walkers[0].position.y += 3.3;
                err(env.restore(&s))
            }),
        ),
        // Class 1: a run folder holds one run.
        ("run folder of another seed", "`seed` is 1 there, 2 here", Box::new(|| rerun_with_seed(2))),
        // Class 2: fields in range whose derived quantities overflow, and sizes.
        ("mass 1e308", "hover power", Box::new(move || scen(|c| c.energy.mass_kg = 1e308))),
        ("blade power 1e308", "episode energy", Box::new(move || scen(|c| c.energy.blade_profile_power_w = 1e308))),
        ("tip speed 1e-200", "hover power", Box::new(move || scen(|c| c.energy.tip_speed_m_s = 1e-200))),
        ("slot 1e-320", "the fastest flight", Box::new(move || scen(|c| c.slot_s = 1e-320))),
        ("transmit power 1e308", "largest SNR", Box::new(move || scen(|c| c.channel.tx_power_w = 1e308))),
        ("noise PSD -1e308 dBm/Hz", "noise power", Box::new(move || scen(|c| c.channel.noise_psd_dbm_hz = -1e308))),
        ("city of 1e300 m", "size_x_m", Box::new(move || city(|c| c.size_x_m = 1e300))),
        ("a billion buildings", "buildings_per_block", Box::new(move || city(|c| c.buildings_per_block = 1 << 30))),
        (
            "a thousand roads",
            "road_x_m",
            Box::new(move || city(|c| c.road_x_m = (0..1000).map(|i| i as f64 * 0.5).collect())),
        ),
        ("4096 x 4096 elements", "65536 elements", Box::new(move || chan(|c| (c.rows, c.cols) = (4096, 4096)))),
        ("horizon usize::MAX", "horizon", Box::new(move || scen(|c| c.horizon = usize::MAX))),
        ("PPO hidden 2^40", "hidden", Box::new(move || ppo(|c| c.hidden = vec![1 << 40]))),
        ("PPO a million envs", "n_envs", Box::new(move || ppo(|c| c.n_envs = 1 << 20))),
        (
            "replay buffer of 1e8 x 100-wide transitions",
            "buffer_size",
            Box::new(|| {
                let run = LoopConfig { buffer_size: 100_000_000, total_steps: 100_000_000, ..Default::default() };
                let cfg = OffPolicyConfig { run, algo: SacConfig::default() };
                let env = UavIrsEnv::new(UavIrsConfig {
                    phase_mode: airis::env::PhaseMode::Learned,
                    ..UavIrsConfig::single_user()
                })
                .unwrap();
                err(airis::rl::OffPolicy::<_, airis::rl::Sac>::new(env, cfg))
            }),
        ),
        (
            "episodes x horizon overflow",
            "episodes",
            Box::new(|| {
                let spec = airis::study::RunSpec {
                    variant: airis::variants::get("ppo_pc").unwrap(),
                    scenario_name: "s".into(),
                    scenario: UavIrsConfig::single_user(),
                    seed: 1,
                    episodes: 922_337_203_685_477_581,
                    eval: Default::default(),
                };
                err(spec.learner_config())
            }),
        ),
        (
            "NECSA grid 1e9",
            "necsa.grid_num",
            Box::new(move || ppo(|c| c.necsa = Some(NecsaConfig { grid_num: 1 << 30, ..Default::default() }))),
        ),
        // Class 3: a checkpoint whose checksum was recomputed after an edit.
        (
            "checkpoint with a state of another length",
            "another batch",
            Box::new(|| edited_resume("len", |x| x["starts"] = serde_json::json!([true, false, true]))),
        ),
        (
            "checkpoint with a counter past the budget",
            "counters",
            Box::new(|| edited_resume("ctr", |x| x["update"] = serde_json::json!(1_000_000))),
        ),
        (
            "checkpoint with a NECSA trace of other lengths",
            "NECSA trace",
            Box::new(|| edited_resume("trace", |x| x["traces"][0]["rewards"] = serde_json::json!([1.0, 2.0]))),
        ),
        (
            "checkpoint with a NaN normaliser",
            "normaliser",
            Box::new(|| edited_resume("nan", |x| x["obs_norm"]["stats"]["mean"] = serde_json::json!([0.0, 0.0]))),
        ),
        // Data safety II, class 1: no command destroys a run's data.
        (
            "a study exported onto its own folder",
            "--export",
            Box::new(|| {
                let def = airis::study::StudyDef::single_user("t", vec![airis::variants::get("ppo_pc").unwrap()], 1);
                let dir = std::env::temp_dir().join(format!("airis-export-self-{}", std::process::id()));
                std::fs::create_dir_all(&dir).unwrap();
                let r = err(airis::study::export(&def, &dir, &dir));
                std::fs::remove_dir_all(&dir).ok();
                r
            }),
        ),
        // Data safety II, class 2: a run's identity holds what decides its data.
        ("another shard at another budget", "`episodes` is 2 there, 3 here", Box::new(|| other_shard_with_episodes(3))),
        // Data safety II, class 5: a NaN during training names the config values.
        (
            "PPO learning rate 1e30",
            "learning_rate",
            Box::new(|| {
                let cfg = PpoConfig { learning_rate: 1e30, total_steps: 32 * 20, ..tiny_pendulum_ppo() };
                let mut t = Trainer::new(vec![Pendulum::new()], cfg).unwrap();
                (0..20).find_map(|_| err(t.rollout_and_update(&mut airis::rl::NoCallback)))
            }),
        ),
        // Data safety II, class 3: forged or damaged state, validated beyond its checksum.
        (
            "checkpoint with an empty normaliser variance",
            "`var` has 0 entries",
            Box::new(|| edited_resume("var0", |x| x["obs_norm"]["stats"]["var"] = serde_json::json!([]))),
        ),
        (
            "checkpoint with a negative normaliser variance",
            "`var[1]`",
            Box::new(|| {
                edited_resume("varneg", |x| x["obs_norm"]["stats"]["var"] = serde_json::json!([1.0, -1.0, 1.0]))
            }),
        ),
        (
            "checkpoint with an empty reward-scaler variance",
            "reward scaler",
            Box::new(|| edited_resume("rew0", |x| x["rew"]["stats"]["var"] = serde_json::json!([]))),
        ),
        (
            "off-policy checkpoint with duplicate episode numbers",
            "numbered episode 0",
            Box::new(|| {
                edited_offpolicy_resume("dup", |x, _| x["log"]["episodes"][1]["episode"] = serde_json::json!(0))
            }),
        ),
        (
            "off-policy checkpoint with steps that disagree with its log",
            "counters disagree",
            Box::new(|| edited_offpolicy_resume("steps", |x, _| x["steps"] = serde_json::json!(300))),
        ),
        (
            "off-policy checkpoint with more steps than its buffer holds",
            "400 transitions after 550 steps",
            Box::new(|| {
                edited_offpolicy_resume("more", |x, _| {
                    x["steps"] = serde_json::json!(550);
                    x["updates"] = serde_json::json!(501);
                })
            }),
        ),
        (
            "off-policy checkpoint with too many updates",
            "updates after",
            Box::new(|| edited_offpolicy_resume("upd", |x, _| x["updates"] = serde_json::json!(1))),
        ),
        (
            "off-policy checkpoint with a NaN in buffer.bin",
            "not finite",
            Box::new(|| {
                edited_offpolicy_resume("nan", |_, b| {
                    // The first stored observation value, after the 5 header words and
                    // the first array's length.
                    b[48..52].copy_from_slice(&f32::NAN.to_le_bytes());
                })
            }),
        ),
        (
            "off-policy checkpoint with a terminated flag of 7",
            "terminated flag",
            Box::new(|| {
                edited_offpolicy_resume("term", |_, b| {
                    let n = b.len();
                    b[n - 4..].copy_from_slice(&7.0f32.to_le_bytes());
                })
            }),
        ),
        (
            "off-policy checkpoint with a negative Adam second moment",
            "negative second moment",
            Box::new(|| {
                edited_offpolicy_resume("adam", |x, _| {
                    x["algo"]["actor_opt"]["moments"][0]["v"][0] = serde_json::json!(-1.0)
                })
            }),
        ),
        (
            "off-policy checkpoint with a critic Adam beta of 1.5",
            "betas",
            Box::new(|| {
                edited_offpolicy_resume("beta", |x, _| x["algo"]["critic_opt"]["beta_1"] = serde_json::json!(1.5))
            }),
        ),
        #[cfg(unix)]
        ("buffer.bin linked to /dev/zero", "not a regular file", Box::new(|| linked_buffer_resume("/dev/zero"))),
        // Data safety III, class D: bounds that cover the teacher and the CLI.
        (
            "teacher.search.headings = 1e9",
            "planner.headings",
            Box::new(|| {
                spec_check(
                    &teacher_variant(
                        "",
                        "[teacher.search]\nbeam = 8\nheadings = 1000000000\nclimb_m_s = 5.0\ncell_m = 4.0\nhorizon = 5",
                    ),
                    |_| {},
                )
            }),
        ),
        (
            "teacher.search.cell_m = 5e-324",
            "planner.cell_m",
            Box::new(|| {
                spec_check(
                    &teacher_variant(
                        "",
                        "[teacher.search]\nbeam = 8\nheadings = 8\nclimb_m_s = 5.0\ncell_m = 5e-324\nhorizon = 5",
                    ),
                    |_| {},
                )
            }),
        ),
        (
            "teacher.search.cell_m = 1e308",
            "planner.cell_m",
            Box::new(|| {
                spec_check(
                    &teacher_variant(
                        "",
                        "[teacher.search]\nbeam = 8\nheadings = 8\nclimb_m_s = 5.0\ncell_m = 1e308\nhorizon = 5",
                    ),
                    |_| {},
                )
            }),
        ),
        (
            "a teacher whose search needs 318 GiB",
            "estimated",
            Box::new(|| {
                spec_check(
                    &teacher_variant(
                        "",
                        "[teacher.search]\nbeam = 4096\nheadings = 360\nclimb_m_s = 5.0\ncell_m = 4.0\nhorizon = 300",
                    ),
                    |_| {},
                )
            }),
        ),
        (
            "--jobs 18446744073709551615",
            "--jobs",
            Box::new(|| {
                use clap::Parser;
                let def = airis::study::StudyDef::single_user("t", vec![airis::variants::get("ppo_pc").unwrap()], 1);
                let args = airis::study::StudyArgs::parse_from(["s", "--jobs", "18446744073709551615"]);
                err(airis::study::planned_runs(&def, &args))
            }),
        ),
        // Data safety III, class E: forged optimiser states.
        (
            "recurrent adam.json with no moments",
            "moment pairs",
            Box::new(|| edited_adam_resume("empty", |x| x["moments"] = serde_json::json!([]))),
        ),
        (
            "recurrent adam.json with t = 0 and no moments, after an update",
            "0 optimiser steps after 1 updates",
            Box::new(|| {
                edited_adam_resume("t0m", |x| {
                    x["t"] = serde_json::json!(0);
                    x["moments"] = serde_json::json!([]);
                })
            }),
        ),
        (
            "recurrent adam.json with t = 0",
            "step count 0 with 15 moment pairs",
            Box::new(|| edited_adam_resume("t0", |x| x["t"] = serde_json::json!(0))),
        ),
        (
            "recurrent adam.json with t = 1e12",
            "optimiser steps after 1 updates",
            Box::new(|| edited_adam_resume("t12", |x| x["t"] = serde_json::json!(1_000_000_000_000u64))),
        ),
        (
            "recurrent adam.json with t = 2^64 - 1",
            "step count",
            Box::new(|| edited_adam_resume("tmax", |x| x["t"] = serde_json::json!(u64::MAX))),
        ),
        (
            "recurrent adam.json with epsilon = 1",
            "epsilon",
            Box::new(|| edited_adam_resume("eps", |x| x["epsilon"] = serde_json::json!(1.0))),
        ),
        (
            "recurrent adam.json with beta_1 = 0",
            "betas",
            Box::new(|| edited_adam_resume("b1", |x| x["beta_1"] = serde_json::json!(0.0))),
        ),
        (
            "recurrent adam.json with beta_2 = 0.999999",
            "betas",
            Box::new(|| edited_adam_resume("b2", |x| x["beta_2"] = serde_json::json!(0.999999))),
        ),
        (
            "recurrent adam.json with v = 1e30",
            "plausible",
            Box::new(|| edited_adam_resume("v", |x| x["moments"][0]["v"][0] = serde_json::json!(1e30))),
        ),
        (
            "off-policy checkpoint with empty critic moments",
            "moment pairs",
            Box::new(|| {
                edited_offpolicy_resume("cm", |x, _| x["algo"]["critic_opt"]["moments"] = serde_json::json!([]))
            }),
        ),
        (
            "off-policy checkpoint with log_alpha = -700",
            "log_alpha",
            Box::new(|| edited_offpolicy_resume("la", |x, _| x["algo"]["log_alpha"] = serde_json::json!(-700.0))),
        ),
        (
            "off-policy checkpoint with an alpha Adam moment of 1e300",
            "alpha optimiser",
            Box::new(|| edited_offpolicy_resume("am", |x, _| x["algo"]["alpha_opt"]["m"] = serde_json::json!(1e300))),
        ),
        // Data safety III, class F: errors that name the field, before anything is written.
        (
            "an off-policy gamma of nan",
            "invalid `gamma`",
            Box::new(|| {
                err(Variant::from_toml_str(
                    "name = \"t\"\nphase_mode = \"control\"\n[learner]\nalgo = \"sac\"\ngamma = nan\n",
                ))
            }),
        ),
        (
            "an off-policy tau of inf",
            "invalid `tau`",
            Box::new(|| {
                err(Variant::from_toml_str(
                    "name = \"t\"\nphase_mode = \"control\"\n[learner]\nalgo = \"td3\"\ntau = inf\n",
                ))
            }),
        ),
        (
            "a warm-start learning rate of 1e300, echoed short",
            "= 1e300",
            Box::new(|| spec_check(&teacher_variant("", "[teacher.warm_start]\nlearning_rate = 1e300"), |_| {})),
        ),
        (
            "a teacher with learned phases",
            "phase_mode",
            Box::new(|| {
                spec_check(
                    &teacher_variant("", "").replace("phase_mode = \"control\"", "phase_mode = \"learned\""),
                    |_| {},
                )
            }),
        ),
        (
            "a teacher with the velocity action",
            "action_mode",
            Box::new(|| spec_check(&teacher_variant("", ""), |s| s.action_mode = airis::env::ActionMode::Velocity)),
        ),
        (
            "a teacher with SAC",
            "a learner with a warm start",
            Box::new(|| {
                spec_check(
                    "name = \"t\"\nphase_mode = \"control\"\n[teacher]\nepisodes = 2\n[learner]\nalgo = \"sac\"\n",
                    |_| {},
                )
            }),
        ),
        (
            "a teacher with a Mogrifier actor",
            "a learner with a warm start",
            Box::new(|| spec_check(&teacher_variant("actor = \"mogrifier\"\nseq_len = 10", ""), |_| {})),
        ),
        (
            "a buildings file that is not JSON, named",
            "airis-not-json",
            Box::new(|| {
                let p = std::env::temp_dir().join(format!("airis-not-json-{}.json", std::process::id()));
                std::fs::write(&p, "not json").unwrap();
                let r = err(City::from_json_file(&CityConfig::default(), &p));
                std::fs::remove_file(&p).ok();
                r
            }),
        ),
        // Data safety II, class 4: bounds that bound.
        (
            "PPO hidden [65536, 65536] (17 GB)",
            "estimated",
            Box::new(|| {
                let cfg = PpoConfig { hidden: vec![65536, 65536], ..tiny_pendulum_ppo() };
                err(Trainer::new(vec![Pendulum::new()], cfg))
            }),
        ),
        (
            "PPO LSTM rnn_hidden 65536 (68 GB)",
            "rnn_hidden",
            Box::new(|| {
                let cfg = PpoConfig {
                    actor: airis::rl::ppo::policy::ActorKind::Lstm,
                    rnn_hidden: 65536,
                    seq_len: 8,
                    ..tiny_pendulum_ppo()
                };
                err(Trainer::new(vec![Pendulum::new()], cfg))
            }),
        ),
        (
            "SAC batch 100,000 through 16384-wide layers",
            "batch_size",
            Box::new(|| {
                let run = LoopConfig { batch_size: 100_000, ..Default::default() };
                let cfg = OffPolicyConfig { run, algo: SacConfig { hidden: vec![16384, 16384], ..Default::default() } };
                err(airis::rl::OffPolicy::<_, airis::rl::Sac>::new(Pendulum::new(), cfg))
            }),
        ),
        (
            "PPO 4096 envs x 20,000 steps of the learned-phase env",
            "n_steps",
            Box::new(|| {
                let cfg = PpoConfig { n_envs: 4096, n_steps: 20_000, minibatch_size: 4096, ..PpoConfig::default() };
                err(cfg.memory_estimate(5, 103))
            }),
        ),
        (
            "element spacing 1e308 wavelengths",
            "spacing_wavelengths",
            Box::new(move || chan(|c| c.spacing_wavelengths = 1e308)),
        ),
        (
            "reference loss 1e4 dB",
            "no link can ever exist",
            Box::new(move || {
                scen(|c| {
                    c.channel.pathloss =
                        airis::channel::PathLoss::LogDistance { ref_db: 1e4, ref_distance_m: 1.0, exponent: 2.2 }
                })
            }),
        ),
        (
            "path-loss exponent 1e300",
            "no link can ever exist",
            Box::new(move || {
                scen(|c| {
                    c.channel.pathloss =
                        airis::channel::PathLoss::LogDistance { ref_db: 30.0, ref_distance_m: 1.0, exponent: 1e300 }
                })
            }),
        ),
        (
            "UMi minimum distance 1e308",
            "no link can ever exist",
            Box::new(move || {
                scen(|c| {
                    c.channel.pathloss =
                        airis::channel::PathLoss::UmiStreetCanyon { ut_height_m: 1.5, min_distance_m: 1e308 }
                })
            }),
        ),
        (
            "transmit power 5e-324 W",
            "no link can ever exist",
            Box::new(move || scen(|c| c.channel.tx_power_w = 5e-324)),
        ),
        (
            "tiny slot with tiny blade and induced powers",
            "largest episode return",
            Box::new(move || {
                scen(|c| {
                    (c.slot_s, c.max_displacement_m) = (1e-300, 1e-299);
                    c.energy.blade_profile_power_w = 1e-10;
                    c.energy.induced_power_w = 1e-10;
                })
            }),
        ),
        ("buildings drawn above the flight ceiling", "z_max_m", Box::new(move || city(|c| c.height_max_m = 500.0))),
        (
            "a buildings file with a roof above the flight ceiling",
            "flight ceiling",
            Box::new(|| {
                err(City::from_json_str(
                    &CityConfig::default(),
                    r#"{"buildings": [{"min": [10, 10, 0], "max": [40, 40, 500]}]}"#,
                ))
            }),
        ),
        // Class 4: small inputs.
        (
            "--jobs 0",
            "jobs",
            Box::new(|| {
                let opts = airis::study::RunOptions {
                    out: std::env::temp_dir().join("airis-jobs0"),
                    jobs: 0,
                    shard: (0, 1),
                    progress: false,
                    checkpoint_every: 0,
                    fresh: false,
                };
                err(airis::study::run_study(&[], &opts))
            }),
        ),
        (
            "buildings file with a short corner",
            "buildings[0]",
            Box::new(|| {
                err(City::from_json_str(
                    &CityConfig::default(),
                    r#"{"buildings": [{"min": [0, 0], "max": [1, 1, 1]}]}"#,
                ))
            }),
        ),
        (
            "pendulum snapshot past its time limit",
            "`t`",
            Box::new(|| {
                let mut p = Pendulum::new();
                p.reset(Some(0));
                let mut s = p.snapshot();
                s.t = 10_000;
                err(p.restore(&s))
            }),
        ),
    ]
}

#[test]
fn every_bad_input_gets_an_error_naming_its_field_and_none_panics() {
    let table = cases();
    assert!(table.len() >= 96, "only {} cases", table.len());
    let mut failures = Vec::new();
    for (name, needle, case) in &table {
        match std::panic::catch_unwind(std::panic::AssertUnwindSafe(case)) {
            Err(_) => failures.push(format!("{name}: panicked")),
            Ok(Some(msg)) if msg.contains(needle) => {}
            Ok(Some(msg)) => failures.push(format!("{name}: message {msg:?} does not name `{needle}`")),
            Ok(None) => failures.push(format!("{name}: accepted")),
        }
    }
    assert!(failures.is_empty(), "{} of {} cases failed:\n{}", failures.len(), table.len(), failures.join("\n"));
    println!("{} bad inputs checked", table.len());
}

#[test]
fn long_values_are_clipped_in_error_messages() {
    // A 1 MB path and a 1 MB value: each message echoes at most a few hundred bytes.
    let long = "x".repeat(1_000_000);
    let msgs = [
        err(UavIrsConfig::from_file(&long)).unwrap(),
        err(Variant::from_file(&long)).unwrap(),
        err(parse_shard(&long)).unwrap(),
        err(City::from_json_file(&CityConfig::default(), &long)).unwrap(),
    ];
    for m in &msgs {
        assert!(m.len() < 1000 && m.contains("more characters"), "{} bytes: {}", m.len(), &m[..m.len().min(300)]);
    }
}

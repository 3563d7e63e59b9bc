//! A table of bad inputs across the crates: each must give a typed error whose
//! message names the field, and none may panic.

use airis::channel::{ChannelConfig, ChannelModel, PhaseShifts};
use airis::energy::{PropulsionConfig, PropulsionModel};
use airis::env::{Env, Pendulum, Snapshot, UavIrsConfig, UavIrsEnv};
use airis::geom::{Building, City, CityConfig, Point3};
use airis::rl::{NecsaConfig, OffPolicyConfig, PpoConfig, Trainer, checkpoint};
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
        ("SAC tau 0", "tau", Box::new(|| err(OffPolicyConfig { tau: 0.0, ..OffPolicyConfig::pendulum() }.validate()))),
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
                checkpoint::save(&dir, &learner, 3, 1, serde_json::json!({})).unwrap();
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
                checkpoint::save(&dir, &learner, 3, 1, serde_json::json!({})).unwrap();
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
    assert!(table.len() >= 30, "only {} cases", table.len());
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

//! The reference planners: their return is the env's reward for their actions, they
//! are deterministic, they beat hovering, bad efforts are typed errors, and their slot
//! model is the env's reward when the fading is deterministic.

use airis_env::seeding::{HELD_OUT_ROOT, SeedPurpose, child_seed};
use airis_env::uav_irs::planner::{Foresight, LatticeConfig, Method, Planner, SearchConfig};
use airis_env::{EnvError, PhaseMode, UavIrsConfig, UavIrsEnv, UavIrsInfo, run_episode};

fn short() -> UavIrsConfig {
    UavIrsConfig { horizon: 80, ..UavIrsConfig::single_user() }
}

fn effort() -> SearchConfig {
    SearchConfig { beam: 8, headings: 8, horizon: 5, ..SearchConfig::default() }
}

/// A cheap lattice effort: 20 m, 3 levels, one refinement, a touch-up.
fn lattice() -> LatticeConfig {
    LatticeConfig { cell_m: 20.0, levels: 3, refine: 1, touch_up: 2, ..LatticeConfig::default() }
}

/// Every planner kind: both foresights, beam and lattice (the causal lattice also
/// with a short horizon, so that it plans again when half its plan is flown).
fn all_planners() -> Vec<Planner> {
    let mut v = Vec::new();
    for f in [Foresight::Clairvoyant, Foresight::Causal] {
        v.push(Planner::new(f, effort()).unwrap());
        v.push(Planner::lattice(f, lattice()).unwrap());
    }
    v.push(Planner::lattice(Foresight::Causal, LatticeConfig { horizon: 12, ..lattice() }).unwrap());
    v
}

#[test]
fn planner_return_is_the_env_reward_of_its_replayed_actions() {
    for cfg in [short(), UavIrsConfig { horizon: 60, ..UavIrsConfig::multi_user(3).unwrap() }] {
        for p in all_planners() {
            let foresight = p.name();
            let mut env = UavIrsEnv::new(cfg.clone()).unwrap();
            let seed = child_seed(HELD_OUT_ROOT, SeedPurpose::HeldOut, 2);
            let mut flown: Vec<UavIrsInfo> = Vec::new();
            let ep = p
                .fly(&mut env, seed, |r, i| {
                    if r.is_some() {
                        flown.push(i.clone())
                    }
                })
                .unwrap();
            assert_eq!(ep.actions.len(), cfg.horizon);
            // Replay the actions on a fresh env through the workspace's episode loop.
            let mut fresh = UavIrsEnv::new(cfg.clone()).unwrap();
            let mut k = 0;
            let mut replayed: Vec<UavIrsInfo> = Vec::new();
            let out = run_episode(
                &mut fresh,
                Some(seed),
                |_, a| {
                    a.copy_from_slice(&ep.actions[k]);
                    k += 1;
                },
                |r, i| {
                    if r.is_some() {
                        replayed.push(i.clone());
                    }
                    Ok::<(), EnvError>(())
                },
            )
            .unwrap();
            assert_eq!(out.ret, ep.ret, "{foresight:?}: the return is the env's");
            assert_eq!(flown, replayed);
            assert!(flown.iter().all(|i| !i.violation), "the planner never leaves the flight box");
            // The model's view is close to what the env paid (fading aside).
            assert!(
                (ep.modelled_ret - ep.ret).abs() < 0.15 * ep.ret.abs().max(1.0),
                "{} vs {}",
                ep.modelled_ret,
                ep.ret
            );
        }
    }
}

#[test]
fn planners_are_deterministic_and_beat_hovering() {
    let cfg = short();
    for p in all_planners() {
        let foresight = p.name();
        let mut env = UavIrsEnv::new(cfg.clone()).unwrap();
        for k in 0..3 {
            let seed = child_seed(HELD_OUT_ROOT, SeedPurpose::HeldOut, k);
            let a = p.fly(&mut env, seed, |_, _| {}).unwrap();
            let b = p.fly(&mut env, seed, |_, _| {}).unwrap();
            assert_eq!(a, b);
            let hover = run_episode(&mut env, Some(seed), |_, a| a.fill(0.0), |_, _| Ok::<(), EnvError>(())).unwrap();
            assert!(a.ret > hover.ret + 1.0, "{foresight:?} episode {k}: {} against hovering {}", a.ret, hover.ret);
        }
    }
}

#[test]
fn bad_efforts_and_learned_phases_are_typed_errors() {
    let field = |e: EnvError| match e {
        EnvError::Config { field, .. } => field,
        other => panic!("{other:?}"),
    };
    let cases = [
        (SearchConfig { beam: 0, ..effort() }, "planner.beam"),
        (SearchConfig { headings: 0, ..effort() }, "planner.headings"),
        (SearchConfig { horizon: 0, ..effort() }, "planner.horizon"),
        (SearchConfig { cell_m: f64::NAN, ..effort() }, "planner.cell_m"),
        (SearchConfig { climb_m_s: -1.0, ..effort() }, "planner.climb_m_s"),
    ];
    for (s, want) in cases {
        assert_eq!(field(Planner::new(Foresight::Causal, s).unwrap_err()), want);
    }
    let learned = UavIrsConfig { phase_mode: PhaseMode::Learned, ..short() };
    let mut env = UavIrsEnv::new(learned).unwrap();
    let p = Planner::new(Foresight::Causal, effort()).unwrap();
    assert_eq!(field(p.fly(&mut env, 1, |_, _| {}).unwrap_err()), "phase_mode");
    let lattices = [
        (LatticeConfig { cell_m: -1.0, ..lattice() }, "planner.cell_m"),
        (LatticeConfig { levels: 1, ..lattice() }, "planner.levels"),
        (LatticeConfig { window: 0, ..lattice() }, "planner.window"),
    ];
    for (l, want) in lattices {
        assert_eq!(field(Planner::lattice(Foresight::Clairvoyant, l).unwrap_err()), want);
        assert_eq!(field(Planner::with_method(Foresight::Causal, Method::Lattice(l)).unwrap_err()), want);
    }
    let p = Planner::lattice(Foresight::Causal, lattice()).unwrap();
    assert_eq!(field(p.fly(&mut env, 1, |_, _| {}).unwrap_err()), "phase_mode");
}

#[test]
fn the_exact_lattice_beats_the_beam_search_and_the_causal_lattice_plans_again_when_users_turn() {
    // Whole episodes of the paper's scenario at the default efforts: the clairvoyant
    // lattice beats the clairvoyant beam; the causal lattice, planning the rest of the
    // episode, plans once at the start, again once it has seen the user walk, and
    // again at every turn the constant-velocity prediction missed.
    let cfg = UavIrsConfig::single_user();
    let mut env = UavIrsEnv::new(cfg).unwrap();
    let beam = Planner::new(Foresight::Clairvoyant, SearchConfig::default()).unwrap();
    let exact = Planner::lattice(Foresight::Clairvoyant, LatticeConfig::default()).unwrap();
    let causal = Planner::lattice(Foresight::Causal, LatticeConfig::default()).unwrap();
    for k in 0..2 {
        let seed = child_seed(HELD_OUT_ROOT, SeedPurpose::HeldOut, k);
        let (b, e) = (beam.fly(&mut env, seed, |_, _| {}).unwrap(), exact.fly(&mut env, seed, |_, _| {}).unwrap());
        assert!(e.ret > b.ret, "episode {k}: lattice {} against beam {}", e.ret, b.ret);
        assert_eq!(e.plans, 1);
        let mut turns = 0;
        let mut last: Option<[f64; 2]> = None;
        let mut before: Option<[f64; 2]> = None;
        let c = causal
            .fly(&mut env, seed, |_, i| {
                let u = [i.users_m[0][0], i.users_m[0][1]];
                if let (Some(a), Some(b)) = (before, last) {
                    let (d1, d2) = ([b[0] - a[0], b[1] - a[1]], [u[0] - b[0], u[1] - b[1]]);
                    turns += ((d1[0] - d2[0]).abs() + (d1[1] - d2[1]).abs() > 1e-6) as usize;
                }
                (before, last) = (last, Some(u));
            })
            .unwrap();
        assert!(c.plans >= 2 && c.plans <= 2 + turns, "episode {k}: {} plans, {turns} turns", c.plans);
        assert!(c.ret > b.ret, "episode {k}: the causal lattice {} against the clairvoyant beam {}", c.ret, b.ret);
    }
}

#[test]
fn a_lattice_pilot_labels_states_another_policy_flies_into() {
    use airis_env::Env;
    // DAgger's use: a policy (here: always climb east) flies; the pilot labels every
    // state it reaches, planning again since the UAV is never where its plan put it.
    let mut env = UavIrsEnv::new(UavIrsConfig { horizon: 12, ..UavIrsConfig::single_user() }).unwrap();
    env.reset(Some(5));
    let mut pilot = Planner::lattice(Foresight::Clairvoyant, lattice()).unwrap().pilot(&env).unwrap();
    for _ in 0..12 {
        let (label, modelled, evals) = pilot.plan(&env);
        let norm = label.iter().map(|a| a * a).sum::<f64>().sqrt();
        assert!(norm <= 1.0 && modelled.is_finite() && evals > 0, "{label:?} {modelled} {evals}");
        env.step(&[0.3, 0.0, 0.2]).unwrap();
    }
}

#[test]
fn slot_model_is_the_env_reward_under_deterministic_fading() {
    use airis_env::Env;
    use airis_env::uav_irs::planner::SlotModel;
    use rand::{RngExt, SeedableRng};
    // Random flights of 1 and 3 users: whatever the blockage, the model's reward and
    // rates are the env's, to rounding, when the fading is deterministic.
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(4);
    for users in [1, 3] {
        let mut cfg = UavIrsConfig::multi_user(users).unwrap();
        cfg.channel.fading = airis_channel::Fading::LosOnly;
        let mut env = UavIrsEnv::new(cfg).unwrap();
        env.reset(Some(8));
        let (mut served, mut blocked) = (0, 0);
        for _ in 0..300 {
            // Seek the first user, with noise, so that some slots are served.
            let from = env.uav();
            let d = env.config().max_displacement_m;
            let u = env.info().users_m[0];
            let mut seek = |v: f64| (v / d).clamp(-0.4, 0.4) + rng.random_range(-0.2..0.2);
            let a = [seek(u[0] - from.x), seek(u[1] - from.y), rng.random_range(-0.3..0.3)];
            let to = from + airis_geom::Vector3::new(a[0], a[1], a[2]) * d;
            let ahead = env.future_user_paths(1).remove(0);
            let mut rates = vec![0.0; users];
            let modelled = SlotModel::new(&env).reward(&from, &to, &ahead, &mut rates);
            let s = env.step(&a).unwrap();
            if s.info.violation {
                continue;
            }
            assert!((s.reward - modelled).abs() < 1e-12, "{} vs {modelled}", s.reward);
            for (r, m) in s.info.rates_mbps.iter().zip(&rates) {
                assert!((r - m).abs() < 1e-9 * r.max(1.0));
                if *r > 0.0 { served += 1 } else { blocked += 1 }
            }
        }
        assert!(served > 0 && blocked > 0, "the flight should meet both: {served} served, {blocked} blocked");
    }
}

//! The warm start (behaviour cloning, `airis_rl::demo`): a PPO policy cloned from a
//! teacher's demonstrations acts like the teacher, and the warm start refuses what it
//! cannot do.

use airis_env::{Env, Pendulum};
use airis_rl::{ActorKind, Demonstrations, Learner, NoCallback, PpoConfig, Trainer, WarmStartConfig};

/// A fixed teacher for Pendulum: a torque from the angle and its rate, in [-2, 2].
fn teacher(obs: &[f64]) -> f64 {
    (-1.5 * obs[1] - 0.4 * obs[2]).clamp(-2.0, 2.0)
}

/// `episodes` teacher episodes of Pendulum.
fn demonstrations(episodes: u64) -> Demonstrations {
    let mut env = Pendulum::new();
    let mut d = Demonstrations::new(3, 1);
    for k in 0..episodes {
        let mut obs = env.reset(Some(100 + k)).0.to_vec();
        loop {
            let a = [teacher(&obs)];
            let s = env.step(&a).unwrap();
            d.push(&obs, &a, s.reward);
            let done = s.done();
            obs = s.obs.to_vec();
            if done {
                break;
            }
        }
        d.end_episode();
    }
    d
}

/// The policy's mean absolute action error to the teacher over `d`'s observations.
fn error_to_teacher(t: &Trainer<Pendulum>, d: &Demonstrations) -> f64 {
    let mut p = t.policy().unwrap();
    let n = d.len();
    (0..n)
        .map(|i| {
            let obs = &d.obs[3 * i..3 * i + 3];
            let (a, _) = p.act(obs, p.initial_state());
            (a[0] - teacher(obs)).abs()
        })
        .sum::<f64>()
        / n as f64
}

#[test]
fn a_warm_started_policy_acts_like_its_teacher() {
    let demos = demonstrations(5);
    let held_out = {
        let mut d = demonstrations(7);
        // Episodes 5 and 6 were not demonstrated.
        let from = d.episode_ends[4];
        d.obs.drain(..3 * from);
        d.actions.drain(..from);
        d.rewards.drain(..from);
        d
    };
    let cfg = PpoConfig { n_envs: 1, ..PpoConfig::pendulum() };
    let fresh = Trainer::new(vec![Pendulum::new()], cfg.clone()).unwrap();
    let before = error_to_teacher(&fresh, &held_out);
    let mut t = Trainer::new(vec![Pendulum::new()], cfg.clone()).unwrap();
    let ws = WarmStartConfig { epochs: 60, ..WarmStartConfig::default() };
    let fit = t.warm_start(&demos, &ws).unwrap();
    let after = error_to_teacher(&t, &held_out);
    println!("error to the teacher: {before:.3} before, {after:.3} after (fit {fit:?})");
    assert_eq!(fit.steps, 1000);
    assert!(after < 0.15 && after < before / 4.0, "before {before}, after {after}");
    // The same seed gives the same clone.
    let mut again = Trainer::new(vec![Pendulum::new()], cfg).unwrap();
    assert_eq!(again.warm_start(&demos, &ws).unwrap(), fit);
}

#[test]
fn the_warm_start_refuses_what_it_cannot_clone() {
    let demos = demonstrations(1);
    let cfg = PpoConfig { n_envs: 1, n_steps: 64, minibatch_size: 64, ..PpoConfig::pendulum() };
    let ws = WarmStartConfig { epochs: 1, ..WarmStartConfig::default() };
    let mut t = Trainer::new(vec![Pendulum::new()], cfg.clone()).unwrap();
    t.rollout_and_update(&mut NoCallback).unwrap();
    assert!(t.warm_start(&demos, &ws).unwrap_err().to_string().contains("before the first update"));
    let lstm = PpoConfig { actor: ActorKind::Lstm, seq_len: 8, ..cfg.clone() };
    let mut t = Trainer::new(vec![Pendulum::new()], lstm).unwrap();
    assert!(t.warm_start(&demos, &ws).unwrap_err().to_string().contains("mlp actor"));
    let mut t = Trainer::new(vec![Pendulum::new()], cfg).unwrap();
    let mut wide = demos.clone();
    wide.obs_dim = 4;
    assert!(t.warm_start(&wide, &ws).unwrap_err().to_string().contains("obs_dim"));
    let mut nan = demos;
    nan.actions[3] = f64::NAN;
    assert!(t.warm_start(&nan, &ws).unwrap_err().to_string().contains("non-finite"));
    let zero = WarmStartConfig { epochs: 0, ..ws };
    assert!(zero.validate().unwrap_err().to_string().contains("warm_start.epochs"));
}

/// Two teachers that disagree at every state (a torque of +2 or -2, alternately):
/// the Gaussian clone averages them into about 0, the categorical clone keeps one of
/// the two modes (issue 39's "a clone that keeps its modes").
#[test]
fn a_categorical_clone_keeps_a_mode_where_a_gaussian_averages() {
    let mut env = Pendulum::new();
    let mut d = Demonstrations::new(3, 1);
    for k in 0..4 {
        let mut obs = env.reset(Some(300 + k)).0.to_vec();
        for t in 0..200 {
            let a = [if (t + k) % 2 == 0 { 2.0 } else { -2.0 }];
            let s = env.step(&[0.0]).unwrap();
            d.push(&obs, &a, s.reward);
            obs = s.obs.to_vec();
        }
        d.end_episode();
    }
    let fit = WarmStartConfig { epochs: 40, value: false, ..WarmStartConfig::default() };
    let mean_abs = |bins: usize| {
        let cfg = PpoConfig { n_envs: 1, action_bins: bins, ..PpoConfig::pendulum() };
        let mut t = Trainer::new(vec![Pendulum::new()], cfg).unwrap();
        let stats = t.warm_start(&d, &fit).unwrap();
        let mut p = t.policy().unwrap();
        let n = d.len();
        let m = (0..n).map(|i| p.act(&d.obs[3 * i..3 * i + 3], p.initial_state()).0[0].abs()).sum::<f64>();
        (m / n as f64, stats)
    };
    let (gauss, _) = mean_abs(0);
    let (cat, stats) = mean_abs(11);
    println!("gaussian clone |a| {gauss:.3}, categorical clone |a| {cat:.3}, nll {:.3}", stats.actor_nll);
    assert!(gauss < 0.5, "the Gaussian clone's |action| {gauss}");
    assert!(cat > 1.9, "the categorical clone's |action| {cat}");
    // Two equally likely bins: a cross-entropy near ln 2.
    assert!((stats.actor_nll - 2f64.ln()).abs() < 0.1, "nll {}", stats.actor_nll);
}

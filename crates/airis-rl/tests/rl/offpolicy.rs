//! Off-policy unit and learning tests.

use airis_env::Pendulum;
use airis_rl::buffer::replay::{Batch, ReplayBuffer};
use airis_rl::offpolicy::tanh_gaussian_log_prob_scalar;
use airis_rl::offpolicy::td3::td3_target_actions;
use airis_rl::optim::polyak_slices;
use airis_rl::{
    AlgoConfig, DdpgConfig, LoopConfig, NoCallback, OffPolicyConfig, SacConfig, Td3Config, TqcConfig, evaluate,
};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

/// SAC's and TQC's head (`SquashedGaussian::sample`) gives the log-density of its
/// sample that the change of variables gives, and that a numeric density confirms.
#[test]
fn tanh_squashed_log_prob_matches_a_numeric_change_of_variables() {
    use airis_rl::offpolicy::squashed::SquashedGaussian;
    let m = [0.1f64, -1.0, 1.0, 0.5, 0.0, 2.0];
    let ls = [-0.3f64, 0.2, 0.5, -1.0, 0.0, 0.7];
    // The actor's output rows `[mean | log_std]`.
    let out: Vec<f32> =
        (0..2).flat_map(|r| [&m[r * 3..r * 3 + 3], &ls[r * 3..r * 3 + 3]].concat()).map(|x| x as f32).collect();
    let mut head = SquashedGaussian::default();
    head.sample(&out, 3, &mut ChaCha8Rng::seed_from_u64(5));
    for row in 0..2 {
        let r = row * 3..row * 3 + 3;
        let u: Vec<f64> = r.clone().map(|k| m[k] + ls[k].exp() * head.eps[k] as f64).collect();
        let want = tanh_gaussian_log_prob_scalar(&u, &m[r.clone()], &ls[r.clone()]);
        // Numeric density of a = tanh(u): P(a in [a - h, a + h]) / 2h via the Gaussian CDF of u.
        let mut num = 0.0;
        for (i, k) in r.clone().enumerate() {
            let a = u[i].tanh();
            assert!((a - head.a[k] as f64).abs() < 1e-5);
            let h = 1e-6;
            let (lo, hi) = ((a - h).atanh(), (a + h).atanh());
            let s = ls[k].exp();
            let pdf = |x: f64| (-(x - m[k]).powi(2) / (2.0 * s * s)).exp() / (s * (2.0 * std::f64::consts::PI).sqrt());
            // Simpson on [lo, hi] of the u-density.
            let mass = (hi - lo) / 6.0 * (pdf(lo) + 4.0 * pdf(0.5 * (lo + hi)) + pdf(hi));
            num += (mass / (2.0 * h)).ln();
        }
        assert!((want - num).abs() < 1e-3, "scalar {want} vs numeric {num}");
        assert!((head.logp[row] as f64 - want).abs() < 1e-3, "head {} vs {want}", head.logp[row]);
    }
}

/// Polyak averaging blends every parameter by tau.
#[test]
fn polyak_update_blends_every_parameter_by_tau() {
    use airis_rl::offpolicy::nets::Net;
    let a = Net::new(&[3, 5, 2], &mut ChaCha8Rng::seed_from_u64(1)).flatten();
    let b = Net::new(&[3, 5, 2], &mut ChaCha8Rng::seed_from_u64(2)).flatten();
    let mut c = b.clone();
    polyak_slices(&mut c, &a, 0.25);
    for ((x, y), z) in a.iter().flatten().zip(b.iter().flatten()).zip(c.iter().flatten()) {
        assert!((z - (0.25 * x + 0.75 * y)).abs() < 1e-6);
    }
    polyak_slices(&mut c, &a, 1.0);
    assert_eq!(c, a);
}

#[test]
fn td3_target_smoothing_stays_within_its_bounds() {
    let mut rng = ChaCha8Rng::seed_from_u64(0);
    let mu: Vec<f32> = (0..10_000).map(|i| ((i as f32) * 0.01).sin() * 1.2).collect();
    let a = td3_target_actions(&mu, 0.2, 0.5, &mut rng);
    for (x, m) in a.iter().zip(&mu) {
        assert!((-1.0..=1.0).contains(x));
        assert!((x - m.clamp(-1.0, 1.0)).abs() <= 0.5 + 1e-6 || m.abs() > 1.0);
        assert!((*x as f64 - *m as f64).abs() <= 0.5 + 1e-6 || m.abs() > 1.0);
    }
    // The noise is not degenerate.
    let spread = a.iter().zip(&mu).map(|(x, m)| (x - m).abs()).fold(0.0f32, f32::max);
    assert!(spread > 0.4);
}

#[test]
fn replay_sampling_is_uniform_and_seeded() {
    let mut rb = ReplayBuffer::new(100, 1, 1);
    for i in 0..100 {
        rb.push(&[i as f64], &[0.0], i as f64, &[0.0], false);
    }
    assert_eq!(rb.memory_bytes(), 100 * (2 + 1 + 2) * 4);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut b = Batch::default();
    let mut counts = vec![0usize; 100];
    for _ in 0..1000 {
        rb.sample(100, &mut rng, &mut b);
        for (&i, r) in b.idx.iter().zip(&b.rew) {
            counts[i] += 1;
            assert_eq!(*r, i as f32);
        }
    }
    // 1000 draws per index expected; chi-square with 99 dof stays far below 200.
    let chi: f64 = counts.iter().map(|&c| (c as f64 - 1000.0).powi(2) / 1000.0).sum();
    assert!(chi < 200.0, "chi-square {chi}");
    let mut rng2 = ChaCha8Rng::seed_from_u64(7);
    let mut b2 = Batch::default();
    rb.sample(100, &mut rng2, &mut b2);
    let mut rng3 = ChaCha8Rng::seed_from_u64(7);
    let mut b3 = Batch::default();
    rb.sample(100, &mut rng3, &mut b3);
    assert_eq!(b2.idx, b3.idx);
    // A full ring overwrites the oldest.
    rb.push(&[1000.0], &[0.0], 1000.0, &[0.0], true);
    assert_eq!(rb.len(), 100);
}

fn random_return() -> f64 {
    airis_env::random_policy_return(&mut Pendulum::new(), 5, 3).unwrap()
}

/// Short CI versions: small networks and budgets, asserting clear learning.
/// TD3 updates its actor every second step and gets 10k steps: at 6k its evaluation
/// spread from -883 to -231 over seeds 1 to 6 (the burn networks before the
/// hand-written ones: -812 to -207 over seeds 1 to 4), at 10k from -231 to -159 over
/// seeds 1 to 4. `examples/offpolicy_pendulum.rs` runs the full rl-zoo settings.
#[test]
fn sac_tqc_td3_and_ddpg_learn_pendulum_on_a_short_budget() {
    let random = random_return();
    let run = |total_steps| LoopConfig { total_steps, batch_size: 64, ..Default::default() };
    let (sac, ddpg) = (
        SacConfig { hidden: vec![64, 64], ..Default::default() },
        DdpgConfig { hidden: vec![64, 64], ..Default::default() },
    );
    for algo in [
        AlgoConfig::Sac(OffPolicyConfig { run: run(6000), algo: sac.clone() }),
        AlgoConfig::Tqc(OffPolicyConfig { run: run(6000), algo: TqcConfig { sac, ..Default::default() } }),
        AlgoConfig::Td3(OffPolicyConfig {
            run: run(10_000),
            algo: Td3Config { ddpg: ddpg.clone(), ..Default::default() },
        }),
        AlgoConfig::Ddpg(OffPolicyConfig { run: run(6000), algo: ddpg }),
    ] {
        let mut l = algo.build(vec![Pendulum::new()]).unwrap();
        airis_rl::learner::run(l.as_mut(), &mut NoCallback).unwrap();
        let eval = evaluate(l.policy().unwrap().as_mut(), &mut Pendulum::new(), 5, 10_000).unwrap();
        let mean = eval.iter().sum::<f64>() / 5.0;
        let name = algo.name();
        println!("{name}: eval {mean:.1}, random {random:.1}");
        assert!(mean > random + 400.0, "{name}: eval {mean} vs random {random}");
    }
}

/// TQC's quantile Huber loss from prefix sums equals sb3-contrib's pairwise form
/// (`quantile_huber_loss`: every quantile against every target) in value and gradient.
#[test]
fn tqc_quantile_huber_equals_the_pairwise_form() {
    use airis_rl::offpolicy::tqc::SortedTargets;
    use rand::{RngExt, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let (b, n, m) = (9, 5, 8);
    for spread in [0.3f32, 2.0, 40.0] {
        let q: Vec<f32> = (0..b * n).map(|_| rng.random_range(-spread..spread)).collect();
        let mut t = SortedTargets::default();
        t.clear(m);
        for _ in 0..b {
            let mut row: Vec<f32> = (0..m).map(|_| rng.random_range(-spread..spread)).collect();
            row.sort_by(f32::total_cmp);
            t.push_row(row.into_iter());
        }
        let scale = 1.0 / (b * n * m) as f32;
        let mut dq = Vec::new();
        let sum = t.quantile_huber(&q, n, scale, &mut dq);
        let (mut want, mut want_dq) = (0.0f64, vec![0.0f64; b * n]);
        for i in 0..b {
            for j in 0..n {
                let tau = (j as f64 + 0.5) / n as f64;
                let qv = q[i * n + j] as f64;
                for k in 0..m {
                    let d = t.y[i * m + k] as f64 - qv;
                    let w = (tau - f64::from(u8::from(d < 0.0))).abs();
                    want += w * if d.abs() > 1.0 { d.abs() - 0.5 } else { 0.5 * d * d };
                    want_dq[i * n + j] -= w * d.clamp(-1.0, 1.0) * scale as f64;
                }
            }
        }
        assert!((sum - want).abs() <= 1e-9 * want.abs().max(1.0), "spread {spread}: loss {sum} vs {want}");
        for (g, w) in dq.iter().zip(&want_dq) {
            assert!((*g as f64 - w).abs() <= 1e-6 * w.abs().max(1e-3), "spread {spread}: gradient {g} vs {w}");
        }
    }
}

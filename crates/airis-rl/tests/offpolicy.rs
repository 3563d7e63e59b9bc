//! Off-policy unit and learning tests.

#![allow(clippy::needless_range_loop)] // index loops read like the formulas here

mod common;
use airis_env::Pendulum;
use airis_rl::buffer::replay::{Batch, ReplayBuffer};
use airis_rl::nn::ReluMlp;
use airis_rl::offpolicy::tanh_gaussian_log_prob_scalar;
use airis_rl::offpolicy::td3::td3_target_actions;
use airis_rl::optim::polyak_slices;
use airis_rl::tensor::{tensor2, to_vec};
use airis_rl::{
    AlgoConfig, DdpgConfig, LoopConfig, NoCallback, OffPolicyConfig, SacConfig, Td3Config, TqcConfig, evaluate,
};
use burn::module::{Module, ModuleVisitor, Param};
use burn::tensor::{Device, Tensor};
use common::{rel_diff, values};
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

struct Flat(Vec<f32>);
impl ModuleVisitor for Flat {
    fn visit_float<const D: usize>(&mut self, p: &Param<Tensor<D>>) {
        let v = p.val();
        let n = v.shape().num_elements();
        self.0.extend(to_vec(v.reshape([1, n])));
    }
}

fn flat<M: Module>(m: &M) -> Vec<f32> {
    let mut f = Flat(Vec::new());
    m.visit(&mut f);
    f.0
}

#[test]
fn polyak_update_blends_every_parameter_by_tau() {
    use airis_rl::nn::params::flatten;
    let d = Device::flex();
    let a = flatten(&ReluMlp::new(&[3, 5, 2], 1.0, &mut ChaCha8Rng::seed_from_u64(1), &d));
    let b = flatten(&ReluMlp::new(&[3, 5, 2], 1.0, &mut ChaCha8Rng::seed_from_u64(2), &d));
    let mut c = b.clone();
    polyak_slices(&mut c, &a, 0.25);
    for ((x, y), z) in a.iter().flatten().zip(b.iter().flatten()).zip(c.iter().flatten()) {
        assert!((z - (0.25 * x + 0.75 * y)).abs() < 1e-6);
    }
    polyak_slices(&mut c, &a, 1.0);
    assert_eq!(c, a);
}

/// A small regression problem's loss for `m` (autodiff device).
fn regression_loss(m: &ReluMlp, d: &Device, k: usize) -> Tensor<1> {
    let x: Vec<f32> = (0..24).map(|i| ((i * 7 + k * 3) as f32 * 0.37).sin()).collect();
    let y: Vec<f32> = (0..16).map(|i| ((i + k) as f32 * 0.21).cos()).collect();
    (m.forward(tensor2(x, 8, 3, d)) - tensor2(y, 8, 2, d)).square().mean()
}

#[test]
fn fused_adam_follows_burns_adam_to_float_rounding() {
    let d = Device::flex().autodiff();
    let mut a = ReluMlp::new(&[3, 16, 2], 1.0, &mut ChaCha8Rng::seed_from_u64(4), &d);
    let mut b = ReluMlp::new(&[3, 16, 2], 1.0, &mut ChaCha8Rng::seed_from_u64(4), &d);
    let mut burn_adam = burn::optim::AdamConfig::new().with_epsilon(1e-8).init();
    let mut fused = airis_rl::optim::FusedAdam::new(1e-8);
    let start = flat(&a);
    for k in 0..50 {
        let ga = burn::optim::GradientsParams::from_grads(regression_loss(&a, &d, k).backward(), &a);
        a = burn_adam.step(3e-3, a, ga);
        let gb = burn::optim::GradientsParams::from_grads(regression_loss(&b, &d, k).backward(), &b);
        b = fused.step(3e-3, b, gb);
    }
    let (fa, fb) = (flat(&a), flat(&b));
    let moved: f32 = fa.iter().zip(&start).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max);
    let diff: f32 = fa.iter().zip(&fb).map(|(x, y)| (x - y).abs()).fold(0.0, f32::max);
    assert!(moved > 0.05, "the parameters barely moved ({moved})");
    assert!(diff < 1e-4, "fused Adam drifted {diff} from burn's Adam (parameters moved {moved})");
    // Still trainable: the updated parameters are leaves that require gradients.
    let g = burn::optim::GradientsParams::from_grads(regression_loss(&b, &d, 0).backward(), &b);
    assert!(!g.is_empty());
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

#[test]
fn dense_mlp_matches_burn_forward_and_gradients() {
    use airis_rl::nn::{DenseCache, DenseMlp};
    let d = Device::flex().autodiff();
    // The paper's critic shape: [obs 5 + action 103] -> 64 -> 64 -> 1, batch 64, and a
    // wide actor output.
    for sizes in [vec![108, 64, 64, 1], vec![5, 64, 64, 206], vec![3, 7, 2]] {
        let m = ReluMlp::new(&sizes, 1.0, &mut ChaCha8Rng::seed_from_u64(11), &d);
        let dense = DenseMlp::from_relu_mlp(&m);
        assert_eq!(dense.sizes(), &sizes[..]);
        let rows = 64;
        let x: Vec<f32> = (0..rows * sizes[0]).map(|i| ((i * 13) as f32 * 0.173).sin()).collect();
        let w: Vec<f32> = (0..rows * sizes[sizes.len() - 1]).map(|i| ((i * 5) as f32 * 0.29).cos()).collect();
        // burn: loss = sum(y * w), so dL/dy = w.
        let xt = tensor2(x.clone(), rows, sizes[0], &d).require_grad();
        let y = m.forward(xt.clone());
        let out = values(y.clone().inner());
        let grads = (y * tensor2(w.clone(), rows, sizes[sizes.len() - 1], &d)).sum().backward();
        let mut cache = DenseCache::default();
        dense.forward(&x, &mut cache);
        assert!(rel_diff(cache.output(), &out) < 1e-5, "forward differs for {sizes:?}");
        let mut g = dense.zero_grads();
        dense.backward(&mut cache, &w, Some(&mut g), true);
        for (l, layer) in m.layers.iter().enumerate() {
            let gw = values(layer.weight.val().grad(&grads).unwrap());
            let gb = values(layer.bias.as_ref().unwrap().val().grad(&grads).unwrap());
            assert!(rel_diff(&g[2 * l], &gw) < 1e-5, "weight gradient of layer {l} differs for {sizes:?}");
            assert!(rel_diff(&g[2 * l + 1], &gb) < 1e-5, "bias gradient of layer {l} differs for {sizes:?}");
        }
        let gx = values(xt.grad(&grads).unwrap());
        assert!(rel_diff(cache.input_grad(), &gx) < 1e-5, "input gradient differs for {sizes:?}");
        // The round trip to burn keeps every parameter.
        let back = dense.to_relu_mlp(ReluMlp::new(&sizes, 1.0, &mut ChaCha8Rng::seed_from_u64(0), &d)).unwrap();
        assert_eq!(flat(&back), flat(&m));
    }
}

#[test]
fn slice_adam_equals_the_module_adam_bit_for_bit() {
    use airis_rl::optim::SliceAdam;
    let d = Device::flex().autodiff();
    let mut m = ReluMlp::new(&[3, 16, 2], 1.0, &mut ChaCha8Rng::seed_from_u64(4), &d);
    let mut p = airis_rl::nn::params::flatten(&m);
    let mut fused = airis_rl::optim::FusedAdam::new(1e-8);
    let mut slice = SliceAdam::new(1e-8);
    for k in 0..30 {
        let grads = regression_loss(&m, &d, k).backward();
        let g: Vec<Vec<f32>> = m
            .layers
            .iter()
            .flat_map(|l| {
                [
                    values(l.weight.val().grad(&grads).unwrap()),
                    values(l.bias.as_ref().unwrap().val().grad(&grads).unwrap()),
                ]
            })
            .collect();
        let gp = burn::optim::GradientsParams::from_grads(grads, &m);
        m = fused.step(3e-3, m, gp);
        slice.step(3e-3, &mut p, &g);
        assert_eq!(airis_rl::nn::params::flatten(&m), p, "step {k}");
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

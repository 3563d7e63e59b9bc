//! The kernels (`airis_rl::ppo::kernels`) against burn's autodiff: the native init,
//! the forward outputs and every gradient (weights, biases, observations, initial
//! states) of the feed-forward and recurrent actor-critics, on the paper's shapes.

use super::common::{rel_diff, values};
use airis_rl::PpoConfig;
use airis_rl::nn::RnnState;
use airis_rl::ppo::kernels::DenseActorCritic;
use airis_rl::ppo::policy::PolicySpec;
use airis_rl::tensor::tensor2;
use airis_rl::{ActorCritic, ActorKind};
use burn::module::{Module, ModuleVisitor, Param};
use burn::tensor::Gradients;
use burn::tensor::{Device, Tensor};

/// Deterministic filler in [-1, 1].
fn fill(n: usize, k: usize) -> Vec<f32> {
    (0..n).map(|i| (((i * 7 + k * 13) as f32) * 0.377).sin()).collect()
}

/// The gradient of every parameter, in visiting order (zeros where none).
fn param_grads(m: &ActorCritic, g: &Gradients) -> Vec<Vec<f32>> {
    struct V<'a>(&'a Gradients, Vec<Vec<f32>>);
    impl ModuleVisitor for V<'_> {
        fn visit_float<const D: usize>(&mut self, p: &Param<Tensor<D>>) {
            let n = p.val().shape().num_elements();
            self.1.push(p.val().grad(self.0).map_or(vec![0.0; n], values));
        }
    }
    let mut v = V(g, Vec::new());
    m.visit(&mut v);
    v.1
}

fn spec(actor: ActorKind, rank: Option<usize>, state_dependent_std: bool, hidden: &[usize], rnn: usize) -> PolicySpec {
    let cfg = PpoConfig {
        hidden: hidden.to_vec(),
        actor,
        rnn_hidden: rnn,
        mogrifier_rank: rank,
        log_std_init: -0.5,
        state_dependent_std,
        ..PpoConfig::default()
    };
    cfg.policy_spec(12, 3)
}

#[test]
fn the_kernels_equal_burns_init_and_autodiff_on_the_papers_shapes() {
    let d = Device::flex().autodiff();
    // EPPO's minibatch: 15 chunks of 20 steps.
    let (len, batch) = (20, 15);
    let rows = len * batch;
    // The paper's widths (bodies of 64, a cell of 64), then unequal widths (so that a
    // body width used for the cell's, or the reverse, fails) and no body at all.
    let paper: &[usize] = &[64, 64];
    let cases = [
        (ActorKind::Lstm, None, false, paper, 64),
        (ActorKind::Gru, None, false, paper, 64),
        (ActorKind::Mogrifier, None, false, paper, 64),
        (ActorKind::Mogrifier, Some(8), true, paper, 64),
        (ActorKind::Lstm, None, true, paper, 64),
        (ActorKind::Mogrifier, Some(5), false, &[40, 40], 24),
        (ActorKind::Gru, None, false, &[40], 24),
        (ActorKind::Lstm, None, false, &[], 24),
        (ActorKind::Mogrifier, None, true, &[], 24),
        // Feed-forward actors: the same net without a cell.
        (ActorKind::Mlp, None, false, paper, 0),
        (ActorKind::Mlp, None, true, &[40, 24], 0),
    ];
    for (k, (actor, rank, sd, hidden, rnn)) in cases.into_iter().enumerate() {
        let s = spec(actor, rank, sd, hidden, rnn);
        let model = ActorCritic::new(&s, 3 + k as u64, &d);
        let recurrent = actor != ActorKind::Mlp;
        let (od, hd) = (s.obs_dim, if recurrent { s.rnn_hidden } else { 0 });
        // The native init draws the burn module's numbers.
        let native = DenseActorCritic::new(&s, 3 + k as u64);
        assert_eq!(
            native.params(),
            airis_rl::nn::params::flatten(&model).unwrap(),
            "{actor:?}: the native init differs"
        );
        let w = if sd { 2 * s.act_dim } else { s.act_dim };
        let obs = fill(rows * od, k);
        // Episodes start inside some chunks (and at the first step of one).
        let keep: Vec<f32> = (0..rows).map(|i| if i % 37 == 5 || i == 2 { 0.0 } else { 1.0 }).collect();
        let (h0, c0) = (fill(batch * hd, k + 1), fill(batch * hd, k + 2));
        // The loss sum(mean * wm) + sum(log_std * wl) + sum(V * wv), scaled by 1/rows.
        // Positive value weights: a sum of +-1 weights cancels the critic's gradients to
        // about 1e-5 of their terms, below f32's resolution of the sum.
        let wv: Vec<f32> = fill(rows, k + 5).iter().map(|x| 1.0 + 0.5 * x).collect();
        let (mut wm, wl) = (fill(rows * s.act_dim, k + 3), fill(rows * s.act_dim, k + 4));
        if !recurrent {
            // Without a cell the mean's gradient reaches the first layer through two
            // tanh layers only, undamped: +-1 weights cancel it there to 1.1e-5 of
            // its terms in f32 (the same cancellation as the critic's above).
            wm.iter_mut().for_each(|x| *x = 1.0 + 0.5 * *x);
        }
        let sc = 1.0 / rows as f32;
        let obs_t = tensor2(obs.clone(), rows, od, &d).require_grad();
        let pad = |v: &Vec<f32>| if hd == 0 { vec![0.0; batch] } else { v.clone() };
        let h0_t = tensor2(pad(&h0), batch, hd.max(1), &d).require_grad();
        let c0_t = tensor2(pad(&c0), batch, hd.max(1), &d).require_grad();
        let state = RnnState { h: h0_t.clone(), c: c0_t.clone() };
        let (mean, ls) = match recurrent {
            true => model.actor_seq(obs_t.clone(), tensor2(keep.clone(), rows, 1, &d), state, len),
            false => model.actor(obs_t.clone()),
        };
        let v = model.value(obs_t.clone());
        let (mean_v, ls_v, v_v) = (values(mean.clone().inner()), values(ls.clone().inner()), values(v.clone().inner()));
        let loss = (mean * tensor2(wm.clone(), rows, s.act_dim, &d)).sum()
            + (ls * tensor2(wl.clone(), rows, s.act_dim, &d)).sum()
            + (v * tensor2(wv.clone(), rows, 1, &d)).sum();
        let grads = loss.mul_scalar(sc).backward();

        let mut net = DenseActorCritic::from_module(&model).unwrap();
        assert_eq!(net.params(), airis_rl::nn::params::flatten(&model).unwrap(), "{actor:?}: the parameters differ");
        net.forward(&obs, &keep, &h0, &c0, len, batch);
        let out = net.head_out().to_vec();
        let a = s.act_dim;
        let dense_mean: Vec<f32> = (0..rows).flat_map(|r| out[r * w..r * w + a].to_vec()).collect();
        assert!(rel_diff(&dense_mean, &mean_v) < 1e-5, "{actor:?}: means differ");
        if sd {
            let dense_ls: Vec<f32> =
                (0..rows).flat_map(|r| out[r * w + a..r * w + 2 * a].iter().map(|v| v.clamp(-20.0, 2.0))).collect();
            assert!(rel_diff(&dense_ls, &ls_v) < 1e-5, "{actor:?}: log-stds differ");
        }
        assert!(rel_diff(net.values(), &v_v) < 1e-5, "{actor:?}: values differ");
        // dL/d head, dL/d log_std (the parameter), dL/dV.
        let mut dout = vec![0.0; rows * w];
        let mut dls = vec![0.0; a];
        for r in 0..rows {
            for j in 0..a {
                dout[r * w + j] = wm[r * a + j] * sc;
                let g = wl[r * a + j] * sc;
                let raw = out[r * w + a.min(w - 1) + if sd { j } else { 0 }];
                if sd {
                    dout[r * w + a + j] = if (-20.0..=2.0).contains(&raw) { g } else { 0.0 };
                } else {
                    dls[j] += g;
                }
            }
        }
        let dv: Vec<f32> = wv.iter().map(|x| x * sc).collect();
        let (dh0, dc0) = net.backward(&dout, &dls, &dv, &keep, len, batch, true);
        let (dh0, dc0) = (dh0.to_vec(), dc0.to_vec());
        let want = param_grads(&model, &grads);
        assert_eq!(want.len(), net.grads.len());
        for (i, (g, b)) in net.grads.iter().zip(&want).enumerate() {
            let e = rel_diff(g, b);
            assert!(e < 1e-5, "{actor:?} rank {rank:?}: gradient of parameter {i} differs by {e:e}");
        }
        let e = rel_diff(&net.obs_grad(), &values(obs_t.grad(&grads).unwrap()));
        assert!(e < 1e-5, "{actor:?}: observation gradient differs by {e:e}");
        if !recurrent {
            assert!(dh0.is_empty() && dc0.is_empty(), "a feed-forward actor has no state gradients");
            continue;
        }
        let e = rel_diff(&dh0, &values(h0_t.grad(&grads).unwrap()));
        assert!(e < 1e-5, "{actor:?}: initial h gradient differs by {e:e}");
        if actor != ActorKind::Gru {
            let e = rel_diff(&dc0, &values(c0_t.grad(&grads).unwrap()));
            assert!(e < 1e-5, "{actor:?}: initial c gradient differs by {e:e}");
        } else {
            assert!(dc0.iter().all(|v| *v == 0.0), "the GRU's carried c gets no gradient");
        }
    }
}

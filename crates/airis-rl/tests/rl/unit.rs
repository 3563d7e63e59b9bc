//! Unit tests: GAE, NECSA's table and revision, the Gaussian log-density, and the
//! matmul's shape checks.

use airis_rl::ppo::gae::gae;
use airis_rl::ppo::necsa::{Necsa, NecsaConfig};

#[test]
fn gae_matches_a_hand_computed_case_with_an_episode_end() {
    // One env, 3 steps, episode ends after step 1; gamma 0.9, lambda 0.8.
    let r = [1.0f32, 2.0, 3.0];
    let v = [0.5f32, 1.0, 1.5];
    let d = [false, true, false];
    let (mut a, mut ret) = (vec![0.0; 3], vec![0.0; 3]);
    gae(&r, &v, &d, &[2.0], 1, 0.9, 0.8, &mut a, &mut ret);
    // t = 2: delta = 3 + 0.9 * 2 - 1.5 = 3.3; A2 = 3.3
    // t = 1: done -> delta = 2 - 1 = 1; A1 = 1
    // t = 0: delta = 1 + 0.9 * 1.0 - 0.5 = 1.4; A0 = 1.4 + 0.72 * 1 = 2.12
    let want = [2.12f32, 1.0, 3.3];
    for (x, y) in a.iter().zip(want) {
        assert!((x - y).abs() < 1e-6, "{a:?}");
    }
    for i in 0..3 {
        assert!((ret[i] - (a[i] + v[i])).abs() < 1e-6);
    }
}

#[test]
fn gae_handles_interleaved_envs() {
    // Two envs, step-major; env 1's rewards are env 0's doubled.
    let r = [1.0f32, 2.0, 1.0, 2.0];
    let v = [0.0f32; 4];
    let (mut a, mut ret) = (vec![0.0; 4], vec![0.0; 4]);
    gae(&r, &v, &[false; 4], &[0.0, 0.0], 2, 1.0, 1.0, &mut a, &mut ret);
    assert_eq!(a, vec![2.0, 4.0, 1.0, 2.0]);
}

fn necsa(step: usize, weight: f64) -> Necsa {
    Necsa::new(NecsaConfig { grid_num: 2, step, weight, ..Default::default() }, 1, 1).unwrap()
}

#[test]
fn necsa_table_and_revised_rewards_equal_hand_computed_values() {
    // The official algorithm by hand. 1-D obs and action, grid 2 on [-1, 1]: v < 0 ->
    // cell 0, v >= 0 -> cell 1; abstract state = 2 cell(obs) + cell(action), so
    // "lo" = 0 and "hi" = 3. Patterns of k = 2 states look forward: the pattern at t
    // is (s_t, s_{t+1}) for t < T - k, so in 4-step episodes steps 0 and 1 are
    // revised and steps 2 and 3 keep their reward. w = 1.
    let mut n = necsa(2, 1.0);
    let (lo, hi) = (-0.5f32, 0.5f32);
    let ep = |states: [f32; 4]| (states.to_vec(), states.to_vec());
    let p03 = Necsa::pattern_key(&[0, 3]);
    let p30 = Necsa::pattern_key(&[3, 0]);
    let p33 = Necsa::pattern_key(&[3, 3]);
    // Episode A: states 0 3 0 3, rewards 1 2 3 0 (return 6). Empty table: no revision.
    let (o, a) = ep([lo, hi, lo, hi]);
    let mut ra = vec![1.0f32, 2.0, 3.0, 0.0];
    n.revise_episode(&o, &a, &mut ra);
    assert_eq!(ra, vec![1.0, 2.0, 3.0, 0.0]);
    // Then A enters: p03 (t = 0) and p30 (t = 1), each with return 6; (3, 0, 3) at
    // t = 2 has no full pattern before the last k steps.
    assert_eq!((n.entry(p03), n.entry(p30), n.len()), (Some((6.0, 1)), Some((6.0, 1)), 2));
    // Episode B: states 0 3 3 0, rewards 0 (return 0). Against the table before B
    // (one return seen: lo = hi, every score 0.5, mean 0.5): p03 gets 0.5 - 0.5 = 0;
    // p33 is unseen and left unrevised.
    let (o, a) = ep([lo, hi, hi, lo]);
    let mut rb = vec![0.0f32; 4];
    n.revise_episode(&o, &a, &mut rb);
    assert_eq!(rb, vec![0.0; 4]);
    assert_eq!((n.entry(p03), n.entry(p33)), (Some((3.0, 2)), Some((0.0, 1))));
    assert_eq!(n.bounds(), (0.0, 6.0));
    // Table means p03 3, p30 6, p33 0; bounds [0, 6]: scores 0.5, 1, 0, mean 0.5.
    assert!((n.mean_score() - 0.5).abs() < 1e-12);
    // Episode C: states 3 0 3 3, rewards 1 (return 4). t = 0 is p30: 1 + (1 - 0.5);
    // t = 1 is p03: 1 + (0.5 - 0.5); steps 2 and 3 are the last k.
    let (o, a) = ep([hi, lo, hi, hi]);
    let mut rc = vec![1.0f32; 4];
    n.revise_episode(&o, &a, &mut rc);
    assert_eq!(rc, vec![1.5, 1.0, 1.0, 1.0]);
    // Then C enters with its raw return 4.
    assert_eq!(n.entry(p30), Some((5.0, 2)));
    let (m, c) = n.entry(p03).unwrap();
    assert!((m - 10.0 / 3.0).abs() < 1e-12 && c == 3);
}

#[test]
fn necsa_an_episodes_own_return_never_changes_its_own_revision() {
    // Two modules with the same history revise one episode whose rewards differ only
    // in the last step (unrevised; it changes the return from 3 to 103). The
    // revisions of the other steps must be equal: the episode is scored against the
    // table as it stood before it.
    let mut a = necsa(2, 1.0);
    // History: even episodes alternate hi/lo with return 8, odd ones stay lo with 0.
    for k in 0..6 {
        let o: Vec<f32> = (0..8).map(|i| if k % 2 == 0 && i % 2 == 0 { 0.5 } else { -0.5 }).collect();
        let mut r: Vec<f32> = vec![if k % 2 == 0 { 1.0 } else { 0.0 }; 8];
        a.revise_episode(&o, &o, &mut r);
    }
    let mut b = a.clone();
    let o: Vec<f32> = (0..8).map(|i| if i % 2 == 0 { 0.5 } else { -0.5 }).collect();
    let low: Vec<f32> = vec![0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0];
    let mut high = low.clone();
    high[7] = 100.0;
    let (mut ra, mut rb) = (low.clone(), high.clone());
    a.revise_episode(&o, &o, &mut ra);
    b.revise_episode(&o, &o, &mut rb);
    let da: Vec<f32> = ra.iter().zip(&low).map(|(x, y)| x - y).collect();
    let db: Vec<f32> = rb.iter().zip(&high).map(|(x, y)| x - y).collect();
    assert_eq!(da, db);
    assert!(da.iter().any(|d| *d != 0.0), "the history should revise this episode: {da:?}");
    // The tables differ afterwards: the episode did enter, with its own return.
    assert_ne!(a.state(), b.state());
}

#[test]
fn necsa_leaves_unseen_patterns_unrevised() {
    // Grid 5 on 1-D obs and action; history only in the lowest cell, then an episode
    // entirely in the highest cell: all its patterns are new.
    let mut n = Necsa::new(NecsaConfig { grid_num: 5, step: 3, weight: 1.0, ..Default::default() }, 1, 1).unwrap();
    for k in 0..5 {
        let o = vec![-0.95f32; 10];
        let mut r: Vec<f32> = (0..10).map(|i| (i + k) as f32).collect();
        n.revise_episode(&o, &o, &mut r);
    }
    assert!(!n.is_empty());
    let o = vec![0.95f32; 10];
    let r0: Vec<f32> = (0..10).map(|i| i as f32 * 0.3).collect();
    let mut r = r0.clone();
    n.revise_episode(&o, &o, &mut r);
    assert_eq!(r, r0);
}

#[test]
fn necsa_projection_spreads_inputs_over_every_cell() {
    // The learned-phase input: 5 obs + 103 actions = 108 dims, projected to 8, grid 5.
    // For inputs drawn uniformly from the spaces ([-1, 1]), each projected coordinate
    // must use every cell, none with more than 35% or less than 8% of the draws
    // (N(0, 1/k) entries put about 72% in the two edge cells).
    use rand::{RngExt, SeedableRng};
    let (od, ad, k, g) = (5, 103, 8, 5u64);
    let cfg = NecsaConfig { proj_dim: Some(k), grid_num: g as usize, ..Default::default() };
    let mut n = Necsa::new(cfg, od, ad).unwrap();
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
    let mut counts = vec![[0usize; 5]; k];
    let draws = 4000;
    for _ in 0..draws {
        let o: Vec<f32> = (0..od).map(|_| rng.random_range(-1.0f32..=1.0)).collect();
        let a: Vec<f32> = (0..ad).map(|_| rng.random_range(-1.0f32..=1.0)).collect();
        let mut id = n.abstract_state(&o, &a);
        for c in (0..k).rev() {
            counts[c][(id % g) as usize] += 1;
            id /= g;
        }
    }
    for (c, cells) in counts.iter().enumerate() {
        for (j, &m) in cells.iter().enumerate() {
            let share = m as f64 / draws as f64;
            assert!((0.08..=0.35).contains(&share), "coordinate {c}, cell {j}: share {share:.3} ({cells:?})");
        }
    }
}

#[test]
fn necsa_with_zero_weight_is_the_identity() {
    let mut n = necsa(3, 0.0);
    for k in 0..20 {
        let obs: Vec<f32> = (0..50).map(|i| ((i * 7 + k) as f32).sin()).collect();
        let act: Vec<f32> = (0..50).map(|i| ((i * 3 + k) as f32).cos()).collect();
        let r0: Vec<f32> = (0..50).map(|i| (i + k) as f32 * 0.1).collect();
        let mut r = r0.clone();
        n.revise_episode(&obs, &act, &mut r);
        assert_eq!(r, r0);
    }
}

#[test]
fn necsa_scores_lie_in_0_1_and_memory_stays_under_the_cap() {
    let cfg = NecsaConfig { grid_num: 7, step: 3, weight: 1.0, max_patterns: 500, ..Default::default() };
    let mut n = Necsa::new(cfg, 3, 2).unwrap();
    for k in 0..200u32 {
        let obs: Vec<f32> = (0..60 * 3).map(|i| ((i as u32 * 13 + k * 7) as f32 * 0.7).sin()).collect();
        let act: Vec<f32> = (0..60 * 2).map(|i| ((i as u32 * 5 + k * 3) as f32 * 0.3).cos()).collect();
        let r0: Vec<f32> = (0..60).map(|i| ((i as u32 + k) % 11) as f32).collect();
        let mut r = r0.clone();
        n.revise_episode(&obs, &act, &mut r);
        assert!(n.len() <= 500, "table grew to {}", n.len());
        let ms = n.mean_score();
        assert!((0.0..=1.0).contains(&ms));
        for (a, b) in r.iter().zip(&r0) {
            // |score - mean| <= 1, so each revision is within w.
            assert!((a - b).abs() <= 1.0 + 1e-6);
        }
    }
}

#[test]
fn necsa_projection_is_seeded_and_bad_configs_are_rejected() {
    let cfg = NecsaConfig { proj_dim: Some(2), seed: 4, ..Default::default() };
    let mut a = Necsa::new(cfg.clone(), 10, 3).unwrap();
    let mut b = Necsa::new(cfg, 10, 3).unwrap();
    let o = [0.1f32; 10];
    assert_eq!(a.abstract_state(&o, &[0.2; 3]), b.abstract_state(&o, &[0.2; 3]));
    assert!(Necsa::new(NecsaConfig { grid_num: 0, ..Default::default() }, 1, 1).is_err());
    assert!(Necsa::new(NecsaConfig { low: 1.0, high: -1.0, ..Default::default() }, 1, 1).is_err());
    assert!(Necsa::new(NecsaConfig { weight: f64::NAN, ..Default::default() }, 1, 1).is_err());
}

#[test]
fn a_matmul_shape_whose_products_overflow_is_refused_not_wrapped() {
    // m k wraps to 0 in release builds without checked products: gemm would then
    // address far outside the slices.
    let (a, b, mut c) = ([0.0f32; 4], [0.0f32; 4], [0.0f32; 4]);
    let big = usize::MAX / 2 + 1;
    let r = std::panic::catch_unwind(move || {
        airis_rl::nn::dense::matmul(big, 2, 1, &a, false, &b, false, &mut c, false);
    });
    let msg = r.unwrap_err();
    let msg = msg.downcast_ref::<&str>().map(|s| s.to_string()).or_else(|| msg.downcast_ref::<String>().cloned());
    assert!(msg.unwrap_or_default().contains("overflows"));
}

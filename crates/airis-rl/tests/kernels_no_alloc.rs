//! The recurrent kernels' hot paths do not grow once warm: a counting global
//! allocator watches training steps (forward, BPTT, Adam) and rollout steps of the
//! LSTM, GRU and Mogrifier actor-critics at EPPO's shapes.
//!
//! The kernels' own buffers are sized once; gemm (the dependency that multiplies)
//! takes a small packing buffer per product and frees it before it returns. So the
//! test asserts that no step keeps memory (the live bytes return to where they were)
//! and that every warm step makes the same number of allocations, at most gemm's
//! two per product.

// A global allocator is the one place unsafe code is needed: it only counts.
#![allow(unsafe_code)]

use airis_rl::ActorKind;
use airis_rl::PpoConfig;
use airis_rl::optim::SliceAdam;
use airis_rl::ppo::kernels::DenseActorCritic;
use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);
/// Bytes allocated minus bytes freed.
static LIVE: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        LIVE.fetch_add(l.size(), Ordering::Relaxed);
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        LIVE.fetch_sub(l.size(), Ordering::Relaxed);
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
        LIVE.fetch_add(n, Ordering::Relaxed);
        LIVE.fetch_sub(l.size(), Ordering::Relaxed);
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn recurrent_kernels_keep_no_memory_once_warm() {
    let (len, batch, od, ad, hd) = (20, 15, 5, 3, 64);
    let rows = len * batch;
    for actor in [ActorKind::Lstm, ActorKind::Gru, ActorKind::Mogrifier] {
        let cfg = PpoConfig { actor, rnn_hidden: hd, log_std_init: -2.0, ..PpoConfig::default() };
        let spec = cfg.policy_spec(od, ad);
        let mut net = DenseActorCritic::new(&spec, 1);
        let mut adam = SliceAdam::new(1e-8);
        let obs: Vec<f32> = (0..rows * od).map(|i| (i as f32 * 0.37).sin()).collect();
        let keep: Vec<f32> = (0..rows).map(|i| if i % 17 == 3 { 0.0 } else { 1.0 }).collect();
        let (h0, c0) = (vec![0.1; batch * hd], vec![0.2; batch * hd]);
        let (dout, dls, dv) = (vec![0.01; rows * ad], vec![0.01; ad], vec![0.01; rows]);
        let (h, c) = (vec![0.0; 2 * hd], vec![0.0; 2 * hd]);
        let run = |net: &mut DenseActorCritic, adam: &mut SliceAdam, steps: usize| {
            for _ in 0..steps {
                net.forward(&obs, &keep, &h0, &c0, len, batch);
                net.backward(&dout, &dls, &dv, &keep, len, batch, false);
                adam.step_groups(1e-4, &mut net.groups());
                net.step(&obs[..2 * od], &h, &c, 2);
                net.forward(&obs, &keep, &h0, &c0, len, batch);
            }
        };
        run(&mut net, &mut adam, 2);
        // The products of one step of run() (two training forwards, one backward, one
        // rollout forward): the body 1, the head 1 (2 back), the critic 3 (5 back), and
        // the cell's (per recurrent step 1, or 2 + rounds for the Mogrifier, each way,
        // plus the whole-sequence products).
        let mog = actor == ActorKind::Mogrifier;
        let per_step = if mog { 7 } else { 1 };
        let (seq_fwd, seq_bwd) = if mog { (0, 7) } else { (1, 3) };
        let fwd = |l: usize| 5 + seq_fwd + l * per_step;
        let products = 2 * fwd(len) + fwd(1) + 8 + len * per_step + seq_bwd;
        let (live0, n0) = (LIVE.load(Ordering::Relaxed), ALLOCS.load(Ordering::Relaxed));
        run(&mut net, &mut adam, 1);
        let one = ALLOCS.load(Ordering::Relaxed) - n0;
        run(&mut net, &mut adam, 20);
        let n = ALLOCS.load(Ordering::Relaxed) - n0 - one;
        assert_eq!(LIVE.load(Ordering::Relaxed), live0, "{actor:?}: warm steps kept memory");
        assert_eq!(n, 20 * one, "{actor:?}: the allocations per step changed ({one} in one step, {n} in 20)");
        // gemm takes at most two buffers a product (its packing space and a flag row).
        assert!(one <= 2 * products, "{actor:?}: {one} allocations in a step of {products} products");
    }
}

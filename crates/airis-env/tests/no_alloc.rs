//! The hot path allocates nothing: a counting global allocator watches 3000
//! UavIrsEnv steps (1 and 5 users, Rician fading, control and learned phases, the
//! real Helsinki district) and
//! 3000 Pendulum steps, after a warm-up episode. It counts only the allocations of
//! the thread it watches: the test harness's own threads allocate at times of their
//! choosing (once seen under load: 4 in the window).

// A global allocator is the one place unsafe code is needed: it only counts.
#![allow(unsafe_code)]

use airis_env::{Env, Pendulum, PhaseMode, UavIrsConfig, UavIrsEnv};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;
static ALLOCS: AtomicUsize = AtomicUsize::new(0);

thread_local! {
    /// Whether this thread's allocations are counted.
    static WATCHED: Cell<bool> = const { Cell::new(false) };
}

fn count() {
    if WATCHED.try_with(Cell::get).unwrap_or(false) {
        ALLOCS.fetch_add(1, Ordering::Relaxed);
    }
}

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        count();
        unsafe { System.alloc(l) }
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) }
    }
    unsafe fn realloc(&self, p: *mut u8, l: Layout, n: usize) -> *mut u8 {
        count();
        unsafe { System.realloc(p, l, n) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

fn steps_allocate<E: Env>(env: &mut E, n: usize) -> usize {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let space = env.action_space().clone();
    let mut a = vec![0.0; space.dim()];
    env.reset(Some(0));
    for _ in 0..400 {
        space.sample_into(&mut rng, &mut a);
        if env.step(&a).unwrap().done() {
            env.reset(None);
        }
    }
    let before = ALLOCS.load(Ordering::Relaxed);
    WATCHED.with(|w| w.set(true));
    for _ in 0..n {
        space.sample_into(&mut rng, &mut a);
        let done = env.step(&a).unwrap().done();
        if done {
            env.reset(None);
        }
    }
    WATCHED.with(|w| w.set(false));
    ALLOCS.load(Ordering::Relaxed) - before
}

#[test]
fn env_steps_and_resets_allocate_nothing() {
    let mut one = UavIrsEnv::new(UavIrsConfig::single_user()).unwrap();
    assert_eq!(steps_allocate(&mut one, 3000), 0, "single user");
    let mut five = UavIrsEnv::new(UavIrsConfig::multi_user(5).unwrap()).unwrap();
    assert_eq!(steps_allocate(&mut five, 3000), 0, "five users");
    let learned = UavIrsConfig { phase_mode: PhaseMode::Learned, ..UavIrsConfig::multi_user(3).unwrap() };
    let mut l = UavIrsEnv::new(learned).unwrap();
    assert_eq!(steps_allocate(&mut l, 3000), 0, "learned phases");
    // The IRS as built: quantised, practical amplitude with its optimiser, CSI error.
    let mut built = UavIrsConfig::multi_user(2).unwrap();
    built.channel.irs = airis_channel::IrsHardware {
        bits: 2,
        reflection: airis_channel::Reflection::practical(),
        csi_error_variance: 0.3,
        amplitude_aware: true,
    };
    let mut b = UavIrsEnv::new(built).unwrap();
    assert_eq!(steps_allocate(&mut b, 1000), 0, "built IRS hardware");
    // A real district: prisms, and users walking the street graph.
    let district = concat!(env!("CARGO_MANIFEST_DIR"), "/../../configs/scenarios/helsinki_five_users.toml");
    let mut h = UavIrsEnv::new(UavIrsConfig::from_file(district).unwrap()).unwrap();
    assert_eq!(steps_allocate(&mut h, 3000), 0, "the Helsinki district, five users");
    assert_eq!(steps_allocate(&mut Pendulum::new(), 3000), 0, "pendulum");
}

//! EPPO end to end on the single-user scenario: it trains on a short budget with no
//! NaN, and its return beats a random policy's.

use airis::env::{UavIrsConfig, UavIrsEnv};
use airis::rl::{Callback, Control, EpisodeLog, Trainer};

struct AllFinite(bool);
impl Callback for AllFinite {
    fn on_episode(&mut self, ep: &EpisodeLog, _names: &[String]) -> Control {
        self.0 &= ep.ret.is_finite() && ep.metrics.iter().all(|m| m.is_finite());
        Control::Continue
    }
}

#[test]
fn eppo_trains_end_to_end_without_nan_and_beats_a_random_policy() {
    let variant = airis::variants::get("eppo").unwrap();
    let scenario = UavIrsConfig { phase_mode: variant.phase_mode, ..UavIrsConfig::single_user() };
    let mut cfg = variant.learner.ppo().cloned().unwrap();
    cfg.seed = 3;
    cfg.total_steps = 240 * 300; // 240 episodes
    let envs = (0..cfg.n_envs).map(|_| UavIrsEnv::new(scenario.clone()).unwrap()).collect();
    let mut t = Trainer::new(envs, cfg).unwrap();
    let mut cb = AllFinite(true);
    t.run(&mut cb).unwrap();
    assert!(cb.0, "a non-finite return or metric was logged");
    assert!(t.log.updates.iter().all(|u| u.values.iter().all(|v| v.is_finite())));
    let eps = &t.log.episodes;
    let last: f64 = eps[eps.len() - 20..].iter().map(|e| e.ret).sum::<f64>() / 20.0;
    let random = airis::env::random_policy_return(&mut UavIrsEnv::new(scenario.clone()).unwrap(), 20, 5).unwrap();
    println!("EPPO last-20 training return {last:.3}, random {random:.3}");
    assert!(last > random + 2.0, "EPPO {last} vs random {random}");
}

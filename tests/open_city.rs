//! The open-city diagnostic, short enough for CI: with both hops always in line of
//! sight, PPO with phase control (the shipped `ppo_pc`) must learn to fly slowly.
//! `examples/open_city.rs` runs the full 1000-episode, 3-seed version.

use airis::env::{UavIrsConfig, UavIrsEnv};
use airis::rl::{EpisodeLog, NoCallback, PpoConfig, Trainer};

fn train(cfg: PpoConfig, episodes: usize) -> (Vec<EpisodeLog>, Vec<String>) {
    let variant = airis::variants::get("ppo_pc").unwrap();
    let open = UavIrsConfig::from_toml_str(include_str!("../configs/scenarios/open_city.toml")).unwrap();
    let scenario = UavIrsConfig { phase_mode: variant.phase_mode, ..open };
    let cfg = PpoConfig { total_steps: episodes * scenario.horizon, ..cfg };
    let envs = (0..cfg.n_envs).map(|_| UavIrsEnv::new(scenario.clone()).unwrap()).collect();
    let mut t = Trainer::new(envs, cfg).unwrap();
    t.run(&mut NoCallback).unwrap();
    (t.log.episodes.clone(), t.log.metric_names.clone())
}

/// Mean (return, energy per slot in J, violations per episode) over `eps`.
fn means(eps: &[EpisodeLog], names: &[String]) -> (f64, f64, f64) {
    let e = names.iter().position(|n| n == "energy_j").unwrap();
    let v = names.iter().position(|n| n == "violation").unwrap();
    let n = eps.len() as f64;
    (
        eps.iter().map(|x| x.ret).sum::<f64>() / n,
        eps.iter().map(|x| x.metrics[e]).sum::<f64>() / n,
        eps.iter().map(|x| x.metrics[v] * x.length as f64).sum::<f64>() / n,
    )
}

#[test]
fn ppo_pc_learns_to_fly_slowly_in_an_open_city() {
    let shipped = airis::variants::get("ppo_pc").unwrap().learner.ppo().cloned().unwrap();
    let (eps, names) = train(PpoConfig { seed: 1, ..shipped.clone() }, 300);
    let (r0, e0, v0) = means(&eps[..4], &names);
    let (r1, e1, v1) = means(&eps[eps.len() - 50..], &names);
    println!(
        "open city, 300 episodes: return {r0:.2} -> {r1:.2}, {e0:.0} -> {e1:.0} J/slot, violations {v0:.1} -> {v1:.1}"
    );
    // Hovering costs 288 J per slot and the least-power speed 248 J; full-length moves
    // cost about 650 J. The trained policy flies slowly and stays in the box.
    assert!(e1 <= 330.0, "energy {e1:.1} J/slot over the last 50 episodes");
    assert!(r1 >= r0 + 3.0, "return {r0:.2} -> {r1:.2}");
    assert!(v1 <= v0 / 4.0, "violations {v0:.1} -> {v1:.1}");
    // The cause of the old failure: with the old initial std (log-std 0) most samples
    // are full-length moves, and the same training does not get them down.
    let (eps, names) = train(PpoConfig { seed: 1, log_std_init: 0.0, ..shipped }, 100);
    let (_, e_old, _) = means(&eps[eps.len() - 50..], &names);
    println!("log-std 0, 100 episodes: {e_old:.0} J/slot");
    assert!(e_old > 500.0, "log-std 0: {e_old:.1} J/slot");
}

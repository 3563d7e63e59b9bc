//! A variant's teacher: a reference planner whose flights warm-start the learner
//! (behaviour cloning, [`airis_rl::demo`]), an airis extension beyond the paper.
//!
//! Implementation details:
//! 1. The teacher flies `episodes` episodes of the run's own scenario, episode `k`
//!    reset with `child_seed(seed, Demonstration, k)`: a stream of its own, disjoint
//!    from the training episodes and the held-out evaluation episodes.
//! 2. Its flights are replayed (the user paths are exogenous, so a replay meets the
//!    same users) to record the observation before each action, the action and the
//!    reward: the learner sees exactly what it would have seen flying them.
//! 3. The planner (the beam search by default, the lattice planner with `lattice`)
//!    needs `phase_mode = "control"` and displacement actions.
//! 4. With `dagger_rounds` (DAgger, Ross et al. 2011, with the learner flying alone
//!    after the first round): each round the warm-started policy flies
//!    `dagger_episodes` further episodes of the same stream, the planner labels every
//!    state it reaches with its own action ([`airis_env::uav_irs::planner::Pilot`]),
//!    the labels join the demonstrations, and the policy is fitted again
//!    (`dagger_epochs` passes, actor only), so that it learns what to do where its
//!    own mistakes lead.
//!    The planner labels a state in one of two ways ([`Expert`]): `replan` plans
//!    from the learner's state (Ross et al.'s expert; the lattice then plans again at
//!    every slot the learner leaves its plan), or `track` flies the episode itself
//!    first and labels each state with the move towards where its own flight was
//!    one slot later (clipped to one `D_max`): a tracking expert, one plan per
//!    episode whatever the learner does. Both are causal with the causal planner: its
//!    position after slot `t` depends only on what was seen up to `t`.
//! 6. Expert iteration (`expert = "improve"`; Anthony et al. 2017, with a rollout
//!    search as the expert, Bertsekas's rollout algorithm): at each state the learner
//!    visits, every candidate first move is scored by the return of
//!    `improve_horizon` slots: the candidate, then the learner's own deterministic
//!    policy, flown on a copy of the env restored from a snapshot (so it meets the
//!    same users and fading: a privileged, clairvoyant search). The candidates are the
//!    policy's own action, hovering, and 8 headings at the speed of least power,
//!    each level, climbing or descending `D_max / 3`. The best (the first on a tie,
//!    so the policy's own action when nothing beats it) is the label: each round is
//!    one step of approximate policy iteration, distilled. The planner flies only the
//!    first demonstrations. With `improve_rounds`, rounds of expert iteration follow
//!    the DAgger rounds of any expert.
//! 5. Demonstrations cost env episodes that the training budget does not count:
//!    `teacher.json` in the run folder says how many, and the return they reached.

use crate::error::StudyError;
use airis_env::uav_irs::planner::{Foresight, LatticeConfig, Method, Planner, SearchConfig};
use airis_env::{Env, SeedPurpose, UavIrsConfig, UavIrsEnv, child_seed};
use airis_rl::{Demonstrations, Learner, WarmStartConfig, WarmStartStats};
use serde::{Deserialize, Serialize};

/// The teacher of a variant (`[teacher]` in its TOML).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct TeacherConfig {
    /// What the planner knows of the users (default `causal`: only what the learner
    /// sees).
    pub foresight: Foresight,
    /// Episodes it demonstrates (default 100).
    pub episodes: usize,
    /// Its beam-search effort (default beam 8, 8 headings, horizon 5: 98.9% of the
    /// default beam planners' return at a fifth of their cost, docs/reproduction.md).
    pub search: SearchConfig,
    /// The lattice planner's effort instead of the beam search (default none: the
    /// beam). Serialised only when set.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lattice: Option<LatticeConfig>,
    /// How the learner trains on the demonstrations.
    pub warm_start: WarmStartConfig,
    /// DAgger rounds after the first fit (default 0: behaviour cloning only).
    pub dagger_rounds: usize,
    /// Episodes the policy flies per DAgger round (default 50).
    pub dagger_episodes: usize,
    /// Passes over the grown demonstrations per DAgger round (default 10).
    pub dagger_epochs: usize,
    /// How DAgger labels the learner's states (default `replan`). Serialised only
    /// when not the default.
    #[serde(default, skip_serializing_if = "Expert::is_replan")]
    pub expert: Expert,
    /// Rounds of expert iteration (`improve`) after the DAgger rounds (default 0),
    /// whatever `expert` is. Serialised only when set.
    #[serde(default, skip_serializing_if = "is_zero")]
    pub improve_rounds: usize,
    /// Slots of each rollout of expert iteration (default 20; 1 to 300).
    /// Serialised only when not the default.
    #[serde(default = "default_improve_horizon", skip_serializing_if = "TeacherConfig::skip_horizon")]
    pub improve_horizon: usize,
}

fn is_zero(v: &usize) -> bool {
    *v == 0
}

fn default_improve_horizon() -> usize {
    20
}

/// How a state another policy flew into is labelled (module docs, items 4 and 6).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Expert {
    /// The planner plans from the learner's state.
    #[default]
    Replan,
    /// The move towards the planner's own flight of the episode, one slot on.
    Track,
    /// Expert iteration: the best first move of a rollout search that continues
    /// with the learner's own policy, on the env itself (item 6).
    Improve,
}

impl Expert {
    /// Whether this is [`Expert::Replan`].
    pub fn is_replan(&self) -> bool {
        *self == Self::Replan
    }
}

impl Default for TeacherConfig {
    fn default() -> Self {
        Self {
            foresight: Foresight::Causal,
            episodes: 100,
            search: SearchConfig { beam: 8, headings: 8, horizon: 5, ..SearchConfig::default() },
            lattice: None,
            warm_start: WarmStartConfig::default(),
            dagger_rounds: 0,
            dagger_episodes: 50,
            dagger_epochs: 10,
            expert: Expert::Replan,
            improve_rounds: 0,
            improve_horizon: default_improve_horizon(),
        }
    }
}

impl TeacherConfig {
    fn skip_horizon(h: &usize) -> bool {
        *h == default_improve_horizon()
    }

    /// Checks every field.
    pub fn validate(&self) -> Result<(), StudyError> {
        if self.episodes == 0 || self.episodes > 100_000 {
            return Err(crate::error::invalid("teacher.episodes", self.episodes, "1 to 100000"));
        }
        if self.dagger_rounds > 100 || self.dagger_episodes == 0 || self.dagger_episodes > 100_000 {
            let v = format!("{} rounds of {} episodes", self.dagger_rounds, self.dagger_episodes);
            return Err(crate::error::invalid(
                "teacher.dagger_rounds/dagger_episodes",
                v,
                "0 to 100 rounds of 1 to 100000",
            ));
        }
        if self.improve_rounds > 100 {
            return Err(crate::error::invalid("teacher.improve_rounds", self.improve_rounds, "0 to 100"));
        }
        if self.improve_horizon == 0 || self.improve_horizon > 300 {
            return Err(crate::error::invalid("teacher.improve_horizon", self.improve_horizon, "1 to 300"));
        }
        if self.dagger_epochs == 0 || self.dagger_epochs > 10_000 {
            return Err(crate::error::invalid("teacher.dagger_epochs", self.dagger_epochs, "1 to 10000"));
        }
        self.planner()?;
        self.warm_start.validate()?;
        Ok(())
    }

    /// Checks, before a run writes anything, that this teacher can warm-start a
    /// learner of `algo` on `env` (the run's env, built once by the caller): its
    /// fields ([`Self::validate`]), a scenario the planners fly (control phases,
    /// displacement actions), a learner with a warm start (PPO with an mlp actor), and
    /// the memory its demonstrations and its planner hold (at most
    /// [`airis_rl::memory::MAX_MEMORY_BYTES`]).
    pub fn check_run(&self, env: &UavIrsEnv, algo: &airis_rl::AlgoConfig) -> Result<(), StudyError> {
        self.validate()?;
        let env_cfg = env.config();
        Planner::check_config(env_cfg)?;
        let warm = "a learner with a warm start (ppo with an mlp actor)";
        match algo.ppo() {
            None => return Err(crate::error::invalid("teacher", format!("with {}", algo.name()), warm)),
            Some(p) if p.actor != airis_rl::ActorKind::Mlp => {
                return Err(crate::error::invalid("teacher", format!("with a {:?} actor", p.actor), warm));
            }
            Some(_) => {}
        }
        let width = (env.observation_space().dim() + env.action_space().dim() + 1) as u64;
        let episodes = (self.episodes + (self.dagger_rounds + self.improve_rounds) * self.dagger_episodes) as u64;
        let demos = episodes.saturating_mul(env_cfg.horizon as u64).saturating_mul(width).saturating_mul(8);
        let bytes = demos.saturating_add(self.planner()?.memory_estimate());
        if bytes > airis_rl::memory::MAX_MEMORY_BYTES {
            return Err(crate::error::invalid(
                "teacher (episodes, dagger_rounds x dagger_episodes, search.beam x headings x horizon)",
                format!("an estimated {:.1} GiB", bytes as f64 / (1u64 << 30) as f64),
                format!("at most {} GiB", airis_rl::memory::MAX_MEMORY_BYTES >> 30),
            ));
        }
        Ok(())
    }

    /// The planner it flies: the lattice with `lattice` set, the beam otherwise.
    pub fn planner(&self) -> Result<Planner, StudyError> {
        let method = self.lattice.map_or(Method::Beam(self.search), Method::Lattice);
        Ok(Planner::with_method(self.foresight, method)?)
    }
}

/// What a run's teacher did (its `teacher.json`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TeacherReport {
    /// The teacher's config.
    pub teacher: TeacherConfig,
    /// Demonstrated env steps.
    pub steps: usize,
    /// The teacher's mean return over its episodes.
    pub mean_return: f64,
    /// The warm start's final fits.
    pub fit: WarmStartStats,
    /// Each DAgger round's mean return of the policy flying (before its refit).
    #[serde(default)]
    pub dagger_returns: Vec<f64>,
    /// Seconds the planner flew and the learner fitted.
    pub wall_s: f64,
}

/// The teacher's demonstrations on `scenario` for a run of seed `seed`, and their
/// mean return.
pub fn demonstrations(
    scenario: &UavIrsConfig,
    teacher: &TeacherConfig,
    seed: u64,
) -> Result<(Demonstrations, f64), StudyError> {
    demonstrations_observed(scenario, teacher, seed, &mut |_| {})
}

/// [`demonstrations`], calling `flown(k)` after the planner's `k`-th flight.
fn demonstrations_observed(
    scenario: &UavIrsConfig,
    teacher: &TeacherConfig,
    seed: u64,
    flown_k: &mut dyn FnMut(usize),
) -> Result<(Demonstrations, f64), StudyError> {
    let planner = teacher.planner()?;
    let mut env = UavIrsEnv::new(scenario.clone())?;
    let (od, ad) = (env.observation_space().dim(), env.action_space().dim());
    let mut demos = Demonstrations::new(od, ad);
    let mut total = 0.0;
    for k in 0..teacher.episodes {
        let reset = child_seed(seed, SeedPurpose::Demonstration, k as u64);
        let flown = planner.fly(&mut env, reset, |_, _| {})?;
        total += flown.ret;
        let mut obs = env.reset(Some(reset)).0.to_vec();
        for a in &flown.actions {
            let s = env.step(a)?;
            demos.push(&obs, a, s.reward);
            obs.clear();
            obs.extend_from_slice(s.obs);
        }
        demos.end_episode();
        flown_k(k + 1);
    }
    Ok((demos, total / teacher.episodes as f64))
}

/// Warm-starts `learner` on `teacher`'s flights of `scenario` for a run of seed
/// `seed`, then runs the DAgger rounds; returns the report.
pub fn warm_start(
    learner: &mut dyn Learner,
    scenario: &UavIrsConfig,
    teacher: &TeacherConfig,
    seed: u64,
) -> Result<TeacherReport, StudyError> {
    warm_start_observed(learner, scenario, teacher, seed, &mut |_, _| {})
}

/// Every teacher episode of [`warm_start`] (demonstrations, then the DAgger and
/// improvement rounds' episodes).
pub fn teacher_episodes(teacher: &TeacherConfig) -> usize {
    teacher.episodes + (teacher.dagger_rounds + teacher.improve_rounds) * teacher.dagger_episodes
}

/// [`warm_start`], calling `progress(done, total)` after each of its
/// [`teacher_episodes`] episodes, so that a long teacher phase shows.
pub fn warm_start_observed(
    learner: &mut dyn Learner,
    scenario: &UavIrsConfig,
    teacher: &TeacherConfig,
    seed: u64,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<TeacherReport, StudyError> {
    let t0 = std::time::Instant::now();
    let all = teacher_episodes(teacher);
    let (mut demos, mean_return) = demonstrations_observed(scenario, teacher, seed, &mut |k| progress(k, all))?;
    let mut fit = learner.warm_start(&demos, &teacher.warm_start)?;
    let planner = teacher.planner()?;
    let mut env = UavIrsEnv::new(scenario.clone())?;
    let refit = WarmStartConfig { epochs: teacher.dagger_epochs, value: false, ..teacher.warm_start.clone() };
    let mut dagger_returns = Vec::new();
    for round in 0..teacher.dagger_rounds + teacher.improve_rounds {
        let mut policy = learner.policy()?;
        let mut total = 0.0;
        let expert = if round < teacher.dagger_rounds { teacher.expert } else { Expert::Improve };
        for k in 0..teacher.dagger_episodes {
            let index = teacher.episodes + round * teacher.dagger_episodes + k;
            let reset = child_seed(seed, SeedPurpose::Demonstration, index as u64);
            total += match expert {
                Expert::Replan => labelled_episode(policy.as_mut(), &planner, &mut env, reset, &mut demos)?,
                Expert::Track => tracked_episode(policy.as_mut(), &planner, &mut env, reset, &mut demos)?,
                Expert::Improve => {
                    improved_episode(policy.as_mut(), &mut env, reset, teacher.improve_horizon, &mut demos)?
                }
            };
            progress(index + 1, all);
        }
        dagger_returns.push(total / teacher.dagger_episodes as f64);
        fit = learner.warm_start(&demos, &refit)?;
    }
    Ok(TeacherReport {
        teacher: teacher.clone(),
        steps: demos.len(),
        mean_return,
        fit,
        dagger_returns,
        wall_s: t0.elapsed().as_secs_f64(),
    })
}

/// One episode flown by `policy` (reset with `reset`), every state labelled by
/// `label` into `demos`; returns the policy's return. `label` sees the env before the
/// step, the policy, and the policy's action and next state there.
fn flown_episode(
    policy: &mut dyn airis_rl::Policy,
    env: &mut UavIrsEnv,
    reset: u64,
    demos: &mut Demonstrations,
    mut label: impl FnMut(
        &mut UavIrsEnv,
        &mut dyn airis_rl::Policy,
        &[f64],
        &airis_rl::PolicyState,
    ) -> Result<[f64; 3], StudyError>,
) -> Result<f64, StudyError> {
    let mut obs = env.reset(Some(reset)).0.to_vec();
    let mut state = policy.initial_state();
    let mut ret = 0.0;
    loop {
        let (action, next) = policy.act(&obs, state.clone());
        let l = label(env, policy, &action, &next)?;
        state = next;
        let s = env.step(&action)?;
        demos.push(&obs, &l, s.reward);
        ret += s.reward;
        if s.done() {
            break;
        }
        obs.clear();
        obs.extend_from_slice(s.obs);
    }
    demos.end_episode();
    Ok(ret)
}

/// One episode flown by `policy`, every state labelled with the planner's action
/// into `demos`; returns the policy's return.
fn labelled_episode(
    policy: &mut dyn airis_rl::Policy,
    planner: &Planner,
    env: &mut UavIrsEnv,
    reset: u64,
    demos: &mut Demonstrations,
) -> Result<f64, StudyError> {
    // The pilot is made at the episode's first slot, just after the reset.
    let mut pilot = None;
    flown_episode(policy, env, reset, demos, |env, _, _, _| {
        let p = match &mut pilot {
            Some(p) => p,
            None => pilot.insert(planner.pilot(env)?),
        };
        Ok(p.plan(env).0)
    })
}

/// One episode flown by `policy`, every state labelled with the move towards the
/// planner's own flight of the same episode one slot on (module docs, item 4), into
/// `demos`; returns the policy's return.
fn tracked_episode(
    policy: &mut dyn airis_rl::Policy,
    planner: &Planner,
    env: &mut UavIrsEnv,
    reset: u64,
    demos: &mut Demonstrations,
) -> Result<f64, StudyError> {
    let mut path = Vec::with_capacity(env.config().horizon);
    planner.fly(env, reset, |r, info| {
        if r.is_some() {
            path.push(info.uav_m);
        }
    })?;
    let d_max = env.config().max_displacement_m;
    flown_episode(policy, env, reset, demos, |env, _, _, _| {
        let (here, target) = (env.uav(), path[env.info().t.min(path.len() - 1)]);
        let mut label = [(target[0] - here.x) / d_max, (target[1] - here.y) / d_max, (target[2] - here.z) / d_max];
        let norm = label.iter().map(|v| v * v).sum::<f64>().sqrt();
        if norm > 1.0 {
            label.iter_mut().for_each(|v| *v /= norm);
        }
        Ok(label)
    })
}

/// The candidate first moves of expert iteration (module docs, item 6), after the
/// policy's own action `own`, into `out`.
fn candidates(own: &[f64], env: &UavIrsEnv, out: &mut Vec<[f64; 3]>) {
    out.clear();
    out.push([own[0], own[1], own[2]]);
    out.push([0.0; 3]);
    let cfg = env.config();
    let h = (env.energy().min_power_speed().0 * cfg.slot_s / cfg.max_displacement_m).min(1.0);
    let v = (1.0 - h * h).max(0.0).sqrt().min(1.0 / 3.0);
    for k in 0..8 {
        let a = std::f64::consts::FRAC_PI_4 * k as f64;
        for z in [0.0, -v, v] {
            out.push([h * a.cos(), h * a.sin(), z]);
        }
    }
}

/// One episode flown by `policy`, every state labelled with the best first move of
/// the rollout search (module docs, item 6) into `demos`; returns the policy's
/// return.
fn improved_episode(
    policy: &mut dyn airis_rl::Policy,
    env: &mut UavIrsEnv,
    reset: u64,
    horizon: usize,
    demos: &mut Demonstrations,
) -> Result<f64, StudyError> {
    use airis_env::Snapshot;
    let (mut cands, mut o) = (Vec::new(), Vec::new());
    flown_episode(policy, env, reset, demos, |env, policy, own, next| {
        let snap = env.snapshot();
        candidates(own, env, &mut cands);
        let mut best = (f64::NEG_INFINITY, 0);
        for (i, c) in cands.iter().enumerate() {
            env.restore(&snap)?;
            let mut s = env.step(c)?;
            let (mut g, mut st) = (s.reward, next.clone());
            for _ in 1..horizon {
                if s.done() {
                    break;
                }
                o.clear();
                o.extend_from_slice(s.obs);
                let (a, n) = policy.act(&o, st);
                st = n;
                s = env.step(&a)?;
                g += s.reward;
            }
            if g > best.0 {
                best = (g, i);
            }
        }
        env.restore(&snap)?;
        Ok(cands[best.1])
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use airis_env::uav_irs::planner::Foresight;
    use airis_rl::PolicyState;

    /// A policy that replays a fixed list of actions.
    struct Replay(Vec<[f64; 3]>, usize);

    impl airis_rl::Policy for Replay {
        fn initial_state(&self) -> PolicyState {
            PolicyState::zeros(0)
        }
        fn act(&mut self, _: &[f64], s: PolicyState) -> (Vec<f64>, PolicyState) {
            self.1 += 1;
            (self.0[self.1 - 1].to_vec(), s)
        }
    }

    /// On the planner's own flight both experts label each state with the planner's
    /// own action; off it, the tracking label points back at the planner's path.
    #[test]
    fn both_experts_label_the_planners_flight_with_its_actions() {
        let cfg =
            UavIrsConfig { horizon: 25, phase_mode: airis_env::PhaseMode::Control, ..UavIrsConfig::single_user() };
        let mut env = UavIrsEnv::new(cfg).unwrap();
        let effort = LatticeConfig { cell_m: 20.0, levels: 3, refine: 1, ..LatticeConfig::default() };
        for (planner, track) in [
            (Planner::lattice(Foresight::Clairvoyant, effort).unwrap(), true),
            (Planner::lattice(Foresight::Causal, effort).unwrap(), true),
            (
                Planner::new(
                    Foresight::Causal,
                    SearchConfig { beam: 4, headings: 8, horizon: 3, ..Default::default() },
                )
                .unwrap(),
                false,
            ),
        ] {
            let flown = planner.fly(&mut env, 5, |_, _| {}).unwrap();
            let mut demos = Demonstrations::new(env.observation_space().dim(), 3);
            let mut replay = Replay(flown.actions.clone(), 0);
            let ret = if track {
                tracked_episode(&mut replay, &planner, &mut env, 5, &mut demos).unwrap()
            } else {
                labelled_episode(&mut replay, &planner, &mut env, 5, &mut demos).unwrap()
            };
            assert_eq!(ret, flown.ret);
            assert_eq!(demos.len(), flown.actions.len());
            for (t, a) in flown.actions.iter().enumerate() {
                for (j, (got, want)) in demos.actions[3 * t..3 * t + 3].iter().zip(a).enumerate() {
                    assert!((got - want).abs() < 1e-9, "{}: slot {t} entry {j}: {got} vs {want}", planner.name());
                }
            }
        }
        // A policy that only climbs is labelled back towards the planner's path: at
        // the last slot, the unit vector from where it is to where the planner was.
        let planner = Planner::lattice(Foresight::Clairvoyant, effort).unwrap();
        let mut path = Vec::new();
        planner
            .fly(&mut env, 5, |r, info| {
                if r.is_some() {
                    path.push(info.uav_m)
                }
            })
            .unwrap();
        let mut demos = Demonstrations::new(env.observation_space().dim(), 3);
        let mut climb = Replay(vec![[0.0, 0.0, 1.0]; 25], 0);
        tracked_episode(&mut climb, &planner, &mut env, 5, &mut demos).unwrap();
        let mut here = env.reset(Some(5)).1.uav_m;
        for _ in 0..24 {
            here = env.step(&[0.0, 0.0, 1.0]).unwrap().info.uav_m;
        }
        let gap: Vec<f64> = (0..3).map(|j| path[24][j] - here[j]).collect();
        let g = gap.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!(g > env.config().max_displacement_m, "the gap {g}");
        let last = &demos.actions[3 * 24..];
        for j in 0..3 {
            assert!((last[j] - gap[j] / g).abs() < 1e-9, "the last label {last:?} against {gap:?}");
        }
    }

    /// With a one-slot rollout, expert iteration's label is the candidate of the
    /// best immediate reward, recomputed here from a fresh reset for every slot.
    #[test]
    fn expert_iteration_labels_the_best_candidate() {
        let cfg =
            UavIrsConfig { horizon: 12, phase_mode: airis_env::PhaseMode::Control, ..UavIrsConfig::single_user() };
        let mut env = UavIrsEnv::new(cfg).unwrap();
        let own = [0.2, -0.1, 0.05];
        let mut demos = Demonstrations::new(env.observation_space().dim(), 3);
        let mut policy = Replay(vec![own; 12], 0);
        improved_episode(&mut policy, &mut env, 9, 1, &mut demos).unwrap();
        assert_eq!(demos.len(), 12);
        let mut cands = Vec::new();
        candidates(&own, &env, &mut cands);
        assert_eq!(cands.len(), 26);
        for t in 0..12 {
            let score = |c: &[f64; 3], env: &mut UavIrsEnv| {
                env.reset(Some(9));
                for _ in 0..t {
                    env.step(&own).unwrap();
                }
                env.step(c).unwrap().reward
            };
            let scores: Vec<f64> = cands.iter().map(|c| score(c, &mut env)).collect();
            let best = scores.iter().enumerate().fold(0, |b, (i, s)| if *s > scores[b] { i } else { b });
            assert_eq!(&demos.actions[3 * t..3 * t + 3], &cands[best][..], "slot {t}: scores {scores:?}");
        }
    }
}

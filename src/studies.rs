//! The paper's studies as definitions, shared by the study examples, the committed
//! results under `results/` and the tests that check those results.
//!
//! | study | paper | variants x scenarios |
//! |---|---|---|
//! | `single_user` | Fig. 4 | EPPO, PPO, PPO+PC, PPO+NECSA, DDPG, TD3, SAC on one user, and AIRIS-PPO and AIRIS-DAgger (ours) |
//! | `ablation` | Fig. 5 | the eight PPO-family variants on one user |
//! | `multi_user` | Figs. 7-8 | all five algorithms and AIRIS-PPO (ours) with 5 users; EPPO alone with 2 to 4 |
//! | `irs_elements` | Fig. 9 | EPPO with M = 16, 36, 64, 100, 144 |
//! | `user_count` | Fig. 10 | EPPO with 2 to 5 users |
//! | `planner_gap` | (ours) | EPPO and PPO+PC on one user, beside the reference planners on the held-out episodes |

use airis_env::UavIrsConfig;
use airis_study::StudyDef;

/// A study definition, or the error of a shipped config.
pub type Study = Result<StudyDef, Box<dyn std::error::Error>>;

/// Fig. 4: EPPO against the baselines, one user, and airis's own variants
/// (`configs/airis_ppo.toml`, issue 28; `configs/airis_dagger.toml`, issue 39) as
/// extra rows.
pub fn single_user() -> Study {
    let variants = crate::variants::many(&[
        "eppo",
        "ppo",
        "ppo_pc",
        "ppo_necsa",
        "ddpg",
        "td3",
        "sac",
        "airis_ppo",
        "airis_dagger",
    ])?;
    Ok(StudyDef::single_user("single_user", variants, 100))
}

/// Fig. 5: the ablation of EPPO's parts, one user.
pub fn ablation() -> Study {
    let variants = crate::variants::many(&[
        "ppo",
        "ppo_lstm",
        "ppo_gru",
        "ppo_mogrifier",
        "ppo_necsa",
        "ppo_pc",
        "ppo_pc_mogrifier",
        "eppo",
    ])?;
    Ok(StudyDef::single_user("ablation", variants, 100))
}

/// Figs. 7 and 8: five algorithms with 5 users, and EPPO's trajectories with 2 to 4;
/// airis's own variant (`configs/airis_ppo.toml`) as an extra row with 5 users.
pub fn multi_user() -> Study {
    let scenarios = (2..=5)
        .rev()
        .map(|n| Ok((format!("{n}_users"), UavIrsConfig::multi_user(n)?)))
        .collect::<Result<Vec<_>, airis_env::EnvError>>()?;
    let variants = crate::variants::many(&["eppo", "ppo", "sac", "td3", "ddpg", "airis_ppo"])?;
    // EPPO alone with 2 to 4 users; all five algorithms with 5.
    let eppo = vec![variants[0].name.clone()];
    let only = (2..=4).map(|n| (format!("{n}_users"), eppo.clone())).collect();
    Ok(StudyDef { name: "multi_user".into(), variants, scenarios, quick_episodes: 100, first_seed: 1, only })
}

/// Fig. 9: EPPO over the number of IRS elements.
pub fn irs_elements() -> Study {
    let scenarios = [4usize, 6, 8, 10, 12]
        .iter()
        .map(|&side| {
            let mut c = UavIrsConfig::single_user();
            c.channel.rows = side;
            c.channel.cols = side;
            (format!("M={}", side * side), c)
        })
        .collect();
    let variants = crate::variants::many(&["eppo"])?;
    Ok(StudyDef { name: "irs_elements".into(), variants, scenarios, quick_episodes: 100, first_seed: 1, only: vec![] })
}

/// Fig. 10: EPPO over the number of users.
pub fn user_count() -> Study {
    let scenarios = (2..=5)
        .map(|n| Ok((format!("{n}_users"), UavIrsConfig::multi_user(n)?)))
        .collect::<Result<Vec<_>, airis_env::EnvError>>()?;
    let variants = crate::variants::many(&["eppo"])?;
    Ok(StudyDef { name: "user_count".into(), variants, scenarios, quick_episodes: 100, first_seed: 1, only: vec![] })
}

/// The gap to the reference planners: the two best learners of Fig. 4, evaluated by
/// the protocol on the held-out episodes the planners fly.
pub fn planner_gap() -> Study {
    let variants = crate::variants::many(&["eppo", "ppo_pc"])?;
    Ok(StudyDef::single_user("planner_gap", variants, 100))
}

/// Every study, in the paper's order, then ours.
pub fn all() -> Result<Vec<StudyDef>, Box<dyn std::error::Error>> {
    [single_user, ablation, multi_user, irs_elements, user_count, planner_gap].iter().map(|f| f()).collect()
}

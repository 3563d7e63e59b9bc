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
//! | `irs_hardware` | (ours) | EPPO, PPO+PC, PPO and AIRIS-DAgger on one user, on the IRS as built: 1 to 3 phase bits, the practical amplitude, CSI error at 3 variances |
//! | `helsinki` | (ours) | PPO+PC, EPPO and AIRIS-PPO in a real district (OpenStreetMap, central Helsinki) with 1 and 5 users |

use airis_channel::{IrsHardware, Reflection};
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

/// The CSI-error variances of `irs_hardware` (normalised; docs/model.md, "The IRS as
/// built"): an estimate 10 dB, 3 dB and -3 dB above its error per element.
pub const IRS_HARDWARE_CSI_VARIANCES: [f64; 3] = [0.1, 0.5, 2.0];

/// The IRS as built (issue 44): the single-user scenario on the ideal surface (the
/// `single_user` scenario itself, so its runs are those of the `single_user` study),
/// with 1, 2 and 3 phase bits, with the practical amplitude of Abeywickrama et al.
/// (closed-form phases), and with CSI error at [`IRS_HARDWARE_CSI_VARIANCES`]. EPPO
/// and PPO+PC run everywhere; PPO (learned phases, which use no channel knowledge)
/// on the ideal, quantised, practical and largest-error surfaces; AIRIS-DAgger, the
/// best shipped learner, on the ideal surface, at 1 bit and at the largest error.
pub fn irs_hardware() -> Study {
    let with = |irs: IrsHardware| {
        let mut c = UavIrsConfig::single_user();
        c.channel.irs = irs;
        c
    };
    let mut scenarios = vec![("single_user".to_string(), UavIrsConfig::single_user())];
    for bits in 1..=3u32 {
        let name = if bits == 1 { "1_bit".to_string() } else { format!("{bits}_bits") };
        scenarios.push((name, with(IrsHardware { bits, ..Default::default() })));
    }
    scenarios
        .push(("practical".into(), with(IrsHardware { reflection: Reflection::practical(), ..Default::default() })));
    for s in IRS_HARDWARE_CSI_VARIANCES {
        scenarios.push((format!("csi_{s}"), with(IrsHardware { csi_error_variance: s, ..Default::default() })));
    }
    let variants = crate::variants::many(&["eppo", "ppo_pc", "ppo", "airis_dagger"])?;
    let names = |k: usize| variants[..k].iter().map(|v| v.name.clone()).collect::<Vec<_>>();
    let largest = format!("csi_{}", IRS_HARDWARE_CSI_VARIANCES[2]);
    let mut only = vec![];
    for (label, _) in &scenarios {
        let k = match label.as_str() {
            "single_user" | "1_bit" => 4,
            l if l == largest => 4,
            "2_bits" | "3_bits" | "practical" => 3,
            _ => 2,
        };
        only.push((label.clone(), names(k)));
    }
    Ok(StudyDef { name: "irs_hardware".into(), variants, scenarios, quick_episodes: 100, first_seed: 1, only })
}

/// The real district's OpenStreetMap file, relative to the repository's root (where
/// the study examples run): a path relative to a fixed root keeps the runs' and the
/// planners' identities the same on every machine, and the file's content is in the
/// identity too (its FNV-1a hash).
pub const HELSINKI_OSM: &str = "data/osm/helsinki.osm.pbf";

/// A Helsinki scenario (`configs/scenarios/helsinki*.toml`) with its district file
/// named from the repository's root.
pub fn helsinki_scenario(toml: &str) -> Result<UavIrsConfig, Box<dyn std::error::Error>> {
    let mut cfg = UavIrsConfig::from_toml_str(toml)?;
    let osm = cfg.city.osm.as_mut().ok_or("a Helsinki scenario has a [city.osm] table")?;
    osm.file = HELSINKI_OSM.into();
    Ok(cfg)
}

/// A real district (issue 42): PPO+PC, EPPO and AIRIS-PPO in central Helsinki
/// (`configs/scenarios/helsinki.toml`, `helsinki_five_users.toml`), with 1 and 5
/// users, beside the reference planners. Run it from the repository's root.
pub fn helsinki() -> Study {
    let scenarios = vec![
        ("1_user".to_string(), helsinki_scenario(include_str!("../configs/scenarios/helsinki.toml"))?),
        ("5_users".to_string(), helsinki_scenario(include_str!("../configs/scenarios/helsinki_five_users.toml"))?),
    ];
    let variants = crate::variants::many(&["ppo_pc", "eppo", "airis_ppo"])?;
    Ok(StudyDef { name: "helsinki".into(), variants, scenarios, quick_episodes: 100, first_seed: 1, only: vec![] })
}

/// Every study, in the paper's order, then ours.
pub fn all() -> Result<Vec<StudyDef>, Box<dyn std::error::Error>> {
    [single_user, ablation, multi_user, irs_elements, user_count, planner_gap, irs_hardware, helsinki]
        .iter()
        .map(|f| f())
        .collect()
}

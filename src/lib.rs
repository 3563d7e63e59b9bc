//! # airis: a UAV-carried IRS for urban mmWave, simulated and learned
//!
//! This facade re-exports the workspace's crates, so that one dependency brings
//! the whole stack. Each crate is also usable on its own:
//!
//! - [`geom`] (airis-geom): the city, exact line-of-sight blockage, user mobility.
//! - [`channel`] (airis-channel): mmWave links, IRS steering, phase control, rate.
//! - [`energy`] (airis-energy): rotary-wing propulsion power and energy.
//! - [`env`](mod@env) (airis-env): the Gymnasium-shaped env trait, the UAV-IRS MDP, Pendulum-v1.
//! - [`rl`] (airis-rl): PPO, recurrent PPO, NECSA and EPPO on burn.
//! - [`study`] (airis-study): runs, logs, figures and tables.
//! - [`validate`] (airis-validate): the numeric and file-input checks every config shares.
//!
//! [`variants`] embeds the paper's algorithm variants (the files under `configs/`);
//! [`trace`] writes an env's steps as JSON lines for cross-checks; [`studies`] defines
//! the paper's studies.
//!
//! ```
//! use airis::geom::{City, CityConfig};
//! let city = City::generate(&CityConfig::default()).unwrap();
//! assert_eq!(city.buildings().len(), 72);
//! let eppo = airis::variants::get("eppo").unwrap();
//! assert_eq!(eppo.name, "EPPO");
//! ```

pub use airis_channel as channel;
pub use airis_energy as energy;
pub use airis_env as env;
pub use airis_geom as geom;
pub use airis_rl as rl;
pub use airis_study as study;
pub use airis_validate as validate;

pub mod studies;
pub mod trace;

pub mod variants {
    //! The paper's algorithm variants, embedded from `configs/*.toml`.

    use airis_study::{StudyError, Variant};

    include!(concat!(env!("OUT_DIR"), "/variants.rs"));

    /// The variant of file stem `stem` (e.g. `eppo`).
    pub fn get(stem: &str) -> Result<Variant, StudyError> {
        let (_, text) = FILES.iter().find(|(s, _)| *s == stem).ok_or_else(|| StudyError::Invalid {
            field: "variant".into(),
            value: format!("`{stem}`"),
            allowed: format!("one of {:?}", FILES.iter().map(|f| f.0).collect::<Vec<_>>()),
        })?;
        Variant::from_toml_str(text)
    }

    /// Several variants by stem.
    pub fn many(stems: &[&str]) -> Result<Vec<Variant>, StudyError> {
        stems.iter().map(|s| get(s)).collect()
    }
}

pub mod cli {
    //! The examples' entry point: errors print as their message (naming the field
    //! and what is allowed) rather than as a debug dump, with exit status 2.

    /// Runs `body`; on error prints `error: <message>` to stderr and returns exit
    /// status 2 (75, [`airis_study::STOPPED_EXIT_CODE`], for a run stopped by a
    /// signal after its checkpoint), else 0.
    pub fn main(body: impl FnOnce() -> Result<(), Box<dyn std::error::Error>>) -> std::process::ExitCode {
        match body() {
            Ok(()) => std::process::ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("error: {e}");
                let stopped = e
                    .downcast_ref::<airis_study::StudyError>()
                    .is_some_and(|s| matches!(s, airis_study::StudyError::Stopped { .. }));
                std::process::ExitCode::from(if stopped { airis_study::STOPPED_EXIT_CODE } else { 2 })
            }
        }
    }

    /// The study examples' `main`: parses [`airis_study::StudyArgs`] and runs
    /// [`airis_study::run_cli`] on the study `def` builds, through [`main`].
    pub fn study(def: fn() -> crate::studies::Study) -> std::process::ExitCode {
        main(|| {
            let args = <airis_study::StudyArgs as clap::Parser>::parse();
            airis_study::run_cli(&def()?, &args)?;
            Ok(())
        })
    }
}

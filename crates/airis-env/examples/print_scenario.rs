//! Prints the default scenario config, a starting point for your own.
//!
//! ```text
//! cargo run -p airis-env --example print_scenario            # single user, TOML
//! cargo run -p airis-env --example print_scenario -- 3 json  # three users, JSON
//! ```

use airis_env::{PhaseMode, UavIrsConfig};
use clap::{Parser, ValueEnum};

#[derive(Debug, Clone, Copy, ValueEnum)]
enum Format {
    Toml,
    Json,
}

/// Prints the default scenario config.
#[derive(Debug, Parser)]
struct Args {
    /// Users (1 to 8).
    #[arg(default_value_t = 1)]
    users: usize,
    /// Output format.
    #[arg(value_enum, default_value = "toml")]
    format: Format,
    /// Learned phases (the agent sets the IRS phases) instead of phase control.
    #[arg(long)]
    learned: bool,
}

fn main() {
    let args = Args::parse();
    let text = UavIrsConfig::multi_user(args.users).and_then(|cfg| {
        let cfg = if args.learned { UavIrsConfig { phase_mode: PhaseMode::Learned, ..cfg } } else { cfg };
        match args.format {
            Format::Json => serde_json::to_string_pretty(&cfg)
                .map(|t| t + "\n")
                .map_err(|e| airis_env::EnvError::File { path: "<json>".into(), reason: e.to_string() }),
            Format::Toml => cfg.to_toml(),
        }
    });
    match text {
        Ok(t) => print!("{t}"),
        Err(e) => {
            eprintln!("print_scenario: {e}");
            std::process::exit(2);
        }
    }
}

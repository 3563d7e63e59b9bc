//! Prints the default scenario config, a starting point for your own.
//!
//! ```text
//! cargo run -p airis-env --example print_scenario            # single user, TOML
//! cargo run -p airis-env --example print_scenario -- 3 json  # three users, JSON
//! ```

use airis_env::UavIrsConfig;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let users = match args.first().map(|s| s.parse::<usize>()) {
        None => 1,
        Some(Ok(n)) => n,
        Some(Err(_)) => {
            eprintln!("print_scenario: the first argument is the user count (1 to {})", airis_env::MAX_USERS);
            std::process::exit(2);
        }
    };
    let cfg = match UavIrsConfig::multi_user(users) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("print_scenario: {e}");
            std::process::exit(2);
        }
    };
    match args.get(1).map(String::as_str) {
        Some("json") => println!("{}", serde_json::to_string_pretty(&cfg).unwrap_or_default()),
        None | Some("toml") => print!("{}", cfg.to_toml()),
        Some(other) => {
            eprintln!("print_scenario: format `{other}`: use toml or json");
            std::process::exit(2);
        }
    }
}

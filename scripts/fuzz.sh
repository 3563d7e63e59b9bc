#!/usr/bin/env bash
# Opt-in fuzzing of scenario-config parsing (not part of CI).
#
#   scripts/fuzz.sh [SECONDS]     # default 300
#
# Needs a nightly toolchain (rustup toolchain install nightly) and cargo-fuzz,
# which this script installs with `cargo install cargo-fuzz --locked` when it is
# missing. The corpus starts from fuzz/seeds/scenario_config and grows in
# fuzz/corpus/scenario_config (git-ignored); crashes land in fuzz/artifacts/.
# Record the time run and the findings in docs/fuzzing.md.
set -euo pipefail
cd "$(dirname "$0")/.."
secs="${1:-300}"
case "$secs" in ''|*[!0-9]*) echo "fuzz.sh: SECONDS must be a whole number, got '$secs'" >&2; exit 2;; esac
if ! cargo +nightly --version >/dev/null 2>&1; then
  echo "fuzz.sh: a nightly toolchain is needed: rustup toolchain install nightly" >&2
  exit 2
fi
if ! cargo fuzz --version >/dev/null 2>&1; then
  cargo install cargo-fuzz --locked
fi
corpus=fuzz/corpus/scenario_config
mkdir -p "$corpus"
cp -n fuzz/seeds/scenario_config/* "$corpus"/ 2>/dev/null || true
# -timeout: one input may take at most 10 s (city generation and 8 steps);
# -rss_limit_mb: a config may not make the process use more than 2 GiB.
cargo +nightly fuzz run scenario_config "$corpus" -- \
  -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1

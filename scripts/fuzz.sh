#!/usr/bin/env bash
# Opt-in fuzzing of scenario-config parsing (not part of CI).
#
#   scripts/fuzz.sh [SECONDS]     # default 300
#
# Uses a nightly toolchain when one is installed (libFuzzer with AddressSanitizer);
# without one it builds on the default toolchain with RUSTC_BOOTSTRAP=1 and no
# sanitizer (panics, timeouts and memory limits are still caught). cargo-fuzz is
# installed with `cargo install cargo-fuzz --locked` when it is missing.
# AIRIS_FUZZ_STABLE=1 forces the stable path. The corpus starts from fuzz/seeds/scenario_config and grows in
# fuzz/corpus/scenario_config (git-ignored); crashes land in fuzz/artifacts/.
# Record the time run and the findings in docs/fuzzing.md.
set -euo pipefail
cd "$(dirname "$0")/.."
secs="${1:-300}"
case "$secs" in ''|*[!0-9]*) echo "fuzz.sh: SECONDS must be a whole number, got '$secs'" >&2; exit 2;; esac
toolchain=(+nightly)
sanitizer=()
if [ -n "${AIRIS_FUZZ_STABLE:-}" ] || ! cargo +nightly --version >/dev/null 2>&1; then
  echo "fuzz.sh: no nightly toolchain: using the default one with RUSTC_BOOTSTRAP=1 and no sanitizer" >&2
  export RUSTC_BOOTSTRAP=1
  toolchain=()
  sanitizer=(--sanitizer none)
fi
if ! cargo fuzz --version >/dev/null 2>&1; then
  cargo install cargo-fuzz --locked
fi
corpus=fuzz/corpus/scenario_config
mkdir -p "$corpus"
cp -n fuzz/seeds/scenario_config/* "$corpus"/ 2>/dev/null || true
# -timeout: one input may take at most 10 s (city generation and 8 steps);
# -rss_limit_mb: a config may not make the process use more than 2 GiB.
cargo "${toolchain[@]}" fuzz run "${sanitizer[@]}" scenario_config "$corpus" -- \
  -max_total_time="$secs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1

#!/usr/bin/env bash
# The stated minimum Rust version (the workspace's rust-version) must hold:
# 1. no package in the locked dependency graph (every feature on) declares a higher rust-version (issue
#    41 found burn =0.22.1, sysinfo and cubecl declaring 1.95 under a stated 1.89);
# 2. the workspace builds on it: with rustc at the MSRV itself (CI's toolchain), the
#    builds of .ci/run are that build; with a newer rustc and an MSRV toolchain
#    installed, `cargo +MSRV check` runs; with neither, it says so and fails.
set -euo pipefail
cd "$(dirname "$0")/.."
msrv=$(sed -n 's/^rust-version = "\(.*\)"$/\1/p' Cargo.toml | head -1)
test -n "$msrv" || { echo "no rust-version in Cargo.toml"; exit 1; }
cargo metadata --format-version 1 --locked --all-features | python3 -c '
import json, sys
msrv = tuple(int(x) for x in sys.argv[1].split("."))
m = json.load(sys.stdin)
ids = {n["id"] for n in m["resolve"]["nodes"]}
ver = lambda p: tuple(int(x) for x in (p.get("rust_version") or "0").split("."))
over = sorted((p["name"], p["rust_version"]) for p in m["packages"] if p["id"] in ids and ver(p) > msrv)
if over:
    sys.exit(f"rust-version {sys.argv[1]} is false: these locked packages need more: {over}")
top = max((ver(p), p["name"]) for p in m["packages"] if p["id"] in ids)
dotted = ".".join(map(str, top[0]))
print(f"msrv: {sys.argv[1]}; the highest rust-version in the locked graph is {top[1]} {dotted}")
' "$msrv"
have=$(rustc --version | awk '{print $2}')
if [ "${have%.*}" = "$msrv" ] || [ "$have" = "$msrv" ]; then
    echo "msrv: rustc $have is the MSRV, so every build of .ci/run is the MSRV build"
elif rustup toolchain list 2>/dev/null | grep -q "^$msrv"; then
    cargo "+$msrv" check --workspace --all-targets --locked
    echo "msrv: cargo +$msrv check passed"
else
    echo "msrv: rustc $have is newer than the MSRV $msrv and no $msrv toolchain is installed: install it (rustup toolchain install $msrv)"
    exit 1
fi

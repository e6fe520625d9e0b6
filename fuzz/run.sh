#!/bin/sh
# Runs every fuzz target for SECONDS (default 300) on one core, one after the other:
#   fuzz/run.sh [SECONDS]
# Needs nightly and cargo-fuzz (`cargo install cargo-fuzz`). New inputs go to
# fuzz/corpus/TARGET (minimise before committing: `cargo +nightly fuzz cmin TARGET`),
# crashes to fuzz/artifacts/TARGET.
set -e
cd "$(dirname "$0")/.."
seconds="${1:-300}"
for target in decode_inputs engine_apply file_loaders; do
    cargo +nightly fuzz run "$target" -- -max_total_time="$seconds" -rss_limit_mb=2048 -print_final_stats=1
done

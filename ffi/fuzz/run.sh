#!/usr/bin/env bash
# Runs the fuzz target for a bounded time (default 60 s): ffi/fuzz/run.sh [SECONDS]
# Needs the nightly toolchain and cargo-fuzz (`cargo install cargo-fuzz`). Any panic (even one
# the guard would catch: libfuzzer-sys aborts on every panic), ASan report or leak is a failure.
set -euo pipefail
cd "$(dirname "$0")"
cargo +nightly fuzz run entry_points -- -max_total_time="${1:-60}" -rss_limit_mb=2048

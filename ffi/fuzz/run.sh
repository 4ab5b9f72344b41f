#!/usr/bin/env bash
# Bounded fuzzing of the C entry points (entry_points) and the scene-file reader (scene_file):
#   ffi/fuzz/run.sh [SECONDS_PER_TARGET]          (default 30)
#
# Works on the stable toolchain: cargo-fuzz passes nightly-only flags (-Zsanitizer=address, the
# sancov passes), which stable rustc accepts with RUSTC_BOOTSTRAP=1; the ASan runtime ships with
# stable's rust-std. cargo-fuzz is installed when missing (`cargo install cargo-fuzz --locked`).
# If it cannot be installed (no network), the stable replay test runs the same target functions
# on deterministic pseudo-random inputs instead (MGP_FUZZ_ITERATIONS, default 20000).
#
# Any panic (libfuzzer-sys aborts on every panic, even one the guard would catch), ASan report,
# leak or timeout is a failure; the input is left in ffi/fuzz/artifacts/<target>/.
# The scene_file corpus starts from scenes/*.toml. CARGO_TARGET_DIR is honoured (a subdirectory
# fuzz/ is used, since the flags differ from a normal build).
set -euo pipefail
seconds="${1:-30}"
here="$(cd "$(dirname "$0")" && pwd)"
repo="$(cd "$here/../.." && pwd)"
cd "$here"
target="${CARGO_TARGET_DIR:-$repo/target}/fuzz"
# The workspace's lock pins the shared dependencies; cargo adds libfuzzer-sys to the copy.
[ -f Cargo.lock ] || cp "$repo/Cargo.lock" Cargo.lock

if ! command -v cargo-fuzz > /dev/null && ! cargo install cargo-fuzz --locked; then
  echo "fuzz: cargo-fuzz unavailable; running the stable replay test instead"
  MGP_FUZZ_ITERATIONS="${MGP_FUZZ_ITERATIONS:-20000}" \
    CARGO_TARGET_DIR="$target" cargo test --release --test replay
  exit 0
fi

export RUSTC_BOOTSTRAP=1
cargo fuzz build --target-dir "$target"
corpus="$target/corpus"
mkdir -p "$corpus/entry_points" "$corpus/scene_file" artifacts/entry_points artifacts/scene_file
cp "$repo"/scenes/*.toml "$corpus/scene_file/"
for t in entry_points scene_file; do
  echo "fuzz: $t for ${seconds}s"
  log="$target/$t.log"
  status=0
  cargo fuzz run "$t" --target-dir "$target" "$corpus/$t" -- \
    -max_total_time="$seconds" -timeout=20 -rss_limit_mb=2048 -max_len=16384 \
    -artifact_prefix="artifacts/$t/" -print_final_stats=1 > "$log" 2>&1 || status=$?
  # libFuzzer's progress lines stay in the log; the summary and any report are shown.
  grep -E '^(Done|stat::number_of_executed_units|stat::peak_rss_mb)|==[0-9]+==|SUMMARY|panicked' "$log" || true
  if [ "$status" -ne 0 ]; then
    tail -n 60 "$log"
    echo "fuzz: $t failed (input in ffi/fuzz/artifacts/$t/)"
    exit 1
  fi
done
echo "fuzz: no findings"

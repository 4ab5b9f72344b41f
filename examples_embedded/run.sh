#!/usr/bin/env bash
# Builds the firmware (Cortex-M4: thumbv7em-none-eabihf, f64 in software; Cortex-M7: the same
# target with target-cpu=cortex-m7, f64 in its FPU) and the host build of the same code, runs
# the firmware under QEMU (mps2-an386, mps2-an500) with -icount, and compares every planned
# configuration bit for bit with the host (and with `mgp plan --json` on scenes/default.toml
# when python3 is there). Prints "N of N tasks bit-identical" and the figures the M4 firmware
# measured; exits non-zero on any difference or failure.
#
# Needs: rustup target thumbv7em-none-eabihf, qemu-system-arm (Debian: apt-get install
# qemu-system-arm). Build profile: release (opt-level 3).
set -euo pipefail
cd "$(dirname "$0")/.."

TARGET=thumbv7em-none-eabihf
OUT=target/embedded
mkdir -p "$OUT"

cargo build --release -q -p mgp-embedded
cargo build --release -q -p mgp-embedded --target "$TARGET"
# The M7 build: the FPU's double precision (vminnm/vmaxnm, vsqrt.f64, fused ops not used).
CARGO_TARGET_THUMBV7EM_NONE_EABIHF_RUSTFLAGS="-C target-cpu=cortex-m7" \
    cargo build --release -q -p mgp-embedded --target "$TARGET" --target-dir target/embedded-m7

target/release/mgp-embedded > "$OUT/host.out"

run_qemu() { # BOARD CPU ELF OUTFILE
    timeout 600 qemu-system-arm -M "$1" -cpu "$2" -nographic -monitor none -serial none \
        -semihosting-config enable=on,target=native -icount shift=0 -kernel "$3" > "$4" 2>&1 || {
        echo "FAIL: the firmware on $1 ($2) exited with an error:" >&2
        cat "$4" >&2
        exit 1
    }
}
run_qemu mps2-an386 cortex-m4 "target/$TARGET/release/mgp-embedded" "$OUT/m4.out"
run_qemu mps2-an500 cortex-m7 "target/embedded-m7/$TARGET/release/mgp-embedded" "$OUT/m7.out"

# Per task: its summary line and every configuration's bits.
tasks=$(grep -c '^task ' "$OUT/host.out")
same=0
for ((i = 0; i < tasks; i++)); do
    pick() { grep -E "^(task $i |q $i )" "$1"; }
    if [ -n "$(pick "$OUT/host.out")" ] && cmp -s <(pick "$OUT/host.out") <(pick "$OUT/m4.out") &&
        cmp -s <(pick "$OUT/host.out") <(pick "$OUT/m7.out"); then
        same=$((same + 1))
    else
        echo "task $i differs:" >&2
        diff <(pick "$OUT/host.out") <(pick "$OUT/m4.out") >&2 || true
        diff <(pick "$OUT/host.out") <(pick "$OUT/m7.out") >&2 || true
    fi
done

# The same paths as the `mgp` command's (its JSON path and planner_path, parsed to bits).
if command -v python3 > /dev/null; then
    rm -rf "$OUT/mgp-out"
    cargo run --release -q -p mgp-cli -- plan scenes/default.toml --json --quiet \
        --out "$OUT/mgp-out" > "$OUT/mgp.jsonl"
    python3 - "$OUT/mgp-out" "$OUT/host.out" <<'PY'
import glob, json, struct, sys
bits = lambda x: format(struct.unpack('<Q', struct.pack('<d', x))[0], '016x')
want = []
for i, f in enumerate(sorted(glob.glob(sys.argv[1] + '/*.json'))):
    r = json.load(open(f))
    for k, q in enumerate(r['planner_path']):
        want.append(f"q {i} r {k} " + " ".join(bits(v) for v in q))
    for k, q in enumerate(r['path']):
        want.append(f"q {i} s {k} " + " ".join(bits(v) for v in q))
got = [l.rstrip('\n') for l in open(sys.argv[2]) if l.startswith('q ')]
if got != want:
    sys.exit("FAIL: the host build's paths differ from `mgp plan --json`'s")
print(f"host paths = mgp plan --json paths ({len(got)} configurations)")
PY
fi

echo "$same of $tasks tasks bit-identical (host x86-64, Cortex-M4, Cortex-M7)"
echo "Cortex-M4 (mps2-an386), opt-level 3:"
grep '^#' "$OUT/m4.out" | sed 's/^# /  /'
echo "Cortex-M7 (mps2-an500), opt-level 3, target-cpu=cortex-m7:"
grep -E '^# (flash|peak stack|start-up|total|entry search::plan)' "$OUT/m7.out" | sed 's/^# /  /'
size=$(command -v arm-none-eabi-size || true)
[ -n "$size" ] && "$size" "target/$TARGET/release/mgp-embedded"
if [ "$same" != "$tasks" ] || [ "$tasks" = 0 ]; then
    echo "FAIL: $((tasks - same)) task(s) differ" >&2
    exit 1
fi

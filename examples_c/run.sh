#!/usr/bin/env bash
# Builds the C and C++ programs of examples_c/ against the release libmgp.a, runs them and
# compares their standard output with examples_c/expected/ (lines starting with "~" depend on
# the search's internals or struct sizes and are left out of the comparison), runs them again under
# AddressSanitizer + UBSan and under valgrind (zero errors, zero leaks), then installs mgp into
# a scratch prefix and builds a downstream C++ project with pkg-config and with CMake.
#
# Environment: CARGO_TARGET_DIR (default: target), MGP_SKIP_CARGO=1 (do not build the library),
# MGP_BLESS=1 (rewrite the expected files), MGP_NO_SANITIZE=1 / MGP_NO_VALGRIND=1 (skip those).
set -euo pipefail
repo="$(cd "$(dirname "$0")/.." && pwd)"
cd "$repo"
target="${CARGO_TARGET_DIR:-target}"
case "$target" in /*) ;; *) target="$repo/$target" ;; esac
if [ "${MGP_SKIP_CARGO:-0}" != 1 ]; then
  cargo build --release -p mgp-ffi
fi
lib="$target/release/libmgp.a"
out="$target/examples_c"
mkdir -p "$out"
# The Rust runtime's system libraries (rustc --print native-static-libs).
syslibs=(-lgcc_s -lutil -lrt -lpthread -lm -ldl)
cflags=(-std=c99 -Wall -Wextra -Wpedantic -Werror -g -Iinclude)
cxxflags=(-std=c++17 -Wall -Wextra -Wpedantic -Werror -g -Iinclude)
c_programs=(builtin_robot urdf_robot urdf_scene plan_builtin static_planner spot_welding trajectory test_status test_no_malloc
  test_abi test_oom test_shared)
cxx_programs=(plugin multi_goal test_abi_cpp)
# Programs that replace malloc for the whole process: built and run without ASan and valgrind
# (they bring their own allocator); run in the plain variant only.
plain_programs=(test_heapless_thread)

args_of() {
  case "$1" in
    urdf_robot) echo "robots/kuka_kr16_2/kr16_2.urdf" ;;
    test_status | spot_welding | urdf_scene | multi_goal | test_shared | trajectory) echo "$repo" ;;
    *) echo "" ;;
  esac
}

# test_no_malloc routes every allocation of libmgp.a through its own wrappers.
ldflags_of() {
  case "$1" in
    test_no_malloc) echo "-Wl,--wrap=malloc,--wrap=calloc,--wrap=realloc,--wrap=posix_memalign,--wrap=aligned_alloc,--wrap=memalign,--wrap=free" ;;
    *) echo "" ;;
  esac
}

build() { # build VARIANT EXTRA_FLAGS...
  local dir="$out/$1"; shift
  mkdir -p "$dir"
  for p in "${c_programs[@]}"; do
    # shellcheck disable=SC2046
    gcc "${cflags[@]}" "$@" "examples_c/$p.c" "$lib" "${syslibs[@]}" $(ldflags_of "$p") -o "$dir/$p"
  done
  for p in "${cxx_programs[@]}"; do
    g++ "${cxxflags[@]}" "$@" "examples_c/$p.cpp" "$lib" "${syslibs[@]}" -o "$dir/$p"
  done
}

failures=0
run_all() { # run_all BUILD LABEL [WRAPPER...]
  local dir="$out/$1" variant="$2"; shift 2
  local list="${programs:-${c_programs[*]} ${cxx_programs[*]}}"
  for p in $list; do
    local args
    args="$(args_of "$p")"
    # shellcheck disable=SC2086
    if ! "$@" "$dir/$p" $args > "$dir/$p.full" 2> "$dir/$p.err"; then
      echo "FAIL [$variant] $p exited nonzero; stdout and stderr:"
      tail -n 20 "$dir/$p.full"; tail -n 40 "$dir/$p.err"
      failures=$((failures + 1))
      continue
    fi
    grep -v '^~' "$dir/$p.full" > "$dir/$p.out" || true
    if [ "${MGP_BLESS:-0}" = 1 ] && [ "$variant" = plain ]; then
      cp "$dir/$p.out" "examples_c/expected/$p.out"
    fi
    if diff -u "examples_c/expected/$p.out" "$dir/$p.out" > "$dir/$p.diff"; then
      echo "ok   [$variant] $p"
    else
      echo "FAIL [$variant] $p: output differs from examples_c/expected/$p.out"; cat "$dir/$p.diff"
      failures=$((failures + 1))
    fi
  done
}

build plain
run_all plain plain
for p in "${plain_programs[@]}"; do
  gcc "${cflags[@]}" "examples_c/$p.c" "$lib" "${syslibs[@]}" -o "$out/plain/$p"
done
programs="${plain_programs[*]}" run_all plain plain

# The header declares exactly the functions the shared library exports.
nm -D --defined-only "$target/release/libmgp.so" | awk '{print $3}' | grep '^mgp_' | sort > "$out/exported"
grep -oE '\bmgp_[a-z0-9_]+\(' include/mgp.h | tr -d '(' | sort -u > "$out/declared"
if diff -u "$out/declared" "$out/exported"; then
  echo "ok   [symbols] $(wc -l < "$out/exported") functions declared = exported"
else
  echo "FAIL [symbols] include/mgp.h and libmgp.so differ"; failures=$((failures + 1))
fi

if [ "${MGP_NO_SANITIZE:-0}" != 1 ]; then
  build sanitize -fsanitize=address,undefined -fno-sanitize-recover=all -fno-omit-frame-pointer
  ASAN_OPTIONS=detect_leaks=1:halt_on_error=1:allocator_may_return_null=1 UBSAN_OPTIONS=print_stacktrace=1 \
    run_all sanitize sanitize
fi

# Four planner threads on one robot and one scene under ThreadSanitizer (the C side is
# instrumented; examples_c/tsan.supp names the lock-protected copies inside libmgp.a that TSan
# cannot see the lock of).
if [ "${MGP_NO_SANITIZE:-0}" != 1 ]; then
  mkdir -p "$out/tsan"
  gcc "${cflags[@]}" -fsanitize=thread examples_c/test_shared.c "$lib" "${syslibs[@]}" -o "$out/tsan/test_shared"
  TSAN_OPTIONS="halt_on_error=1 suppressions=$repo/examples_c/tsan.supp" \
    programs=test_shared run_all tsan tsan
fi

if [ "${MGP_NO_VALGRIND:-0}" != 1 ]; then
  if command -v valgrind > /dev/null; then
    run_all plain valgrind valgrind -q --error-exitcode=99 --leak-check=full \
      --show-leak-kinds=definite,indirect,possible --errors-for-leak-kinds=definite,indirect,possible
  else
    echo "FAIL valgrind not installed (set MGP_NO_VALGRIND=1 to skip)"; failures=$((failures + 1))
  fi
fi

# Packaging: install into a scratch prefix, then build a downstream project against it.
prefix="$out/prefix"
rm -rf "$prefix" "$out/consumer-cmake"
MGP_SKIP_CARGO=1 CARGO_TARGET_DIR="$target" examples_c/install.sh "$prefix" > /dev/null
export PKG_CONFIG_PATH="$prefix/lib/pkgconfig"
# shellcheck disable=SC2046
g++ -std=c++17 -Wall -Wextra -Werror examples_c/consumer/consumer.cpp \
  $(pkg-config --cflags mgp) $(pkg-config --libs mgp) -o "$out/consumer-pkgconfig"
if [ "${MGP_BLESS:-0}" = 1 ]; then
  LD_LIBRARY_PATH="$prefix/lib" "$out/consumer-pkgconfig" > examples_c/expected/consumer.out
fi
if LD_LIBRARY_PATH="$prefix/lib" "$out/consumer-pkgconfig" | diff -u examples_c/expected/consumer.out -; then
  echo "ok   [install] pkg-config --libs mgp (shared)"
else
  echo "FAIL [install] pkg-config consumer"; failures=$((failures + 1))
fi
if command -v cmake > /dev/null; then
  cmake -S examples_c/consumer -B "$out/consumer-cmake" -DCMAKE_PREFIX_PATH="$prefix" > /dev/null
  cmake --build "$out/consumer-cmake" > /dev/null
  if "$out/consumer-cmake/consumer" | diff -u examples_c/expected/consumer.out -; then
    echo "ok   [install] cmake find_package(mgp) (static)"
  else
    echo "FAIL [install] cmake consumer"; failures=$((failures + 1))
  fi
else
  echo "skip [install] cmake not installed"
fi

if [ "$failures" -ne 0 ]; then
  echo "examples_c: $failures failure(s)"
  exit 1
fi
echo "examples_c: all passed"

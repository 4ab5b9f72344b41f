#!/usr/bin/env bash
# Installs mgp into PREFIX: lib/libmgp.{a,so}, include/mgp.{h,hpp}, lib/pkgconfig/mgp.pc and
# lib/cmake/mgp/mgpConfig{,Version}.cmake. Builds the release library first unless
# MGP_SKIP_CARGO=1. The library is taken from ${CARGO_TARGET_DIR:-target}/release.
#   examples_c/install.sh /usr/local
set -euo pipefail
if [ $# -ne 1 ]; then
  echo "usage: $0 PREFIX" >&2
  exit 2
fi
repo="$(cd "$(dirname "$0")/.." && pwd)"
mkdir -p "$1"
prefix="$(cd "$1" && pwd)"
target="${CARGO_TARGET_DIR:-$repo/target}"
case "$target" in /*) ;; *) target="$repo/$target" ;; esac
if [ "${MGP_SKIP_CARGO:-0}" != 1 ]; then
  (cd "$repo" && cargo build --release -p mgp-ffi)
fi
version="$(sed -n '/^\[workspace.package\]/,/^\[/s/^version *= *"\(.*\)"/\1/p' "$repo/Cargo.toml")"
major="${version%%.*}"
minor="${version#*.}"; minor="${minor%%.*}"

install -d "$prefix/lib/pkgconfig" "$prefix/lib/cmake/mgp" "$prefix/include"
install -m 644 "$target/release/libmgp.a" "$prefix/lib/"
install -m 755 "$target/release/libmgp.so" "$prefix/lib/"
install -m 644 "$repo/include/mgp.h" "$repo/include/mgp.hpp" "$prefix/include/"
subst() {
  sed -e "s|@PREFIX@|$prefix|g" -e "s|@VERSION@|$version|g" \
      -e "s|@VERSION_MAJOR@|$major|g" -e "s|@VERSION_MINOR@|$minor|g" "$1" > "$2"
}
subst "$repo/ffi/mgp.pc.in" "$prefix/lib/pkgconfig/mgp.pc"
subst "$repo/ffi/mgpConfig.cmake.in" "$prefix/lib/cmake/mgp/mgpConfig.cmake"
subst "$repo/ffi/mgpConfigVersion.cmake.in" "$prefix/lib/cmake/mgp/mgpConfigVersion.cmake"
echo "installed mgp $version into $prefix"

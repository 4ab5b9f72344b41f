#!/usr/bin/env bash
# The browser test of `mgp view` (CI runs it from .ci/run): writes the pages of scenes/default.toml
# and SPOT WELDING (its approach task: all 16 welds), opens them in headless Chromium, takes
# screenshots at the start, middle and end of the path and checks what a person would see
# (check.py). Then the same checks on two deliberately broken copies of the default page (one
# throws, one never draws): both must fail, so the test is known to catch a blank or throwing
# page. Screenshots: target/view-screenshots/. Needs chromium and python3.
set -euo pipefail
cd "$(dirname "$0")/../../.."
out=target/view-screenshots
mkdir -p "$out"
t0=$(date +%s)
cargo build --release -p mgp-cli
mgp=target/release/mgp
$mgp view scenes/default.toml --quiet --out "$out/default.html" >/dev/null
$mgp view scenes/spot_welding.toml --task welds_approach --quiet --out "$out/spot_welding.html" >/dev/null
check=cli/tests/browser/check.py
python3 $check "$out/default.html" default --markers 0 --out "$out"
python3 $check "$out/spot_welding.html" spot_welding --markers 16 --closed --out "$out"

# Negative controls: the checks must fail on a page that throws and on one that draws nothing.
sed 's|^const D = JSON.parse|throw new Error("deliberate breakage");\nconst D = JSON.parse|' \
  "$out/default.html" > "$out/broken-throws.html"
sed 's|renderer.render(scene, camera);|/* deliberately not drawn */|g' \
  "$out/default.html" > "$out/broken-blank.html"
grep -q "deliberate breakage" "$out/broken-throws.html"
grep -q "deliberately not drawn" "$out/broken-blank.html"
python3 $check "$out/broken-throws.html" broken-throws --markers 0 --out "$out" --expect-fail
python3 $check "$out/broken-blank.html" broken-blank --markers 0 --out "$out" --expect-fail
echo "browser test of mgp view: passed in $(( $(date +%s) - t0 )) s (screenshots in $out/)"

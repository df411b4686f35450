#!/bin/sh
# `illum compare --suite`: two reference scenes in a folder of their own give
# one report each and an index page linking them, with their verdicts. With
# a Chromium, also leaves a screenshot of the index (index_screenshot.png).
# Usage: suite_index.sh ILLUM SCENE_DIR OUT_DIR [CHROMIUM]
set -eu
illum=$1 scenes=$2 out=$3 chromium=${4:-}
rm -rf "$out"
mkdir -p "$out/scenes"
cp "$scenes/raster_phong_gouraud.json" "$scenes/raytrace_mirror.json" "$scenes/thresholds.json" "$out/scenes/"
"$illum" compare --suite "$out/scenes" -o "$out/reports" -q
fail() { echo "suite_index: $1" >&2; exit 1; }
index="$out/reports/index.html"
[ -s "$index" ] || fail "no index.html"
for s in raster_phong_gouraud raytrace_mirror; do
  [ -s "$out/reports/$s/report.html" ] || fail "no report for $s"
  grep -q "href=\"$s/report.html\"" "$index" || fail "the index does not link $s"
done
[ "$(grep -c 'class="verdict pass">PASS' "$index")" -eq 2 ] || fail "the index does not show two passes"
tr -d ' \n' < "$out/reports/index.json" | grep -q '"passed":2' || fail "index.json does not count two passes"
if [ -n "$chromium" ]; then
  profile=$(mktemp -d)
  timeout 120 "$chromium" --headless --no-sandbox --disable-gpu --disable-quic --no-first-run \
    --disable-background-networking --disable-component-update --disable-sync --user-data-dir="$profile" \
    --window-size=1400,700 --screenshot="$out/index_screenshot.png" "file://$index" > "$out/chromium.log" 2>&1 || true
  rm -rf "$profile"
fi
echo "suite_index: ok ($index)"

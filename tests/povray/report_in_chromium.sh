#!/bin/sh
# Opens an `illum compare` report in headless Chromium, as a person would see
# it, and checks that both renders and the difference map loaded (the page
# records each image's decoded size in data-loaded) and that the metrics and
# timings are on the page. Leaves report_screenshot.png beside the report.
# Usage: report_in_chromium.sh ILLUM CHROMIUM SCENE.json OUT_DIR
# (the scene's folder must hold thresholds.json; the report then has a verdict)
set -eu
illum=$1 chromium=$2 scene=$3 out=$4
rm -rf "$out"
"$illum" compare "$scene" -o "$out" --thresholds "$(dirname "$scene")/thresholds.json" -q
profile=$(mktemp -d)
trap 'rm -rf "$profile"' EXIT
flags="--headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking \
--disable-component-update --disable-sync --user-data-dir=$profile"
# shellcheck disable=SC2086
timeout 120 "$chromium" $flags --virtual-time-budget=5000 --dump-dom "file://$out/report.html" > "$out/dom.html" 2> "$out/chromium.log"
# shellcheck disable=SC2086
timeout 120 "$chromium" $flags --window-size=1400,1300 --screenshot="$out/report_screenshot.png" \
  "file://$out/report.html" >> "$out/chromium.log" 2>&1

fail() { echo "report_in_chromium: $1" >&2; exit 1; }
dom="$out/dom.html"
width=$(sed -n 's/.*"resolution": \[\s*\([0-9]*\).*/\1/p' "$out/report.json" | head -n1)
[ -n "$width" ] || width=$(tr -d ' \n' < "$out/report.json" | sed -n 's/.*"resolution":\[\([0-9]*\),.*/\1/p')
for id in img-ours img-povray img-diff; do
  grep -q "id=\"$id\"[^>]*data-loaded=\"$width" "$dom" || fail "image $id did not load (decoded width should be $width)"
done
for text in "Illum" "POV-Ray 3.7" "Differ by &gt; 1/255" "Largest difference" "Timings" "Scene file parsing" \
            "POV-Ray process" "Approximations" 'class="verdict pass">PASS'; do
  grep -qF "$text" "$dom" || fail "the page does not show \"$text\""
done
# The metric values themselves, as report.json has them.
over=$(tr -d ' \n' < "$out/report.json" | sed -n 's/.*"over_1_255":\([0-9]*\),.*/\1/p' | head -n1)
grep -q "<td class=\"num\">$over (" "$dom" || fail "the count of pixels over 1/255 ($over) is not on the page"
[ -s "$out/report_screenshot.png" ] || fail "no screenshot"
size=$(wc -c < "$out/report_screenshot.png")
[ "$size" -gt 50000 ] || fail "the screenshot is nearly empty ($size bytes)"
echo "report_in_chromium: ok ($out/report_screenshot.png)"

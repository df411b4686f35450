#!/bin/sh
# A radiosity render whose solve stops at render.radiosity.max_iterations
# before its tolerance writes its image, prints the error bound it reached
# and exits with status 8; the same scene with room to converge exits 0.
# Usage: cli_not_converged_test.sh ILLUM CORNELL_BOX_JSON WORK_DIR
set -eu
illum=$1 scene=$2 work=$3
mkdir -p "$work"
sed 's/"tolerance": 0.001/"tolerance": 0.001, "max_iterations": 2/' "$scene" > "$work/stopped.json"
grep -q '"max_iterations": 2' "$work/stopped.json"
rm -f "$work/stopped.png" "$work/converged.png"
status=0
"$illum" render "$work/stopped.json" -o "$work/stopped.png" --width 32 --height 32 2> "$work/stopped.log" || status=$?
cat "$work/stopped.log"
[ "$status" -eq 8 ] || { echo "expected exit status 8, got $status"; exit 1; }
grep -q "stopped after 2 sweeps" "$work/stopped.log" || { echo "no warning naming the sweeps"; exit 1; }
grep -q "error bound reached is" "$work/stopped.log" || { echo "no error bound in the warning"; exit 1; }
[ -s "$work/stopped.png" ] || { echo "the image was not written"; exit 1; }
"$illum" render "$scene" -o "$work/converged.png" --width 32 --height 32 2> "$work/converged.log"
if grep -q "stopped after" "$work/converged.log"; then echo "a converged solve warned"; exit 1; fi
echo "ok"

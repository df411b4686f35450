#!/bin/sh
# `illum pov`: the SDL and ini it writes render in POV-Ray as they are, at
# the scene's resolution. Usage: pov_export.sh ILLUM SCENE.json OUT_DIR
set -eu
illum=$1 scene=$2 out=$3
rm -rf "$out"
mkdir -p "$out"
"$illum" pov "$scene" -o "$out/exported.pov" --width 96 --height 72 -q
fail() { echo "pov_export: $1" >&2; exit 1; }
[ -s "$out/exported.pov" ] || fail "no exported.pov"
grep -q '^Input_File_Name="exported.pov"$' "$out/exported.ini" || fail "the ini does not name exported.pov"
grep -q '^Output_File_Name="exported.png"$' "$out/exported.ini" || fail "the ini does not name exported.png"
(cd "$out" && povray exported.ini > povray.log 2>&1) || fail "POV-Ray failed: $(tail -n 5 "$out/povray.log")"
[ -s "$out/exported.png" ] || fail "POV-Ray wrote no image"
# A .pov name is required, and refused names say why.
if "$illum" pov "$scene" -o "$out/exported.txt" 2> "$out/err.txt"; then fail "accepted -o exported.txt"; fi
grep -q "must name a .pov file" "$out/err.txt" || fail "unclear message for a wrong extension"
if "$illum" pov "$scene" -o "$out/bad name;.pov" 2> "$out/err.txt"; then fail "accepted an unsafe file name"; fi
grep -q "cannot be named in a POV-Ray ini file" "$out/err.txt" || fail "unclear message for an unsafe name"
echo "pov_export: ok"

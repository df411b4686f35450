#!/usr/bin/env bash
# Whole-process benchmark (issue 17): in one go on the same machine,
#   illum --version, illum info, illum render (raster and ray trace; EXR and
#   PNG) on a 1-million-triangle sphere at 1920x1080,
# next to Mesa llvmpipe (fixed-function OSMesa through tests/opengl's
# gl_reference_render, the same triangles) and POV-Ray 3.7 (the scene
# exported by `illum pov`). Prints the median wall time (and the median
# user+sys CPU time and minor page faults) of RUNS runs of each, and the
# ratios the issue sets:
#   version <= 50 ms, info <= 0.1 s, raster <= 0.5x Mesa, ray trace <= 0.1x POV-Ray.
# The machine is shared: read the ratios, and the CPU times beside the wall times.
# Last measured (2026-12-25, 2 shared cores at load 6-7, ray trace -> PNG only,
# 2 rounds interleaved with the build before the page-fault commit):
#   before 3.11-3.20 s wall, 1.23-1.28 s CPU, 33k faults; after 2.17-2.34 s
#   wall, 0.87-0.97 s CPU, 7.7k faults; POV-Ray 17.8-18.4 s wall, 7.0 s CPU:
#   0.17x -> 0.12-0.13x (wall), 0.18x -> 0.13x (CPU). Not yet <= 0.1x.
# Usage: tests/bench/whole_process_bench.sh BUILD_DIR [RUNS] [TRIANGLES]
set -euo pipefail
build=${1:?usage: whole_process_bench.sh BUILD_DIR [RUNS] [TRIANGLES]}
runs=${2:-3}
triangles=${3:-1000000}
here=$(cd "$(dirname "$0")" && pwd)
illum="$build/plugin/illum"
gl="$build/tests/opengl/gl_reference_render"
for tool in "$illum" "$gl"; do
  [ -x "$tool" ] || { echo "whole_process_bench: $tool is not built" >&2; exit 2; }
done
command -v povray > /dev/null || { echo "whole_process_bench: povray (POV-Ray 3.7) is not on PATH" >&2; exit 2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
/usr/bin/python3 "$here/make_sphere_scene.py" "$work/sphere.json" "$triangles" > /dev/null
"$illum" pov "$work/sphere.json" -o "$work/sphere.pov" --method raytrace > /dev/null 2>&1

median() { sort -g | awk '{a[NR]=$1} END {print (NR%2) ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2}'; }
# Prints "<median wall s> <median cpu s> <median minor faults>" over RUNS
# runs of the command (faults: on this kind of VM each one costs several
# microseconds, so they are a cost of their own).
# /usr/bin/time writes to stderr after the command's own stderr: run each
# command with its output discarded inside, keep only time's line.
time_runs() {
  local walls="" cpus="" faults=""
  for _ in $(seq "$runs"); do
    local line
    line=$(/usr/bin/time -f '%e %U %S %R' sh -c '"$@" > /dev/null 2>&1' sh "$@" 2>&1 | tail -1)
    walls+="$(echo "$line" | awk '{print $1}')"$'\n'
    cpus+="$(echo "$line" | awk '{print $2 + $3}')"$'\n'
    faults+="$(echo "$line" | awk '{print $4}')"$'\n'
  done
  echo "$(printf '%s' "$walls" | median) $(printf '%s' "$cpus" | median) $(printf '%s' "$faults" | median)"
}
row() { printf '%-44s wall %7.3f s   cpu %7.3f s   faults %7.0f\n' "$1" $2; }
wall() { echo "$1" | awk '{print $1}'; }

version=$(time_runs "$illum" --version)
info=$(time_runs "$illum" info "$work/sphere.json")
raster_exr=$(time_runs "$illum" render "$work/sphere.json" -o "$work/r.exr" --method raster --quiet)
raster_png=$(time_runs "$illum" render "$work/sphere.json" -o "$work/r.png" --method raster --quiet)
mesa=$(time_runs env LIBGL_ALWAYS_SOFTWARE=1 "$gl" "$work/sphere.json" "$work/gl.png")
trace_exr=$(time_runs "$illum" render "$work/sphere.json" -o "$work/t.exr" --method raytrace --quiet)
trace_png=$(time_runs "$illum" render "$work/sphere.json" -o "$work/t.png" --method raytrace --quiet)
pov=$(cd "$work" && time_runs povray sphere.ini -D +O"$work/pov.png")

echo "whole process, $triangles triangles, 1920x1080, median of $runs runs ($(nproc) cores, load $(cut -d' ' -f1 /proc/loadavg))"
row "illum --version" "$version"
row "illum info" "$info"
row "illum render raster -> EXR" "$raster_exr"
row "illum render raster -> PNG" "$raster_png"
row "Mesa llvmpipe (OSMesa fixed-function) -> PNG" "$mesa"
row "illum render raytrace -> EXR" "$trace_exr"
row "illum render raytrace -> PNG" "$trace_png"
row "POV-Ray 3.7 -> PNG" "$pov"
ratio() { awk -v a="$(wall "$1")" -v b="$(wall "$2")" 'BEGIN {printf "%.2f", a / b}'; }
check() { awk -v v="$1" -v t="$2" 'BEGIN {print (v <= t) ? "met" : "NOT met"}'; }
echo "targets:"
cpu() { echo "$1" | awk '{print $2}'; }
# On a loaded machine the wall time of a short process is mostly waiting
# for a core: the CPU time beside it is the figure to hold against the target.
printf '  version %.0f ms (<= 50 ms): %s (cpu %.0f ms)\n' "$(awk -v v="$(wall "$version")" 'BEGIN {print v * 1000}')" \
  "$(check "$(wall "$version")" 0.05)" "$(awk -v v="$(cpu "$version")" 'BEGIN {print v * 1000}')"
printf '  info %.3f s (<= 0.1 s): %s (cpu %.3f s)\n' "$(wall "$info")" "$(check "$(wall "$info")" 0.1)" "$(cpu "$info")"
printf '  raster PNG / Mesa %s (<= 0.5): %s; EXR / Mesa %s\n' "$(ratio "$raster_png" "$mesa")" \
  "$(check "$(ratio "$raster_png" "$mesa")" 0.5)" "$(ratio "$raster_exr" "$mesa")"
printf '  ray trace PNG / POV-Ray %s (<= 0.1): %s; EXR / POV-Ray %s\n' "$(ratio "$trace_png" "$pov")" \
  "$(check "$(ratio "$trace_png" "$pov")" 0.1)" "$(ratio "$trace_exr" "$pov")"

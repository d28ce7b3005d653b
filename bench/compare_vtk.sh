#!/bin/sh
# The race: fluoray against VTK 9.1's fastest CPU paths on the same generated volume
# (512x512x128 u16, bench/bench_volume.h), camera (azimuth 30, elevation 20, zoom 1.4;
# perspective 30 degree view angle), image (1024x1024), sample distance (1 voxel) and
# transfer function (transparent below the background level; MIP opacity 1).
#
#   bench/compare_vtk.sh [build-dir] [work-dir]
#
# Installs python3-vtk9 and xvfb if missing (bench only, not part of scripts/setup.sh),
# generates the volume once, then per mode and projection runs one process per engine,
# alternating: fluoray, vtkFixedPointVolumeRayCastMapper (2 threads) and
# vtkGPUVolumeRayCastMapper on Mesa's llvmpipe (under xvfb-run). Each process renders a
# warm-up and 5 timed frames and reports the median. Prints the table and leaves the
# images (fluoray_*.png, vtk_*.png) in the work directory.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../build-fast}
work=${2:-/tmp/fluoray-race}
frames=${FRAMES:-5}
rounds=${ROUNDS:-1}

if ! /usr/bin/python3 -c "import vtk" 2>/dev/null || ! command -v xvfb-run >/dev/null; then
    apt-get install -y python3-vtk9 xvfb xauth
fi
[ -x "$build/raymarch_bench" ] || cmake --build "$build" -j2 --target raymarch_bench
mkdir -p "$work"
[ -f "$work/volume.raw" ] || "$build/raymarch_bench" --race-write "$work"

results="$work/results.txt"
: > "$results"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2), load $(cut -d' ' -f1-3 /proc/loadavg)" | tee -a "$results"
for round in $(seq "$rounds"); do
    for mode in dvr mip; do
        for proj in ortho persp; do
            # Alternate the order between configurations so no engine always goes first.
            for engine in fluoray fixedpoint gpu; do
                case $engine in
                fluoray) "$build/raymarch_bench" --race-render "$work" $mode $proj "$frames" ;;
                *) xvfb-run -a -s "-screen 0 1280x1280x24" /usr/bin/python3 "$here/vtk_render.py" \
                       "$work" $engine $mode $proj "$frames" 2>/dev/null ;;
                esac | tee -a "$results"
            done
        done
    done
done

# The table: per mode and projection, the best median over rounds for each engine, the
# effective samples per second (the samples a marcher without skipping takes, the same
# count for every engine) and the ratio to the best VTK row.
/usr/bin/python3 - "$results" <<'PY'
import sys
rows, samples = {}, {}
for line in open(sys.argv[1]):
    if not line.startswith("engine="):
        continue
    kv = dict(f.split("=", 1) for f in line.split())
    key = (kv["mode"], kv["proj"])
    ms = float(kv["ms"])
    rows.setdefault(key, {})
    rows[key][kv["engine"]] = min(ms, rows[key].get(kv["engine"], ms))
    if "samples" in kv:
        samples[key] = float(kv["samples"])
print("| mode | projection | engine | ms/frame | effective samples/s | speed vs best VTK |")
print("|---|---|---|---:|---:|---:|")
for key in sorted(rows):
    vtk = [v for e, v in rows[key].items() if e.startswith("vtk")]
    best = min(vtk) if vtk else float("nan")
    for engine, ms in sorted(rows[key].items(), key=lambda x: x[1]):
        sps = samples.get(key, 0.0) / (ms * 1e-3)
        print("| %s | %s | %s | %.1f | %.3g | %.2fx |" % (key[0], key[1], engine, ms, sps, best / ms))
PY

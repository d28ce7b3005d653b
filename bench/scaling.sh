#!/bin/bash
# Scaling of the fast marcher (packet engine) with image size, volume size and threads,
# next to the machine's measured limits (memory bandwidth, the plain sampling kernel).
# Usage: bench/scaling.sh BUILD_DIR [OUT_DIR]; prints markdown tables, keeps the JSON.
set -eu
build=${1:?build directory with raymarch_bench}
out=${2:-/tmp/fluoray-scaling}
mkdir -p "$out"
run() {  # size image filter name
    FLUORAY_BENCH_SIZE=$1 FLUORAY_BENCH_IMAGE=$2 "$build/raymarch_bench" \
        --benchmark_filter="$3" --benchmark_format=json --benchmark_out="$out/$4.json" \
        --benchmark_out_format=json > /dev/null
}
echo "machine: $(nproc) cores,$(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2), load $(cut -d' ' -f1-3 /proc/loadavg)"
run 512x512x128 1024 'Machine/' machine
for image in 256 512 1024 2048; do
    run 512x512x128 $image 'Render/fast-simd-[A-Z0-9]*/(dvr|mip)/ortho/' image$image
done
for size in 128x128x128 256x256x256 1024x1024x256; do
    run $size 1024 'Render/fast-simd-[A-Z0-9]*/(dvr|mip)/ortho/' volume$size
done
/usr/bin/python3 - "$out" <<'PY'
import json, glob, os, re, sys
rows = []
for f in sorted(glob.glob(os.path.join(sys.argv[1], "*.json"))):
    for b in json.load(open(f))["benchmarks"]:
        rows.append(b)
def ms(b):
    return b["real_time"] if b.get("time_unit") == "ms" else b["real_time"] / 1e6
print("\n| row | ms per frame | samples/s | peak RSS MB | GB/s |")
print("|---|---:|---:|---:|---:|")
for b in rows:
    name = b["name"].replace("/real_time", "").replace("/min_time:0.500", "")
    sps = b.get("samples_per_s")
    print("| %s | %.1f | %s | %s | %s |" % (name, ms(b),
          "%.3g" % sps if sps else "", "%.0f" % b["peak_rss_MB"] if "peak_rss_MB" in b else "",
          "%.1f" % b["GB_per_s"] if "GB_per_s" in b else ""))
PY

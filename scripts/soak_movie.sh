#!/usr/bin/env bash
# Soak test of `fluoray movie`: a generated 4D series rendered as a long movie with a
# small frame cache must stay within its memory budget, and its peak resident memory must
# not grow with the length of the movie.
#   scripts/soak_movie.sh [fluoray binary=build/fluoray] [time points=120] [cache MiB=8]
# The series: TIME_POINTS uncompressed 2-channel u16 ImageJ TIFFs of 128x128x32 (2 MiB each,
# a sphere on a textured background at 8 positions, cycled), written once to
# $TMPDIR/fluoray-soak. The movie turns once while it steps through the time points, one
# 128x128 PNG per time point (each read once: with a cache far smaller than the series it
# evicts all along), first as a short movie of 8 time points, then as the long one; both
# under /usr/bin/time.
# Passes when the long movie's cache peak is within --cache-mb and its peak RSS is within
# that of the short movie plus 16 MiB (what does not depend on the length must not grow).
set -euo pipefail
cd "$(dirname "$0")/.."
BIN="${1:-build/fluoray}"
T="${2:-120}"
CACHE_MB="${3:-8}"
DIR="${TMPDIR:-/tmp}/fluoray-soak"
mkdir -p "$DIR/frames"

python3 - "$DIR" "$T" <<'EOF'
import math, os, struct, sys
d, T = sys.argv[1], int(sys.argv[2])
W, H, Z, C = 128, 128, 32, 2
def tiff(path, t):
    if os.path.exists(path):
        return
    desc = ("ImageJ=1.54f\nimages=%d\nchannels=%d\nslices=%d\nhyperstack=true\n" % (Z * C, C, Z)).encode() + b"\0"
    plane = W * H * 2
    n = Z * C
    out = bytearray(b"II*\0" + struct.pack("<I", 0))
    cx, cy, cz = 64 + 40 * math.cos(t * 0.785), 64 + 40 * math.sin(t * 0.785), 16
    offsets = []
    for z in range(Z):
        for c in range(C):
            offsets.append(len(out))
            r2 = (20 + 6 * c) ** 2
            row = bytearray()
            for y in range(H):
                for x in range(W):
                    dd = (x - cx) ** 2 + (y - cy) ** 2 + 9 * (z - cz) ** 2
                    row += struct.pack("<H", 4000 if dd < r2 else 100 + (x ^ y) % 50)
            out += row
    desc_at = len(out)
    out += desc
    if len(out) % 2:
        out += b"\0"
    prev = 4
    for k in range(n):
        ifd = len(out)
        out[prev:prev + 4] = struct.pack("<I", ifd)
        entries = [(256, 4, 1, W), (257, 4, 1, H), (258, 3, 1, 16), (259, 3, 1, 1), (262, 3, 1, 1)]
        if k == 0:
            entries.append((270, 2, len(desc), desc_at))
        entries += [(273, 4, 1, offsets[k]), (277, 3, 1, 1), (278, 4, 1, H), (279, 4, 1, plane)]
        out += struct.pack("<H", len(entries))
        for tag, typ, count, value in entries:
            out += struct.pack("<HHII", tag, typ, count, value)
        prev = len(out)
        out += struct.pack("<I", 0)
    with open(path + ".part", "wb") as f:
        f.write(out)
    os.rename(path + ".part", path)
import shutil
for t in range(T):
    path = os.path.join(d, "soak_T%03d.tif" % t)
    if t < 8:
        tiff(path, t)
    elif not os.path.exists(path):
        shutil.copyfile(os.path.join(d, "soak_T%03d.tif" % (t % 8)), path)
EOF

run() {  # $1 = label, $2 = last time point
  local last="$2" log="$DIR/$1.log"
  rm -f "$DIR"/frames/*.png
  /usr/bin/time -f "maxrss_kb %M wall_s %e" -o "$DIR/$1.time" \
    "$BIN" movie "$DIR/soak_T000.tif" -o "$DIR/frames/f_%05d.png" --size 128x128 \
      --time "0:$last" --rotate y:360 --cache-mb "$CACHE_MB" \
      > "$log" 2>&1
  local rss wall peak
  rss=$(awk '{print $2}' "$DIR/$1.time"); wall=$(awk '{print $4}' "$DIR/$1.time")
  peak=$(grep -o 'peak [0-9.]* of [0-9.]* MiB' "$log" | awk '{print $2}')
  echo "soak: $1: $((last + 1)) frames and time points, peak RSS $((rss / 1024)) MiB," \
       "cache peak ${peak} of ${CACHE_MB} MiB, ${wall} s" >&2
  echo "$rss $peak"
}

read -r short_rss _ < <(run short 7)
read -r long_rss long_peak < <(run long $((T - 1)))
status=0
if awk -v p="$long_peak" -v b="$CACHE_MB" 'BEGIN { exit !(p > b) }'; then
  echo "soak: FAIL: the cache peaked at $long_peak MiB, over its $CACHE_MB MiB budget"; status=1
fi
if [ "$long_rss" -gt $((short_rss + 16 * 1024)) ]; then
  echo "soak: FAIL: peak RSS grew from $((short_rss / 1024)) to $((long_rss / 1024)) MiB with the movie's length"
  status=1
fi
[ $status -eq 0 ] && echo "soak: pass"
exit $status

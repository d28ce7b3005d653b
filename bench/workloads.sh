#!/bin/sh
# The workload suite: the user's path (whole `fluoray render` processes, `fluoray movie`
# frames) on volumes and transfer functions nobody tuned for, each row against VTK 9.1's
# best CPU path (the fixed-point ray caster on 2 threads or the GPU ray caster on Mesa's
# llvmpipe, whichever is faster) on the same volume, camera, sample distance and transfer
# function, in the same run.
#
#   bench/workloads.sh [build-dir] [work-dir]      SUITE=quick (default) or full, REPEATS=3
#
# Volumes (bench/suite_volumes.py; generated once into the work directory):
#   phantom  the race's 512x512x128 u16 phantom (raymarch_bench --race-write)
#   noisy    512x512x128: camera offset + Gaussian noise, blobs and filaments
#   real     ../shared/data/neubias_xyzc_16bit__dna_conf_wf.tif (133x130x45, 2 channels)
#            scaled to 532x520x135; real2 is both channels (two channels in depth mode)
#   big      (full only) the phantom mirrored to 1024x1024x2100 (4.4 GB, past the 32-bit
#            offsets: the packets' 64-bit addressing), big2048 its first 2048 slices (4 GiB,
#            the largest the 32-bit offsets take) and big1000 its first 1000 (2.10 GB): the
#            time per voxel either side of 2 and of 4 GiB
# Transfer functions (the CLI's --low --alpha --gamma3d --offset --sample-rate; colour
# 0.3,1,0.4): race 0.07 0.7 0.7 1 1, defaults (FluoRender's) 0 0.7 0.7 1 2, sparse
# 0.3 0.7 1 1 1, dense 0 0.1 1 1 1; MIP modes at alpha 1.
# Modes: dvr, mip, cmip (colour-mapped MIP), sdvr (shaded DVR), depth2 (two channels in
# depth mode); projections ortho and persp (30 degrees); camera azimuth 30, elevation 20,
# zoom 1.4.
#
# Per row: `process` is the wall time of a whole `fluoray render ... -o out.exr --threads 2`
# (best of REPEATS), `process CPU` its user + system time (best of REPEATS; steadier than
# wall time on a shared machine), `own` what that process reports for its RenderScene
# (reading the file included), `read` the file read from the page cache (dd, best of REPEATS), `vtk` the best
# VTK engine's median frame (3 timed frames after a warm-up, in a process of its own), and
# the ratios vtk/process and process/(own march + read). Rows without a VTK path say why.
# Then: threads 1 vs 2 of the race frame (`own` and process, the serial and parallel parts
# and the Amdahl prediction for 64 cores) and `fluoray movie` at 1024² PNG against its
# render-only frame rate. Prints the tables and keeps everything in the work directory.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
build=${1:-$here/../build-fast}
work=${2:-/tmp/fluoray-workloads}
suite=${SUITE:-quick}
repeats=${REPEATS:-3}
F=$build/fluoray
RB=$build/raymarch_bench
PY=/usr/bin/python3
data=${FLUORAY_DATA:-$here/../../shared/data}

if ! $PY -c "import vtk" 2>/dev/null || ! command -v xvfb-run >/dev/null; then
    apt-get install -y python3-vtk9 xvfb xauth
fi
[ -x "$F" ] && [ -x "$RB" ] || cmake --build "$build" -j2 --target fluoray raymarch_bench
mkdir -p "$work"
log="$work/rows.txt"
: > "$log"
echo "machine: $(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | cut -d: -f2), load $(cut -d' ' -f1-3 /proc/loadavg), suite $suite, $(date -u '+%Y-%m-%d %H:%M UTC')" | tee -a "$log"

# 1. Volumes.
if [ ! -f "$work/phantom/volume.nhdr" ]; then
    mkdir -p "$work/phantom"
    "$RB" --race-write "$work/phantom" >/dev/null
    $PY "$here/suite_volumes.py" header "$work/phantom" 512x512x128 "$work/phantom/volume.raw"
fi
[ -f "$work/noisy/volume.nhdr" ] || $PY "$here/suite_volumes.py" noisy "$work/noisy" 512x512x128
src="$data/neubias_xyzc_16bit__dna_conf_wf.tif"
if [ -f "$src" ] && [ ! -f "$work/real2/volume.nhdr" ]; then
    $PY "$here/suite_volumes.py" real "$work/real" "$src" 532x520x135 0
    $PY "$here/suite_volumes.py" real "$work/real_c1" "$src" 532x520x135 1
    mkdir -p "$work/real2"
    cat "$work/real/volume.raw" "$work/real_c1/volume.raw" > "$work/real2/volume.raw"
    printf 'NRRD0004\ntype: unsigned short\ndimension: 4\nsizes: 532 520 135 2\nkinds: domain domain domain list\nspacings: 1 1 1 nan\nendian: little\nencoding: raw\ndata file: volume.raw\n' > "$work/real2/volume.nhdr"
fi
if [ "$suite" = full ] && [ ! -f "$work/big1000/volume.nhdr" ]; then
    $PY "$here/suite_volumes.py" tile "$work/big" "$work/phantom/volume.raw" 512x512x128 1024x1024x2100
    $PY "$here/suite_volumes.py" header "$work/big2048" 1024x1024x2048 "$work/big/volume.raw"
    $PY "$here/suite_volumes.py" header "$work/big1000" 1024x1024x1000 "$work/big/volume.raw"
fi
size_of() { sed -n 's/^sizes: \([0-9]*\) \([0-9]*\) \([0-9]*\).*/\1x\2x\3/p' "$work/$1/volume.nhdr"; }

tf_values() {  # low alpha gamma offset rate
    case $1 in
    race) echo 0.07 0.7 0.7 1 1 ;;
    defaults) echo 0 0.7 0.7 1 2 ;;
    sparse) echo 0.3 0.7 1 1 1 ;;
    dense) echo 0 0.1 1 1 1 ;;
    esac
}

best() {  # the smallest of the numbers on stdin
    sort -g | head -1
}

# 2. One row: VOLUME TF MODE PROJ IMAGE.
row() {
    vol=$1 tf=$2 mode=$3 proj=$4 image=$5
    set -- $(tf_values "$tf")
    low=$1 alpha=$2 gamma=$3 offset=$4 rate=$5
    case $mode in mip | cmip) alpha=1 ;; esac
    flags="--azimuth 30 --elevation 20 --zoom 1.4 --size ${image}x$image --low $low --alpha $alpha --gamma3d $gamma --offset $offset --sample-rate $rate --color 0.3,1,0.4 --threads 2"
    case $mode in
    sdvr) flags="$flags --mode dvr --shading" ;;
    depth2) flags="$flags --mode dvr --channel-mode depth" ;;
    cmip) flags="$flags --mode cmip" ;;
    *) flags="$flags --mode $mode" ;;
    esac
    [ "$proj" = persp ] && flags="$flags --perspective 30"
    file="$work/$vol/volume.nhdr"
    proc="" own="" rd="" cpu=""
    for i in $(seq "$repeats"); do
        start=$(date +%s.%N)
        out=$(/usr/bin/time -f "%U %S" -o "$work/time.txt" "$F" render "$file" -o "$work/out.exr" $flags)
        end=$(date +%s.%N)
        proc="$proc $(echo "($end - $start) * 1000" | bc -l)"
        cpu="$cpu $(awk '{print ($1 + $2) * 1000}' "$work/time.txt")"
        own="$own $(echo "$out" | sed -n 's/.*, \([0-9]*\) ms on.*/\1/p')"
        start=$(date +%s.%N)
        dd if="$work/$vol/volume.raw" of=/dev/null bs=4M 2>/dev/null
        end=$(date +%s.%N)
        rd="$rd $(echo "($end - $start) * 1000" | bc -l)"
    done
    proc=$(echo $proc | tr ' ' '\n' | best)
    own=$(echo $own | tr ' ' '\n' | best)
    rd=$(echo $rd | tr ' ' '\n' | best)
    cpu=$(echo $cpu | tr ' ' '\n' | best)
    # The march alone, in-process (raymarch_bench --race-render: volume in memory, grid
    # built once, median of 3 frames after a warm-up).
    march=none
    case $vol/$mode in
    big*/* | */depth2) ;;
    *)
        sz=$(size_of "$vol")
        FLUORAY_SUITE_LOW=$low FLUORAY_SUITE_ALPHA=$alpha FLUORAY_SUITE_GAMMA=$gamma \
            FLUORAY_SUITE_OFFSET=$offset FLUORAY_SUITE_RATE=$rate \
            "$RB" --race-scene "$work/$vol" "$sz" >/dev/null
        mv "$work/$vol/scene.txt" "$work/$vol/scene_$tf.txt"
        m=$mode shading=0
        [ "$mode" = sdvr ] && m=dvr shading=1
        march=$(FLUORAY_SCENE="$work/$vol/scene_$tf.txt" FLUORAY_RACE_IMAGE=$image \
            FLUORAY_RACE_SHADING=$shading FLUORAY_SUITE_LOW=$low FLUORAY_SUITE_ALPHA=$alpha \
            FLUORAY_SUITE_GAMMA=$gamma FLUORAY_SUITE_OFFSET=$offset FLUORAY_SUITE_RATE=$rate \
            "$RB" --race-render "$work/$vol" $m $proj 3 | sed -n 's/.* ms=\([0-9.]*\) .*/\1/p')
        ;;
    esac
    vtk="" why=""
    case $vol/$mode in
    big*) why="no VTK row: its ray casters take several times the 2-4 GB volume in memory" ;;
    */depth2) why="no VTK row: vtk_render.py has no two-volume path" ;;
    *)
        for engine in fixedpoint gpu; do
            ms=$(FLUORAY_SCENE="$work/$vol/scene_$tf.txt" FLUORAY_IMAGE=$image \
                xvfb-run -a -s "-screen 0 1280x1280x24" $PY "$here/vtk_render.py" \
                "$work/$vol" $engine $mode $proj 3 2>/dev/null | sed -n 's/.* ms=\([0-9.]*\) .*/\1/p')
            [ -n "$ms" ] && vtk="$vtk $ms"
            echo "vtk $vol $tf $mode $proj $image $engine $ms" >> "$log"
        done
        vtk=$(echo $vtk | tr ' ' '\n' | best)
        ;;
    esac
    echo "row vol=$vol tf=$tf mode=$mode proj=$proj image=$image process=$proc cpu=$cpu own=$own march=$march read=$rd vtk=${vtk:-none} why=${why:-}" | tee -a "$log"
}

row phantom race dvr ortho 1024
row phantom race mip ortho 1024
row noisy defaults dvr ortho 1024
row noisy defaults mip ortho 1024
row real sparse dvr ortho 512
row phantom race cmip ortho 1024
row phantom race sdvr ortho 1024
if [ "$suite" = full ]; then
    for vol in phantom noisy real; do
        for tf in defaults sparse dense; do
            for mode in dvr mip; do row $vol $tf $mode ortho 1024; done
        done
    done
    for mode in dvr mip cmip sdvr; do row phantom race $mode persp 1024; done
    for mode in dvr mip; do row phantom race $mode ortho 512; done
    row noisy dense sdvr persp 512
    row real defaults cmip persp 1024
    row real2 defaults depth2 ortho 1024
    row real2 defaults depth2 persp 512
    for vol in big big2048 big1000; do
        for mode in dvr mip; do row $vol defaults $mode ortho 512; done
    done
fi

# 3. Threads: the race frame's own time and process at 1 and 2 threads.
flags="--mode dvr --azimuth 30 --elevation 20 --zoom 1.4 --size 1024x1024 --sample-rate 1 --low 0.07 --color 0.3,1,0.4"
for t in 1 2; do
    own="" proc="" cpu=""
    for i in $(seq "$repeats"); do
        start=$(date +%s.%N)
        out=$(/usr/bin/time -f "%U %S" -o "$work/time.txt" "$F" render "$work/phantom/volume.nhdr" -o "$work/out.exr" $flags --threads $t)
        end=$(date +%s.%N)
        proc="$proc $(echo "($end - $start) * 1000" | bc -l)"
        cpu="$cpu $(awk '{print ($1 + $2) * 1000}' "$work/time.txt")"
        own="$own $(echo "$out" | sed -n 's/.*, \([0-9]*\) ms on.*/\1/p')"
    done
    echo "threads t=$t own=$(echo $own | tr ' ' '\n' | best) process=$(echo $proc | tr ' ' '\n' | best) cpu=$(echo $cpu | tr ' ' '\n' | best)" | tee -a "$log"
done

# 4. The movie: 12 frames of the race at 1024², PNG; the render-only rate is the frames
# over the movie's rendering time (its summary's share).
rm -rf "$work/movie"
mkdir -p "$work/movie"
"$F" movie "$work/phantom/volume.nhdr" -o "$work/movie/f_%03d.png" --rotate y:360 --frames 12 \
    $flags --threads 2 > "$work/movie.txt" 2>&1
fps=$(sed -n 's/.*(\([0-9.]*\) frames\/s).*/\1/p' "$work/movie.txt")
share=$(sed -n 's/.*rendering \([0-9]*\)%.*/\1/p' "$work/movie.txt")
echo "movie fps=$fps rendering_share=$share" | tee -a "$log"

# 5. The tables.
$PY - "$log" <<'PY'
import sys
rows, threads, movie = [], {}, None
for line in open(sys.argv[1]):
    kind, *rest = line.split(" ", 1)
    if kind not in ("row", "threads", "movie"):
        continue
    text = rest[0].strip()
    why = ""
    if " why=" in text:
        text, why = text.split(" why=", 1)
    kv = dict(f.split("=", 1) for f in text.split())
    if kind == "row":
        kv["why"] = why
        rows.append(kv)
    elif kind == "threads":
        threads[int(kv["t"])] = kv
    else:
        movie = kv
print("| volume | tf | mode | proj | image | process ms | process CPU ms | own ms | march ms | "
      "read ms | process / (march + read) | best VTK ms | VTK / march | VTK / process |")
print("|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|")
for r in rows:
    p, o, rd = float(r["process"]), float(r["own"]), float(r["read"])
    m = float(r["march"]) if r["march"] not in ("none", "") else None
    vtk = float(r["vtk"]) if r["vtk"] != "none" else None
    print("| %s | %s | %s | %s | %s | %.0f | %s | %.0f | %s | %.0f | %s | %s | %s | %s |" % (
        r["vol"], r["tf"], r["mode"], r["proj"], r["image"], p, r.get("cpu", "-"), o,
        "%.0f" % m if m else "-", rd, "%.2f" % (p / (m + rd)) if m else "-",
        "%.0f" % vtk if vtk else "-", "%.2fx" % (vtk / m) if vtk and m else "-",
        "%.2fx" % (vtk / p) if vtk else r["why"]))
if 1 in threads and 2 in threads:
    for key in ("own", "process"):
        t1, t2 = float(threads[1][key]), float(threads[2][key])
        par = 2.0 * (t1 - t2)
        ser = t1 - par
        print("%s: 1 thread %.0f ms, 2 threads %.0f ms, speed-up %.2f; serial %.0f ms (%.0f%% of "
              "the 2-thread frame), parallel %.0f ms; Amdahl at 64 cores: %.0f ms"
              % (key, t1, t2, t1 / t2, ser, 100.0 * ser / t2, par, ser + par / 64.0))
    print("process CPU: 1 thread %s ms, 2 threads %s ms" % (threads[1].get("cpu", "-"),
                                                         threads[2].get("cpu", "-")))
if movie and movie.get("fps") and movie.get("rendering_share"):
    fps, share = float(movie["fps"]), float(movie["rendering_share"]) / 100.0
    print("movie: %.2f frames/s; render-only %.2f frames/s; ratio %.2f" % (fps, fps / share, share))
PY

#!/usr/bin/env bash
# Fuzzes the readers and parsers (and serve_request_fuzz, fluoray serve's request
# handling) with libFuzzer, one target at a time, at low priority (FUZZ_NICE, 10 by default).
#   scripts/fuzz.sh [seconds-per-target=300] [target ...]   fuzz (all targets by default)
#   scripts/fuzz.sh minimize [target ...]                   refresh the kept corpus
# `scripts/setup.sh fuzz ...` installs clang and libFuzzer first and runs this.
#
# Builds build-fuzz/ with clang and -fsanitize=fuzzer,address,undefined (the targets link
# only fluoray_core and fluoray_io; serve_request_fuzz the service and the renderer),
# Highway for its baseline target only. Each target starts from tests/fuzz/corpus/<target>/
# (the kept corpus, the valid tiny files of tests/cli/make_broken_corpus.py and every
# past finding) and the real files of its format in ../shared/data, whole: no -max_len,
# so libFuzzer takes the largest seed as its limit and a CZI's or ND2's directory at the
# end of the file stays in. Its growing corpus is build-fuzz/corpus/<target>/; findings
# (crash-*, timeout-* beyond FUZZ_TIMEOUT=30 s, oom-* beyond 1 GiB, leak-*) go to
# build-fuzz/findings/<target>/, each worth a
# copy in tests/fuzz/corpus/<target>/regress_<what> once fixed. Each run appends a line
# to build-fuzz/fuzz-log.tsv: date, target, CPU-seconds, executions, coverage, features,
# corpus size, exit status (the figures docs/fuzzing.md records).
#
# `minimize` merges build-fuzz/corpus/<target>/ into the smallest set of files of at most
# 16 KiB covering what it covers (libFuzzer -merge=1) and replaces the kept corpus with it,
# keeping regress_* and valid* files.
set -euo pipefail
cd "$(dirname "$0")/.."

ALL=()
for f in tests/fuzz/*_fuzz.cpp; do ALL+=("$(basename "$f" .cpp)"); done
MODE=fuzz
if [ "${1:-}" = minimize ]; then MODE=minimize; shift; fi
SECONDS_PER_TARGET=300
if [ "$MODE" = fuzz ] && [ $# -gt 0 ] && [[ "$1" =~ ^[0-9]+$ ]]; then SECONDS_PER_TARGET="$1"; shift; fi
TARGETS=("$@")
[ ${#TARGETS[@]} -eq 0 ] && TARGETS=("${ALL[@]}")

# Seconds of wall time one input may take. Generous: at low priority on a busy machine a
# fuzzer gets a small share of a core, and libFuzzer's clock is the wall clock.
TIMEOUT="${FUZZ_TIMEOUT:-30}"
# The fuzzers' and the build's niceness (FUZZ_NICE): low enough that builds beside them
# keep their share of the machine.
NICE="${FUZZ_NICE:-10}"

SAN="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
# Highway for the baseline target only: the fuzzers test parsing and request handling,
# and one raymarch file compiled for every x86 target under ASan and coverage takes tens
# of CPU-minutes (serve_request_fuzz links the renderer). The ASan/UBSan test suite
# checks the dispatched SIMD targets.
SAN="$SAN -DHWY_COMPILE_ONLY_STATIC=1"
# FUZZ_NO_BUILD=1: run the fuzzers already in build-fuzz/ (while another build of that
# folder is running, a second configure would disturb it).
if [ "${FUZZ_NO_BUILD:-0}" != 1 ]; then
  cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
        -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_CXX_FLAGS="$SAN" -DCMAKE_C_FLAGS="$SAN" \
        -DFLUORAY_BUILD_FUZZ=ON -DFLUORAY_BUILD_TESTS=OFF -DFLUORAY_BUILD_BENCH=OFF \
        -DFLUORAY_BUILD_PYTHON=OFF >/dev/null
  nice -n "$NICE" cmake --build build-fuzz -j "$(nproc 2>/dev/null || echo 2)" --target "${TARGETS[@]}"
fi

DATA="${FLUORAY_DATA_DIR:-$(pwd)/../shared/data}"
REF="${FLUORAY_REFERENCE_DIR:-$(pwd)/../shared/reference}"
shared_seeds() {  # the real files of a target's format, whole
  case "$1" in
    tiff_fuzz) ls "$DATA"/*.tif "$DATA"/bdp2_microglia_series/*.tif "$DATA"/scifio_leica_stack/*.tif ;;
    czi_fuzz) ls "$DATA"/*.czi tests/io/corpus/czi_* ;;
    nd2_fuzz) ls "$DATA"/*.nd2 tests/io/corpus/nd2_* ;;
    oib_fuzz) ls "$DATA"/*.oib tests/io/corpus/oib_* ;;
    ome_tiff_fuzz) ls "$DATA"/*.ome.tif* tests/io/corpus/ome_* ;;
    nrrd_fuzz) ls tests/io/corpus/nrrd_* ;;
    lsm_fuzz) ls tests/io/corpus/lsm_* ;;
    mrc_fuzz) ls "$DATA"/*.map tests/io/corpus/mrc_* ;;
    pvxml_fuzz) ls tests/io/corpus/pvxml_* ;;
    lif_fuzz) ls "$DATA"/*.lif tests/io/corpus/lif_* ;;
    plane_image_fuzz) ls tests/io/corpus/jpeg_* tests/io/corpus/png_* ;;
    vrp_fuzz) ls "$REF"/fluorender-2.26/*.vrp ;;
    image_fuzz) ls "$REF"/fluorender-2.26/*.png ;;
    *) ;;
  esac 2>/dev/null | while read -r f; do
    # Seeds up to 1 MiB: larger ones slow every execution for little new structure.
    [ "$(stat -c %s "$f")" -le 1048576 ] && echo "$f"
  done
}

export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1:allocator_may_return_null=0
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
status=0
for t in "${TARGETS[@]}"; do
  bin="build-fuzz/tests/fuzz/$t"; kept="tests/fuzz/corpus/$t"
  work="build-fuzz/corpus/$t"; findings="build-fuzz/findings/$t"
  mkdir -p "$work" "$findings" "$kept"
  if [ "$MODE" = minimize ]; then
    fresh="build-fuzz/minimized/$t"; rm -rf "$fresh"; mkdir -p "$fresh"
    nice -n "$NICE" "$bin" -merge=1 -max_len=16384 -rss_limit_mb=2048 -malloc_limit_mb=1024 \
        -timeout=10 "$fresh" "$kept" "$work" > "build-fuzz/$t.merge.log" 2>&1
    find "$kept" -type f ! -name 'regress_*' ! -name 'valid*' -delete
    have=" $(for k in "$kept"/*; do sha1sum "$k" | cut -c1-40; done | tr '\n' ' ')"
    for f in "$fresh"/*; do
      [ -f "$f" ] || continue
      h="$(sha1sum "$f" | cut -c1-40)"
      case "$have" in *" $h "*) ;; *) cp "$f" "$kept/min_${h:0:16}" ;; esac
    done
    echo "minimize: $t: $(ls "$kept" | wc -l) files, $(du -sk "$kept" | cut -f1) KiB"
    continue
  fi
  cp -n "$kept"/* "$work"/ 2>/dev/null || true
  for f in $(shared_seeds "$t"); do cp -n "$f" "$work/seed_$(basename "$f")"; done
  echo "fuzz: $t for ${SECONDS_PER_TARGET}s"
  start=$(date -u +%Y-%m-%dT%H:%M:%SZ)
  rc=0
  TIMEFORMAT='%U %S'
  { time nice -n "$NICE" "$bin" "$work" -max_total_time="$SECONDS_PER_TARGET" -rss_limit_mb=2048 \
      -malloc_limit_mb=1024 -timeout="$TIMEOUT" -artifact_prefix="$findings/" -print_final_stats=1 \
      > "build-fuzz/$t.log" 2>&1 || rc=$?; } 2> "build-fuzz/$t.time"
  cpu=$(awk '{printf "%.0f", $1 + $2}' "build-fuzz/$t.time" 2>/dev/null || echo "?")
  execs=$(grep -o 'stat::number_of_executed_units: *[0-9]*' "build-fuzz/$t.log" | tail -1 | grep -o '[0-9]*$' || echo "?")
  last=$(grep -E '^#[0-9]+' "build-fuzz/$t.log" | tail -1)
  cov=$(echo "$last" | grep -o 'cov: [0-9]*' | grep -o '[0-9]*' || echo "?")
  ft=$(echo "$last" | grep -o 'ft: [0-9]*' | grep -o '[0-9]*' || echo "?")
  n=$(ls "$work" | wc -l)
  printf '%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n' "$start" "$t" "$cpu" "$execs" "$cov" "$ft" "$n" "$rc" \
      >> build-fuzz/fuzz-log.tsv
  echo "fuzz: $t: ${cpu} CPU-s, ${execs} runs, cov ${cov}, ft ${ft}, corpus ${n}, exit ${rc}"
  if [ "$rc" -ne 0 ]; then
    echo "fuzz: $t FOUND A PROBLEM (see build-fuzz/$t.log and $findings/)"; status=1
  fi
done
exit $status

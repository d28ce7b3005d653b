#!/usr/bin/env bash
# Fuzzes every reader with libFuzzer for a bounded time each.
#   scripts/fuzz.sh [seconds-per-target=60] [target ...]
# Builds in build-fuzz with clang++ and -fsanitize=fuzzer,address,undefined (the library
# code with fuzzer-no-link coverage), seeds each target from tests/io/corpus and the
# shared data of its format, and keeps findings in build-fuzz/findings/<target>/.
# A crashing input should go into tests/io/corpus/ with its expected message once fixed.
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_PER_TARGET="${1:-60}"
shift || true
TARGETS=("$@")
[ ${#TARGETS[@]} -eq 0 ] && TARGETS=(nrrd_fuzz czi_fuzz nd2_fuzz oib_fuzz ome_tiff_fuzz lsm_fuzz series_fuzz serve_request_fuzz mrc_fuzz plane_image_fuzz lif_fuzz pvxml_fuzz)

SAN="-fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer"
cmake -S . -B build-fuzz -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCMAKE_C_COMPILER=clang \
      -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_CXX_FLAGS="$SAN" -DCMAKE_C_FLAGS="$SAN" \
      -DFLUORAY_BUILD_FUZZ=ON -DFLUORAY_BUILD_TESTS=OFF -DFLUORAY_BUILD_BENCH=OFF >/dev/null
cmake --build build-fuzz -j "$(nproc 2>/dev/null || echo 2)" --target "${TARGETS[@]}"

DATA="${FLUORAY_DATA_DIR:-$(pwd)/../shared/data}"
seed_glob() {  # the shared files and corpus entries worth starting from, per target
  case "$1" in
    nrrd_fuzz) echo "tests/io/corpus/nrrd_*" ;;
    czi_fuzz) echo "$DATA/*.czi tests/io/corpus/czi_*" ;;
    nd2_fuzz) echo "$DATA/*.nd2 tests/io/corpus/nd2_*" ;;
    oib_fuzz) echo "$DATA/*.oib tests/io/corpus/oib_*" ;;
    ome_tiff_fuzz) echo "$DATA/*.ome.tiff tests/io/corpus/ome_*" ;;
    lsm_fuzz) echo "tests/io/corpus/lsm_*" ;;
    serve_request_fuzz) echo "tests/fuzz/serve_corpus/*" ;;
    mrc_fuzz) echo "$DATA/*.map tests/io/corpus/mrc_*" ;;
    pvxml_fuzz) echo "tests/io/corpus/pvxml_*" ;;
    lif_fuzz) echo "$DATA/*.lif tests/io/corpus/lif_*" ;;
    plane_image_fuzz) echo "tests/io/corpus/jpeg_* tests/io/corpus/png_*" ;;
    *) echo "" ;;
  esac
}
export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
status=0
for t in "${TARGETS[@]}"; do
  work="build-fuzz/corpus/$t"; findings="build-fuzz/findings/$t"
  mkdir -p "$work" "$findings"
  for f in $(seed_glob "$t"); do [ -f "$f" ] && cp -n "$f" "$work/" || true; done
  echo "fuzz: $t for ${SECONDS_PER_TARGET}s"
  if ! "build-fuzz/tests/fuzz/$t" "$work" -max_total_time="$SECONDS_PER_TARGET" -rss_limit_mb=2048 \
        -malloc_limit_mb=1024 -max_len=65536 -artifact_prefix="$findings/" -print_final_stats=1 \
        > "build-fuzz/$t.log" 2>&1; then
    echo "fuzz: $t FOUND A PROBLEM (see build-fuzz/$t.log and $findings/)"; status=1
  fi
  grep -E "stat::number_of_executed_units|Done" "build-fuzz/$t.log" | tail -2 || true
done
exit $status

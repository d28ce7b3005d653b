#!/usr/bin/env bash
# fluoray set-up on Debian 12, as root. One script, five verbs:
#   scripts/setup.sh demo   install what is missing, build (Release), render the demo
#   scripts/setup.sh test   install, build Release and Debug+ASan+UBSan, run the suite in
#                           both; build the libFuzzer targets with clang (a compile check)
#   scripts/setup.sh build  install and build Release only
#   scripts/setup.sh fuzz [seconds-per-target] [target ...]
#                           install clang and libFuzzer, fuzz every reader (scripts/fuzz.sh)
#   scripts/setup.sh deps   install the Debian packages only
set -euo pipefail
cd "$(dirname "$0")/.."

# Every dependency, by Debian package name, with why it is here:
PACKAGES=(
  cmake g++ make pkg-config  # the build
  libembree-dev              # Embree 3: mesh intersection
  libtbb-dev                 # oneTBB: threads
  libglm-dev                 # vectors and matrices
  libopenexr-dev             # EXR output (float colour + depth)
  libtiff-dev                # TIFF stacks in, TIFF images out
  libpng-dev zlib1g-dev      # PNG output; deflate for NRRD/ND2
  libzstd-dev                # zstd-compressed CZI subblocks
  libbz2-dev                 # bzip2-encoded NRRD
  libjpeg62-turbo-dev        # JPEG slices and JPEG-compressed CZI subblocks
  libjxr-dev                 # JPEG XR-compressed CZI subblocks (Zeiss's usual compression)
  nlohmann-json3-dev         # scene files, --json output
  libcli11-dev               # command-line parsing
  libhwy-dev                 # Highway: SIMD with run-time dispatch
  libpugixml-dev             # OME-XML, CZI metadata
  libblosc-dev               # Blosc-compressed OME-Zarr chunks (bioformats2raw's default)
  libhdf5-dev                # Imaris IMS files (HDF5), read and, in the tests, written
  libgtest-dev libbenchmark-dev  # tests and benchmarks
  ffmpeg                     # MP4 output of `fluoray movie` (raw frames piped in)
  python3-dev pybind11-dev   # the Python module `import fluoray` (python/), for /usr/bin/python3
  python3-numpy              # its arrays
  python3-setuptools         # `pip install .` of the module, offline
  python3-pytest python3-tifffile  # its tests (tests/python); tifffile writes their TIFFs
  libcpp-httplib-dev         # fluoray serve: the HTTP/1.1 server
  libjpeg-dev                # fluoray serve: JPEG preview frames
  chromium chromium-driver python3-selenium  # the viewer's headless-browser test
  python3-mrcfile            # tests: independent MRC decoder the MRC reader is checked against
  python3-pil                # tests: independent JPEG decoding (numpy, above, decodes a LIF)
  libopenmpi-dev openmpi-bin # cluster/: `mpirun -np N fluoray movie|render` (FLUORAY_MPI)
  paraview paraview-dev      # cluster/: IceT compositing (libvtkIceTCore/MPI and its headers)
)
# For `test` and `fuzz` only: the fuzz targets are libFuzzer programs.
FUZZ_PACKAGES=(
  clang libclang-rt-dev      # clang and its compiler-rt (libFuzzer, ASan, UBSan runtimes)
)

install_deps() {  # $1 = "fuzz": the fuzzing packages too
  local missing=() wanted=("${PACKAGES[@]}")
  [ "${1:-}" = fuzz ] && wanted+=("${FUZZ_PACKAGES[@]}")
  for p in "${wanted[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -gt 0 ]; then
    echo "setup: installing ${missing[*]}"
    apt-get update -qq
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
}

jobs() { nproc 2>/dev/null || echo 2; }

build_release() {
  cmake -S . -B build -DCMAKE_BUILD_TYPE=Release -DFLUORAY_MPI=ON
  cmake --build build -j "$(jobs)"
  # The Python module into /usr/local/lib/python3.*/dist-packages, so that Debian's
  # /usr/bin/python3 finds `import fluoray`.
  cmake --install build --component python
}

build_asan() {
  cmake -S . -B build-asan -DCMAKE_BUILD_TYPE=Debug -DFLUORAY_SANITIZE=ON -DFLUORAY_MPI=ON \
        -DFLUORAY_BUILD_BENCH=OFF
  cmake --build build-asan -j "$(jobs)"
}

# The libFuzzer targets (tests/fuzz/*_fuzz.cpp), compiled and linked with clang, then run
# once over their kept corpus (-runs=0): a check that they build, not fuzzing. Only the
# targets' own files are compiled (with -fsanitize=fuzzer); they link the Release build's
# libraries (FLUORAY_PREBUILT_LIBS), so this runs after build_release.
build_fuzz_check() {
  cmake -S . -B build-fuzz-check -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=-O0 \
        -DCMAKE_C_FLAGS_DEBUG=-O0 -DCMAKE_C_COMPILER=clang -DCMAKE_CXX_COMPILER=clang++ \
        -DFLUORAY_BUILD_FUZZ=ON -DFLUORAY_BUILD_TESTS=OFF -DFLUORAY_BUILD_BENCH=OFF \
        -DFLUORAY_BUILD_PYTHON=OFF -DFLUORAY_PREBUILT_LIBS="$(pwd)/build"
  cmake --build build-fuzz-check -j "$(jobs)" --target fuzz_targets
  for f in tests/fuzz/*_fuzz.cpp; do
    local t; t="$(basename "$f" .cpp)"
    [ -d "tests/fuzz/corpus/$t" ] || continue
    "build-fuzz-check/tests/fuzz/$t" -runs=0 "tests/fuzz/corpus/$t" > "build-fuzz-check/$t.log" 2>&1 ||
      { cat "build-fuzz-check/$t.log"; echo "setup: $t failed on its corpus" >&2; return 1; }
  done
  echo "setup: fuzz targets built and run over their corpus"
}

run_tests() {  # $1 = build folder
  ctest --test-dir "$1" --output-on-failure -j "$(jobs)" --timeout 600
}

case "${1:-}" in
  deps) install_deps fuzz ;;
  build) install_deps; build_release ;;
  demo)
    install_deps; build_release
    ./build/fluoray demo -o fluoray-demo.png
    echo "setup: wrote $(pwd)/fluoray-demo.png"
    ;;
  test)
    install_deps fuzz
    build_release
    run_tests build
    build_fuzz_check
    build_asan
    export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1
    export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
    run_tests build-asan
    ;;
  fuzz)
    shift
    install_deps fuzz
    bash scripts/fuzz.sh "$@"
    ;;
  *) echo "usage: $0 demo|test|build|fuzz|deps" >&2; exit 2 ;;
esac

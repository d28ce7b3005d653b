cmake_minimum_required(VERSION 3.20)
project(fluoray VERSION 0.1.0 LANGUAGES C CXX)

# Release unless told otherwise: a renderer built at -O0 is a different program.
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(FLUORAY_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(FLUORAY_BUILD_TESTS "Build the GoogleTest suite" ON)
option(FLUORAY_BUILD_BENCH "Build the Google Benchmark programs" ON)
option(FLUORAY_BUILD_FUZZ "Build the fuzz targets as libFuzzer programs (needs clang)" OFF)
# The sanitized build leaves it out: an ASan extension cannot load into Debian's python3.
option(FLUORAY_BUILD_PYTHON "Build the Python module (pybind11, for /usr/bin/python3)" ON)
# cluster/: `mpirun -np N fluoray movie|render` (Open MPI, IceT from Debian's paraview).
# scripts/setup.sh turns it on; without it fluoray is the single-process program.
option(FLUORAY_MPI "Build cluster/ (MPI frames across ranks, IceT brick compositing)" OFF)
# The libraries of another build tree (a folder holding libfluoray_<module>.a), linked
# instead of compiled: scripts/setup.sh's fuzz compile check builds only the libFuzzer
# targets with clang and links them to the Release build's libraries (GCC and clang share
# libstdc++), rather than compiling the whole renderer a third time.
set(FLUORAY_PREBUILT_LIBS "" CACHE PATH
    "Link the modules from this build folder instead of compiling them (fuzz check only)")
set(FLUORAY_DATA_DIR "${CMAKE_SOURCE_DIR}/../shared/data" CACHE PATH
    "Real microscopy files used by tests when present (skipped when absent)")
set(FLUORAY_REFERENCE_DIR "${CMAKE_SOURCE_DIR}/../shared/reference" CACHE PATH
    "FluoRender reference images used by fidelity tests when present")

add_compile_options(-Wall -Wextra
  # No fused multiply-add contraction: the scalar reference and the SIMD paths must
  # round the same way on every machine, or bit-exact tests and golden images drift.
  -ffp-contract=off
  # Static libraries built -fPIC: let GCC inline a file's exported functions into its
  # own loops (otherwise it assumes they may be interposed; ColormapMip was 3x slower).
  -fno-semantic-interposition)

if(FLUORAY_SANITIZE)
  # -O1 keeps the sanitized Debug suite quick enough for CI (ray marching at -O0 is ~10x
  # slower); asserts stay on and frames stay walkable.
  string(APPEND CMAKE_CXX_FLAGS_DEBUG " -O1")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
  # Highway's dynamic dispatch as in Release, over fewer targets: AVX3 (AVX-512) and
  # AVX2, what x86-64 servers dispatch to, and the scalar baseline (the fallback, whose
  # plain loads ASan checks one by one). SSE4 and SSSE3 are left out to bound the
  # compile time: every target is one more instrumented copy of each vector kernel.
  # Tests that force targets (hwy::SetSupportedTargetsForTest) run all three.
  set(FLUORAY_SANITIZE_HWY_DISABLED "HWY_SSE4|HWY_SSSE3" CACHE STRING
      "Highway targets the sanitizer build does not compile")
  add_compile_definitions("HWY_DISABLED_TARGETS=(${FLUORAY_SANITIZE_HWY_DISABLED})")
endif()

find_package(glm REQUIRED)
find_package(TBB REQUIRED)
find_package(TIFF REQUIRED)
find_package(PNG REQUIRED)
find_package(ZLIB REQUIRED)
find_package(BZip2 REQUIRED)
find_package(OpenEXR 3 REQUIRED)
find_package(embree 3 REQUIRED)
find_package(hwy REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(pugixml REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(ZSTD REQUIRED IMPORTED_TARGET libzstd)
# fluoray serve's HTTP server: cpp-httplib, Debian's libcpp-httplib-dev (a compiled
# library; its pkg-config flags must be used, they change the header's classes).
pkg_check_modules(HTTPLIB REQUIRED IMPORTED_TARGET cpp-httplib)
find_package(JPEG REQUIRED)
# OME-Zarr chunks compressed with Blosc (libblosc-dev) and Imaris IMS files (HDF5 1.10,
# libhdf5-dev; its pkg-config module is the serial library).
pkg_check_modules(BLOSC REQUIRED IMPORTED_TARGET blosc)
pkg_check_modules(HDF5 REQUIRED IMPORTED_TARGET hdf5)
pkg_check_modules(JXR REQUIRED IMPORTED_TARGET libjxr)

# One library per folder. Sources are globbed so that adding a file to a module needs
# no edit here; each module lists its dependencies once.
function(fluoray_module name)
  cmake_parse_arguments(M "" "" "DEPS" ${ARGN})
  file(GLOB srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/${name}/*.cpp)
  if(srcs AND FLUORAY_PREBUILT_LIBS)
    add_library(fluoray_${name} STATIC IMPORTED GLOBAL)
    set_target_properties(fluoray_${name} PROPERTIES
      IMPORTED_LOCATION ${FLUORAY_PREBUILT_LIBS}/libfluoray_${name}.a)
    target_include_directories(fluoray_${name} INTERFACE ${CMAKE_SOURCE_DIR})
    target_link_libraries(fluoray_${name} INTERFACE ${M_DEPS})
  elseif(srcs)
    add_library(fluoray_${name} STATIC ${srcs})
    target_include_directories(fluoray_${name} PUBLIC ${CMAKE_SOURCE_DIR})
    target_link_libraries(fluoray_${name} PUBLIC ${M_DEPS})
  else()  # a module with headers only (or none yet)
    add_library(fluoray_${name} INTERFACE)
    target_include_directories(fluoray_${name} INTERFACE ${CMAKE_SOURCE_DIR})
    target_link_libraries(fluoray_${name} INTERFACE ${M_DEPS})
  endif()
endfunction()

fluoray_module(core DEPS glm::glm TBB::tbb)
fluoray_module(io DEPS fluoray_core TIFF::TIFF PNG::PNG ZLIB::ZLIB OpenEXR::OpenEXR
               nlohmann_json::nlohmann_json pugixml::pugixml PkgConfig::ZSTD BZip2::BZip2 JPEG::JPEG
               PkgConfig::BLOSC PkgConfig::HDF5)
# jxrlib (JPEG XR subblocks of CZI) privately: its compile definitions (-D__ANSI__) and
# its min/max macros stay out of the modules that include io/ headers.
if(FLUORAY_PREBUILT_LIBS)
  target_link_libraries(fluoray_io INTERFACE PkgConfig::JXR)
else()
  target_link_libraries(fluoray_io PRIVATE PkgConfig::JXR)
endif()
fluoray_module(imagespace DEPS fluoray_core)
fluoray_module(raymarch DEPS fluoray_core embree hwy::hwy)
# render/ drives raymarch/ and imagespace/ (which never see each other): a frame from a
# scene, channel by channel and group by group.
# fluorender/ is FluoRender compatibility (.vrp projects): what FluoRender 2.26 does
# differently from the spec, turned into each frame's generic set-up (core/frame_setup.h);
# the renderer's main path only reads that set-up.
fluoray_module(fluorender DEPS fluoray_imagespace)
fluoray_module(render DEPS fluoray_raymarch fluoray_imagespace fluoray_fluorender)
# api/ is the one library path the front doors share (the CLI, the service, the Python
# module): opening inputs into scenes, default scenes, volume providers over io/,
# auto-contrast.
fluoray_module(api DEPS fluoray_render fluoray_io nlohmann_json::nlohmann_json)
# serve/: fluoray serve's request handling, sessions, render queue and HTTP binding; the
# viewer's files (serve/viewer/) compiled in.
fluoray_module(serve DEPS fluoray_api PkgConfig::HTTPLIB JPEG::JPEG PNG::PNG)
if(NOT FLUORAY_PREBUILT_LIBS)
  file(GLOB viewer_files CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/serve/viewer/*)
  string(REPLACE ";" "|" viewer_list "${viewer_files}")
  add_custom_command(
    OUTPUT ${CMAKE_BINARY_DIR}/serve_assets.cpp
    COMMAND ${CMAKE_COMMAND} "-DFILES=${viewer_list}" -DOUTPUT=${CMAKE_BINARY_DIR}/serve_assets.cpp
            -P ${CMAKE_SOURCE_DIR}/serve/embed_assets.cmake
    DEPENDS ${viewer_files} ${CMAKE_SOURCE_DIR}/serve/embed_assets.cmake
    COMMENT "Embedding the viewer's files" VERBATIM)
  target_sources(fluoray_serve PRIVATE ${CMAKE_BINARY_DIR}/serve_assets.cpp)
endif()

# cluster/: the only code that includes mpi.h or IceT's headers. IceT is the copy inside
# Debian's paraview (libvtkIceTCore, libvtkIceTMPI: plain icet* symbols, built against
# Open MPI 4); paraview-dev has its headers.
if(FLUORAY_MPI)
  find_package(MPI REQUIRED COMPONENTS C)
  find_path(ICET_INCLUDE_DIR IceTMPI.h
            PATHS /usr/include/paraview-5.11/vtkicet/src/include REQUIRED)
  find_library(ICET_CORE_LIBRARY NAMES vtkIceTCore-pv5.11 vtkIceTCore IceTCore REQUIRED)
  find_library(ICET_MPI_LIBRARY NAMES vtkIceTMPI-pv5.11 vtkIceTMPI IceTMPI REQUIRED)
  find_program(FLUORAY_MPIEXEC NAMES mpirun mpiexec REQUIRED)
  fluoray_module(cluster DEPS fluoray_api)
  target_include_directories(fluoray_cluster PRIVATE ${ICET_INCLUDE_DIR})
  # The C API only: mpi.h would otherwise pull in the deprecated C++ bindings.
  target_compile_definitions(fluoray_cluster PRIVATE OMPI_SKIP_MPICXX=1 MPICH_SKIP_MPICXX=1)
  target_link_libraries(fluoray_cluster PRIVATE MPI::MPI_C ${ICET_MPI_LIBRARY}
                        ${ICET_CORE_LIBRARY})
endif()

if(FLUORAY_PREBUILT_LIBS)
  # Linking another tree's libraries builds nothing but the fuzz targets.
  if(FLUORAY_BUILD_TESTS OR FLUORAY_BUILD_BENCH OR FLUORAY_BUILD_PYTHON OR FLUORAY_MPI)
    message(FATAL_ERROR "FLUORAY_PREBUILT_LIBS builds the fuzz targets only: set "
            "FLUORAY_BUILD_TESTS, _BENCH, _PYTHON and FLUORAY_MPI OFF")
  endif()
else()
  file(GLOB cli_srcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/cli/*.cpp)
  add_executable(fluoray ${cli_srcs})
  target_link_libraries(fluoray PRIVATE fluoray_api fluoray_serve CLI11::CLI11
                        nlohmann_json::nlohmann_json)
  if(FLUORAY_MPI)
    target_link_libraries(fluoray PRIVATE fluoray_cluster)
    target_compile_definitions(fluoray PRIVATE FLUORAY_WITH_MPI=1)
  endif()
endif()

# The test programs' own files (fixtures and assertions, not what a user runs) are half
# of a build's compile time. They are compiled at -O1 in Release and at -O0 under the
# sanitizers, where -O1 makes a GoogleTest file about three times slower to compile
# (tests/io/tiff_test.cpp: 18.9 s against 6.8 s) for the same run time; the libraries
# under test keep their build type's flags.
function(fluoray_test_compile_options target)
  if(FLUORAY_SANITIZE)
    target_compile_options(${target} PRIVATE -O0)
  elseif(CMAKE_BUILD_TYPE STREQUAL "Release")
    target_compile_options(${target} PRIVATE -O1)
  endif()
endfunction()

if(FLUORAY_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # One test program per module, linked to that module alone, so a module's tests build
  # and run on their own; the CLI tests also run the fluoray executable.
  set(test_libs_core fluoray_core)
  set(test_libs_io fluoray_io PkgConfig::JXR)  # the CZI test encodes JPEG XR
  set(test_libs_imagespace fluoray_imagespace)
  set(test_libs_raymarch fluoray_raymarch)
  set(test_libs_render fluoray_render fluoray_io)
  set(test_libs_fluorender fluoray_fluorender)
  set(test_libs_api fluoray_api)
  set(test_libs_serve fluoray_serve)
  set(test_libs_cli fluoray_api nlohmann_json::nlohmann_json)
  foreach(mod core io imagespace raymarch fluorender render api serve cli)
    file(GLOB_RECURSE tsrcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/${mod}/*_test.cpp)
    if(tsrcs)
      add_executable(fluoray_${mod}_test ${tsrcs})
      target_link_libraries(fluoray_${mod}_test PRIVATE ${test_libs_${mod}} GTest::gtest_main)
      target_include_directories(fluoray_${mod}_test PRIVATE ${CMAKE_SOURCE_DIR}/tests)
      fluoray_test_compile_options(fluoray_${mod}_test)
      target_compile_definitions(fluoray_${mod}_test PRIVATE
        FLUORAY_DATA_DIR="${FLUORAY_DATA_DIR}"
        FLUORAY_REFERENCE_DIR="${FLUORAY_REFERENCE_DIR}"
        FLUORAY_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
        FLUORAY_BINARY="$<TARGET_FILE:fluoray>")
      if(mod STREQUAL "cli")
        add_dependencies(fluoray_${mod}_test fluoray)
      endif()
      gtest_discover_tests(fluoray_${mod}_test DISCOVERY_MODE PRE_TEST
                           DISCOVERY_TIMEOUT 60)
    endif()
  endforeach()
  # cluster/: MPI programs run by ctest under mpirun at 1 to 4 ranks.
  if(FLUORAY_MPI)
    include(${CMAKE_SOURCE_DIR}/tests/cluster/cluster_tests.cmake)
  endif()
  # The viewer end to end in headless Chromium (tests/serve/viewer_e2e.py, ~20 s): the
  # Release suite only; under ASan the renders are too slow for a browser test's waits.
  find_program(FLUORAY_SYSTEM_PYTHON python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(FLUORAY_SYSTEM_PYTHON AND NOT FLUORAY_SANITIZE)
    add_test(NAME serve_viewer_e2e
             COMMAND ${FLUORAY_SYSTEM_PYTHON} ${CMAKE_SOURCE_DIR}/tests/serve/viewer_e2e.py
                     $<TARGET_FILE:fluoray> ${FLUORAY_DATA_DIR} ${CMAKE_BINARY_DIR}/serve-viewer.png)
    set_tests_properties(serve_viewer_e2e PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 180
                         RUN_SERIAL TRUE)
  endif()
endif()


if(FLUORAY_BUILD_BENCH)
  # The benchmark volume as a file, for benchmarks of the executable (bench/serve_load.py).
  add_executable(write_bench_volume ${CMAKE_SOURCE_DIR}/bench/write_bench_volume.cpp)
  target_link_libraries(write_bench_volume PRIVATE fluoray_render)
  target_include_directories(write_bench_volume PRIVATE ${CMAKE_SOURCE_DIR})
  find_package(benchmark REQUIRED)
  file(GLOB bsrcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/bench/*_bench.cpp)
  foreach(src ${bsrcs})
    get_filename_component(bname ${src} NAME_WE)
    add_executable(${bname} ${src})
    target_link_libraries(${bname} PRIVATE fluoray_api benchmark::benchmark)
  endforeach()
  # The MPI job's costs (compositing, memory per rank), run under mpirun (docs/cluster.md).
  if(FLUORAY_MPI)
    add_executable(cluster_composite ${CMAKE_SOURCE_DIR}/bench/cluster_composite.cpp)
    target_link_libraries(cluster_composite PRIVATE fluoray_cluster)
    target_include_directories(cluster_composite PRIVATE ${CMAKE_SOURCE_DIR})
  endif()
endif()

if(FLUORAY_BUILD_PYTHON AND NOT FLUORAY_SANITIZE)
  add_subdirectory(python)
  if(FLUORAY_BUILD_TESTS)
    # The pytest suite (tests/python) under the interpreter the module is built for,
    # against the build tree and this build's CLI. pytest exits 5 when it collects no
    # tests, which ctest counts as a failure, as it should.
    add_test(NAME python COMMAND ${Python_EXECUTABLE} -m pytest -q -c
             ${CMAKE_SOURCE_DIR}/tests/python/pytest.ini --rootdir ${CMAKE_SOURCE_DIR}/tests/python
             ${CMAKE_SOURCE_DIR}/tests/python)
    set_tests_properties(python PROPERTIES ENVIRONMENT
      "PYTHONPATH=${FLUORAY_PYTHON_DIR};FLUORAY_BINARY=$<TARGET_FILE:fluoray>;FLUORAY_DATA_DIR=${FLUORAY_DATA_DIR};PYTHONDONTWRITEBYTECODE=1")
  endif()
endif()

# The fuzz targets: libFuzzer programs with FLUORAY_BUILD_FUZZ (clang), else, with the
# tests, corpus replays run by ctest (tests/fuzz/CMakeLists.txt).
if(FLUORAY_BUILD_FUZZ OR FLUORAY_BUILD_TESTS)
  add_subdirectory(tests/fuzz)
endif()

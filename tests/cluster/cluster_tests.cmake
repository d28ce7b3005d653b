# The cluster/ tests (included by the top-level CMakeLists.txt with FLUORAY_MPI).
#
# fluoray_cluster_test is an MPI program (tests/cluster/mpi_test_main.cpp). ctest runs it
# two ways, each at 1, 2, 3 and 4 ranks on loopback (--oversubscribe: CI has 2 cores; the
# sanitizer build at 2 ranks only, its lean subset):
# - cluster_ranks_K: `mpirun -np K fluoray_cluster_test --gtest_filter=Ranks*`, every rank
#   running the same tests, which composite across the ranks;
# - cluster_cli_K: fluoray_cluster_test started alone (filter Cli*), which runs
#   `mpirun -np K fluoray movie|render ...` and compares with the single-process output.
# Every entry has a timeout: a job that hangs fails instead of stalling CI.
file(GLOB cluster_tsrcs CONFIGURE_DEPENDS ${CMAKE_SOURCE_DIR}/tests/cluster/*.cpp)
add_executable(fluoray_cluster_test ${cluster_tsrcs})
target_link_libraries(fluoray_cluster_test PRIVATE fluoray_cluster GTest::gtest)
target_include_directories(fluoray_cluster_test PRIVATE ${CMAKE_SOURCE_DIR}/tests)
fluoray_test_compile_options(fluoray_cluster_test)
target_compile_definitions(fluoray_cluster_test PRIVATE
  FLUORAY_DATA_DIR="${FLUORAY_DATA_DIR}"
  FLUORAY_SOURCE_DIR="${CMAKE_SOURCE_DIR}"
  FLUORAY_BINARY="$<TARGET_FILE:fluoray>"
  FLUORAY_MPIEXEC="${FLUORAY_MPIEXEC}")
add_dependencies(fluoray_cluster_test fluoray)

# Open MPI refuses to run as root unless told; CI runs as root. Loopback only, no
# InfiniBand probing (its warnings would fill the logs).
set(cluster_env "OMPI_ALLOW_RUN_AS_ROOT=1;OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1"
    "OMPI_MCA_btl=self,vader;OMPI_MCA_btl_vader_single_copy_mechanism=none"
    "OMPI_MCA_rmaps_base_oversubscribe=1")
set(cluster_ranks 1 2 3 4)
set(cluster_ranks_filter "Ranks*")
set(cluster_cli_filter "Cli*")
if(FLUORAY_SANITIZE)
  # Address and undefined-behaviour checks stay on; LeakSanitizer is off for these tests
  # only (their ranks and the fluoray processes they start): Open MPI's plugins keep
  # allocations until exit and are unloaded (dlclose) before LeakSanitizer looks, so their
  # reports name no module a suppression could match.
  list(APPEND cluster_env "ASAN_OPTIONS=detect_leaks=0:abort_on_error=1"
       "UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1")
  # The lean subset: one test of each code path (IceT's modes, the relay, meshes, depth
  # groups, the 2D passes; the frame counter's window, a rank's failure); the Release
  # suite runs every camera and every rank count.
  set(cluster_ranks 2)
  set(cluster_ranks_filter "RanksIceT.*:RanksMarch.*:RanksRender.OpaqueDvrAndDepthGroupAreExact:RanksRender.MipIsExact:RanksRender.ShadowShadingAndToneMapRunAfterCompositing")
  set(cluster_cli_filter "CliMovie.FramesAcrossRanksEqualOneProcess:CliRender.UnreadableBrickEndsTheJobWithItsMessage")
endif()
foreach(k ${cluster_ranks})
  add_test(NAME cluster_ranks_${k}
           COMMAND ${FLUORAY_MPIEXEC} --oversubscribe -np ${k}
                   $<TARGET_FILE:fluoray_cluster_test> --gtest_filter=${cluster_ranks_filter})
  add_test(NAME cluster_cli_${k}
           COMMAND $<TARGET_FILE:fluoray_cluster_test> --gtest_filter=${cluster_cli_filter})
  set_tests_properties(cluster_ranks_${k} cluster_cli_${k} PROPERTIES TIMEOUT 300
                       ENVIRONMENT "${cluster_env};FLUORAY_TEST_RANKS=${k}")
endforeach()

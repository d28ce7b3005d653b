# Fuzz targets: one *_fuzz.cpp per reader or parser (and serve_request_fuzz, the
# service's requests), found by globbing (a new reader adds its file here, and its seeds
# in corpus/<name>/; nothing else to edit).
#
# - With -DFLUORAY_BUILD_FUZZ=ON and clang: libFuzzer programs (-fsanitize=fuzzer), all
#   built by the target `fuzz_targets`. scripts/fuzz.sh adds ASan, UBSan and coverage
#   instrumentation to the whole build; `scripts/setup.sh test` builds them
#   uninstrumented, as a compile and link check.
# - Otherwise, with the tests: each target linked with replay_main.cpp and run by ctest
#   over corpus/<name>/ (the kept corpus and every input that was a finding), in the
#   Release and the sanitizer suites alike.
file(GLOB fuzz_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
if(FLUORAY_BUILD_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "FLUORAY_BUILD_FUZZ needs clang (libFuzzer)")
  endif()
  add_custom_target(fuzz_targets)
else()
  add_library(fluoray_fuzz_replay OBJECT ${CMAKE_CURRENT_SOURCE_DIR}/replay_main.cpp)
endif()
foreach(src ${fuzz_srcs})
  get_filename_component(fname ${src} NAME_WE)
  if(FLUORAY_BUILD_FUZZ)
    add_executable(${fname} ${src})
    target_compile_options(${fname} PRIVATE -fsanitize=fuzzer)
    target_link_options(${fname} PRIVATE -fsanitize=fuzzer)
    add_dependencies(fuzz_targets ${fname})
  else()
    add_executable(${fname} ${src} $<TARGET_OBJECTS:fluoray_fuzz_replay>)
    fluoray_test_compile_options(${fname})
    set(corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${fname})
    if(EXISTS ${corpus})
      add_test(NAME fuzz_corpus.${fname} COMMAND ${fname} ${corpus})
      set_tests_properties(fuzz_corpus.${fname} PROPERTIES LABELS fuzz)
    endif()
  endif()
  target_include_directories(${fname} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_link_libraries(${fname} PRIVATE fluoray_io fluoray_core)
  if(fname STREQUAL "serve_request_fuzz")  # the service, not a reader
    target_link_libraries(${fname} PRIVATE fluoray_serve)
  endif()
endforeach()

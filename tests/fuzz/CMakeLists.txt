# libFuzzer targets, one per reader (and serve_request_fuzz, the service's requests): configured only with -DFLUORAY_BUILD_FUZZ=ON and
# clang (scripts/fuzz.sh does both, instrumenting the whole build with
# -fsanitize=fuzzer-no-link,address,undefined). Never part of the normal build or CI.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "FLUORAY_BUILD_FUZZ needs clang (libFuzzer)")
endif()
file(GLOB fuzz_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_fuzz.cpp)
foreach(src ${fuzz_srcs})
  get_filename_component(fname ${src} NAME_WE)
  add_executable(${fname} ${src})
  target_include_directories(${fname} PRIVATE ${CMAKE_SOURCE_DIR}/tests)
  target_link_libraries(${fname} PRIVATE fluoray_io fluoray_core)
  target_link_options(${fname} PRIVATE -fsanitize=fuzzer,address,undefined)
  if(fname STREQUAL "serve_request_fuzz")  # the service, not a reader
    target_link_libraries(${fname} PRIVATE fluoray_serve)
  endif()
endforeach()

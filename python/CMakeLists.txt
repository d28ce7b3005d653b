# The Python module `fluoray` for Debian's own /usr/bin/python3: the pybind11 extension
# _fluoray (this folder's .cpp files over the same static libraries as the CLI) and the
# package fluoray/ beside it, assembled in ${CMAKE_BINARY_DIR}/python so that
# PYTHONPATH=build/python makes `import fluoray` work from the build tree.
set(Python_EXECUTABLE /usr/bin/python3 CACHE FILEPATH
    "The interpreter the module is built for (Debian's, not a pyenv one)")
set(PYBIND11_FINDPYTHON ON)
find_package(Python COMPONENTS Interpreter Development.Module REQUIRED)
find_package(pybind11 CONFIG REQUIRED)

set(FLUORAY_PYTHON_DIR ${CMAKE_BINARY_DIR}/python CACHE INTERNAL "")
file(GLOB py_srcs CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
pybind11_add_module(_fluoray ${py_srcs})
target_link_libraries(_fluoray PRIVATE fluoray_api nlohmann_json::nlohmann_json)
set_target_properties(_fluoray PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${FLUORAY_PYTHON_DIR}/fluoray)

# The package's Python files, copied next to the extension (re-copied when they change).
file(GLOB py_files CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/fluoray/*.py)
foreach(f ${py_files})
  get_filename_component(fname ${f} NAME)
  configure_file(${f} ${FLUORAY_PYTHON_DIR}/fluoray/${fname} COPYONLY)
endforeach()

# `cmake --install build` (and `pip install .`) put the package in Debian's dist-packages.
if(NOT DEFINED FLUORAY_PYTHON_INSTALL_DIR)
  execute_process(COMMAND ${Python_EXECUTABLE} -c
                  "import sysconfig; print(sysconfig.get_path('platlib', 'posix_local'))"
                  OUTPUT_VARIABLE _platlib OUTPUT_STRIP_TRAILING_WHITESPACE)
  set(FLUORAY_PYTHON_INSTALL_DIR ${_platlib} CACHE PATH "Where the fluoray package is installed")
endif()
install(TARGETS _fluoray LIBRARY DESTINATION ${FLUORAY_PYTHON_INSTALL_DIR}/fluoray
        COMPONENT python)
install(FILES ${py_files} DESTINATION ${FLUORAY_PYTHON_INSTALL_DIR}/fluoray COMPONENT python)

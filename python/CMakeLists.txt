# The Python package `imapsim`: the pure-Python modules of python/imapsim plus the `_core`
# extension (pybind11), assembled in ${CMAKE_BINARY_DIR}/python/imapsim so that
# PYTHONPATH=build/release/python imports it; setup.py installs the same files.

# Debian's python3-numpy, python3-pytest and python3-torch install into the system
# interpreter's site-packages; prefer it over another python3 earlier on PATH (pyenv, conda).
if(NOT DEFINED Python_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)

set(IMAPSIM_PYTHON_PACKAGE_DIR ${CMAKE_BINARY_DIR}/python/imapsim)
# NO_EXTRAS: no link-time optimisation (the static libraries are not LTO objects, and an LTO
# link of LibTorch-heavy code costs minutes on two cores for no measured gain).
pybind11_add_module(_core MODULE NO_EXTRAS
  src/bindings.cc src/batched_envs.cc src/driven_env.cc src/scenario_config.cc)
target_include_directories(_core PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(_core PRIVATE imapsim_app_support imapsim_episode imapsim_imap imapsim_planners imapsim_render imapsim_io
  yaml-cpp)
target_compile_definitions(_core PRIVATE IMAPSIM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
set_target_properties(_core PROPERTIES LIBRARY_OUTPUT_DIRECTORY ${IMAPSIM_PYTHON_PACKAGE_DIR})
imapsim_target_defaults(_core)

# The pure-Python modules, copied at configure time (CMake re-runs itself when one changes).
file(GLOB IMAPSIM_PY_MODULES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/imapsim/*.py)
foreach(module ${IMAPSIM_PY_MODULES})
  get_filename_component(module_name ${module} NAME)
  configure_file(${module} ${IMAPSIM_PYTHON_PACKAGE_DIR}/${module_name} COPYONLY)
endforeach()

if(IMAPSIM_BUILD_TESTS)
  set(IMAPSIM_PY_TEST_ENV "PYTHONPATH=${CMAKE_BINARY_DIR}/python;IMAPSIM_SOURCE_DIR=${PROJECT_SOURCE_DIR};OPENBLAS_NUM_THREADS=1")
  if(IMAPSIM_SANITIZE)
    # The interpreter is not instrumented: the sanitizer runtimes must be loaded first. CPython
    # keeps its interned objects until exit, which LeakSanitizer would report: leaks off here.
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libasan.so OUTPUT_VARIABLE asan_lib OUTPUT_STRIP_TRAILING_WHITESPACE)
    execute_process(COMMAND ${CMAKE_CXX_COMPILER} -print-file-name=libubsan.so OUTPUT_VARIABLE ubsan_lib OUTPUT_STRIP_TRAILING_WHITESPACE)
    list(APPEND IMAPSIM_PY_TEST_ENV "LD_PRELOAD=${asan_lib}:${ubsan_lib}" "ASAN_OPTIONS=detect_leaks=0")
  endif()
  # One CTest entry per pytest file, run by the interpreter found above.
  file(GLOB IMAPSIM_PY_TESTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/tests/test_*.py)
  foreach(test_file ${IMAPSIM_PY_TESTS})
    get_filename_component(test_name ${test_file} NAME_WE)
    add_test(NAME python.${test_name}
      COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider ${test_file}
      WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
    set(test_env "${IMAPSIM_PY_TEST_ENV}")
    if(IMAPSIM_SANITIZE AND test_name STREQUAL "test_memory")
      # AddressSanitizer keeps freed blocks in a quarantine (up to 256 MB) to catch use after
      # free, which an RSS check reads as growth; without it the test measures our memory again.
      list(TRANSFORM test_env REPLACE "^ASAN_OPTIONS=.*" "ASAN_OPTIONS=detect_leaks=0:quarantine_size_mb=0")
    endif()
    set_tests_properties(python.${test_name} PROPERTIES ENVIRONMENT "${test_env}")
  endforeach()
endif()

# Helpers that give every project target the same warnings and floating-point rules.

# -ffp-contract=off keeps a*b+c from becoming an FMA in some builds and not others, so that
# episodes are bit-identical across build types on one machine.
function(imapsim_target_defaults target)
  target_compile_options(${target} PRIVATE -Wall -Wextra -ffp-contract=off)
endfunction()

# imapsim_library(NAME SOURCES ... [PUBLIC_DEPS ...] [PRIVATE_DEPS ...])
function(imapsim_library name)
  cmake_parse_arguments(ARG "" "" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  add_library(${name} STATIC ${ARG_SOURCES})
  # Position-independent: the Python extension (python/) links these static libraries into a
  # shared object. Executables keep the compiler's default.
  set_target_properties(${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR})
  target_link_libraries(${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  imapsim_target_defaults(${name})
endfunction()

# Tests find real data through tests/support/test_data.h: $IMAPSIM_DATA, else the shared
# folder beside the repository (IMAPSIM_SOURCE_DIR/../shared/data); they fail when it is missing.
# imapsim_test(NAME SOURCES ... DEPS ...): one GoogleTest executable registered with CTest.
function(imapsim_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;DEPS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_DEPS} imapsim_test_support GTest::gtest GTest::gtest_main)
  imapsim_target_defaults(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
    PROPERTIES ENVIRONMENT "IMAPSIM_SOURCE_DIR=${PROJECT_SOURCE_DIR}")
endfunction()

# Precompiled LibTorch headers. <torch/torch.h> costs about 15 s of CPU per translation unit on
# the project's 2-core machine, and about 65 of them include it (measured from the build's
# dependency files): most of a full build. A target with several such files compiles the header
# once: the static libraries share one PCH (built by the first of them, imapsim_learning: they all
# have position-independent code and the same flags), the executables (app, tests, benchmarks)
# another, built by the first executable that asks. -Winvalid-pch reports a PCH that the compiler
# could not use (it then parses the header as usual: slower, never wrong).
function(imapsim_torch_pch target)
  get_target_property(type ${target} TYPE)
  if(type STREQUAL "STATIC_LIBRARY")
    set(host_property IMAPSIM_TORCH_PCH_LIBRARY)
  else()
    set(host_property IMAPSIM_TORCH_PCH_EXECUTABLE)
  endif()
  get_property(host GLOBAL PROPERTY ${host_property})
  if(host)
    target_precompile_headers(${target} REUSE_FROM ${host})
  else()
    target_precompile_headers(${target} PRIVATE <torch/torch.h>)
    set_property(GLOBAL PROPERTY ${host_property} ${target})
  endif()
  target_compile_options(${target} PRIVATE -Winvalid-pch)
endfunction()

# agents/imap: the IMAP policy network, its differentiable unicycle, the training data pipeline
# and the trainer. The only folder besides agents/sampp that links LibTorch.
find_package(Torch REQUIRED)
# Imported targets are directory-scoped; make Torch's visible to the tests, apps and bench that
# link imapsim_imap, so that they need no find_package(Torch) of their own.
get_directory_property(_imap_torch_targets IMPORTED_TARGETS)
foreach(t ${_imap_torch_targets})
  set_target_properties(${t} PROPERTIES IMPORTED_GLOBAL TRUE)
endforeach()

imapsim_library(imapsim_imap
  SOURCES torch_unicycle.cc imap_model.cc fast_step.cc fast_step_local.cc rollout.cc featurize.cc dataset.cc nlls.cc trainer.cc
          model_io.cc model_file.cc scenario_dir.cc distributed.cc
  PUBLIC_DEPS imapsim_env_core ${TORCH_LIBRARIES}
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
target_compile_options(imapsim_imap PUBLIC ${TORCH_CXX_FLAGS})
imapsim_torch_pch(imapsim_imap)

# The inference-only policy step (fast_step.cc, fast_step_local.cc) calls BLAS directly (the library LibTorch uses:
# Debian's libblas.so.3 alternative, OpenBLAS) and needs OpenMP for its at::parallel_for, a
# header template that runs in parallel only in a translation unit compiled with OpenMP. Only
# that file gets -fopenmp, so no other code of the library changes how it runs.
find_package(BLAS REQUIRED)
find_package(OpenMP REQUIRED)
# (-fopenmp predefines _OPENMP, so the library's precompiled LibTorch header does not apply.)
set_source_files_properties(fast_step.cc PROPERTIES COMPILE_OPTIONS "${OpenMP_CXX_FLAGS}" SKIP_PRECOMPILE_HEADERS ON)
target_link_libraries(imapsim_imap PRIVATE ${BLAS_LIBRARIES} ${OpenMP_CXX_LIBRARIES})

target_link_libraries(imapsim_imap PRIVATE imapsim_io)

# Data-parallel training and sharded evaluation (distributed.cc) use LibTorch's c10d with its
# Gloo backend; ProcessGroupGloo.hpp needs Gloo's headers (libgloo-dev) and USE_C10D_GLOO.
find_package(Gloo REQUIRED)
set_source_files_properties(distributed.cc PROPERTIES COMPILE_DEFINITIONS USE_C10D_GLOO)
target_link_libraries(imapsim_imap PRIVATE gloo)

# The `imap` controller (imap_controller.cc): the policy in closed loop in the Env, registered with
# the controller registry. Part of this library so that everything linking the policy (the app,
# benchmarks, tests) can register it without another target.
target_sources(imapsim_imap PRIVATE imap_controller.cc)
target_link_libraries(imapsim_imap PUBLIC imapsim_agents imapsim_env)

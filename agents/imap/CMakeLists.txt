# agents/imap: the IMAP policy network, its rollout, the inference-only fast step, the IMAP
# model file, the IMAP trainer (its hooks into learning/'s loop) and the `imap` controller.
# LibTorch and the shared data pipeline come from imapsim_learning.
imapsim_library(imapsim_imap
  SOURCES imap_model.cc fast_step.cc fast_step_local.cc fast_gemm.cc fast_math.cc avx512_switch.cc rollout.cc trainer.cc model_io.cc
  PUBLIC_DEPS imapsim_learning imapsim_env_core
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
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

# The `imap` controller (imap_controller.cc): the policy in closed loop in the Env, registered with
# the controller registry; and the `imap` predictor (imap_predictor.cc), which shares its
# once-per-process model cache. Part of this library so that everything linking the policy (the app,
# benchmarks, tests) can register it without another target.
target_sources(imapsim_imap PRIVATE imap_controller.cc imap_predictor.cc)
target_link_libraries(imapsim_imap PUBLIC imapsim_agents imapsim_env)

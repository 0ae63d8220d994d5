# imapsim_bench_imap_policy: batched IMAP policy step (1, 128 and 1024 scenes x 8 agents, each
# variant, the model's step and the inference-only step of imap_policy_fast.h), map encoding and a
# 30-step candidate rollout (imap_policy_bench.cc). Needs agents/imap (LibTorch).
if(TARGET imapsim_imap)
  add_executable(imapsim_bench_imap_policy ${CMAKE_CURRENT_LIST_DIR}/imap_policy_bench.cc)
  # The inference-only step (imap_policy_fast.h) calls BLAS directly: the same library LibTorch
  # uses (Debian's libblas.so.3 alternative, OpenBLAS).
  # Its at::parallel_for is a header template that only runs in parallel in a translation unit
  # compiled with OpenMP (Debian's LibTorch uses the OpenMP backend): without -fopenmp it is serial.
  find_package(BLAS REQUIRED)
  find_package(OpenMP REQUIRED)
  target_link_libraries(imapsim_bench_imap_policy PRIVATE imapsim_imap benchmark::benchmark ${BLAS_LIBRARIES}
                        OpenMP::OpenMP_CXX)
  imapsim_target_defaults(imapsim_bench_imap_policy)
endif()

# imapsim_bench_imap_policy: batched IMAP policy step (128 scenes x 8 agents), map encoding and a
# 30-step candidate rollout (imap_policy_bench.cc). Needs agents/imap (LibTorch).
if(TARGET imapsim_imap)
  add_executable(imapsim_bench_imap_policy ${CMAKE_CURRENT_LIST_DIR}/imap_policy_bench.cc)
  target_link_libraries(imapsim_bench_imap_policy PRIVATE imapsim_imap benchmark::benchmark)
  imapsim_target_defaults(imapsim_bench_imap_policy)
endif()

# imapsim_bench_imap_policy: batched IMAP policy step (1, 128 and 1024 scenes x 8 agents, each
# variant, the model's LibTorch-op step and ImapNet::step's inference path of
# agents/imap/fast_step.h), map encoding and a 30-step candidate rollout (imap_policy_bench.cc).
add_executable(imapsim_bench_imap_policy ${CMAKE_CURRENT_LIST_DIR}/imap_policy_bench.cc)
target_link_libraries(imapsim_bench_imap_policy PRIVATE imapsim_imap benchmark::benchmark)
imapsim_target_defaults(imapsim_bench_imap_policy)

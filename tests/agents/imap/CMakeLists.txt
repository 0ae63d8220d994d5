imapsim_test(imap_model_test
  SOURCES imap_model_test.cc local_model_test.cc rollout_test.cc
  DEPS imapsim_imap)
imapsim_torch_pch(imap_model_test)
# The inference-only policy step against the torch step (its own binary: ImapNet::step's fast
# path is checked without building the other model tests).
imapsim_test(imap_fast_step_test SOURCES fast_step_test.cc fast_gemm_test.cc fast_math_test.cc DEPS imapsim_imap)
imapsim_test(imap_trainer_test SOURCES trainer_test.cc DEPS imapsim_imap)
imapsim_test(imap_model_io_test SOURCES model_io_test.cc DEPS imapsim_imap)
imapsim_test(imap_controller_test SOURCES imap_controller_test.cc DEPS imapsim_imap imapsim_io)

imapsim_test(sampp_test
  SOURCES sampp_model_test.cc sampp_trainer_test.cc
  DEPS imapsim_sampp)
imapsim_torch_pch(sampp_test)

# agents/sampp: the SAMPP* baseline (Mercat et al. 2020, single mode) and SAMPP*(plan), trained
# through the IMAP trainer's loop. Torch's imported targets come from agents/imap (global).
imapsim_library(imapsim_sampp
  SOURCES sampp_model.cc sampp.cc sampp_trainer.cc
  PUBLIC_DEPS imapsim_imap
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
imapsim_torch_pch(imapsim_sampp)

# agents/sampp: the SAMPP* baseline (Mercat et al. 2020, single mode) and SAMPP*(plan), trained
# through learning/'s training loop. Torch's imported targets come from learning/ (global); the
# model reuses IMAP's input normalisation (imap::ImapConfig), hence imapsim_imap.
imapsim_library(imapsim_sampp
  SOURCES sampp_model.cc sampp.cc sampp_trainer.cc sampp_predictor.cc
  PUBLIC_DEPS imapsim_learning imapsim_imap
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
imapsim_torch_pch(imapsim_sampp)

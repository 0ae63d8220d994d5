# Tests of learning/: the differentiable unicycle, the training windows (featurisation,
# augmentation, NLLS, reaction forcing) and the rollout losses.
imapsim_test(learning_test
  SOURCES torch_unicycle_test.cc dataset_test.cc nlls_test.cc reaction_training_test.cc losses_test.cc segment_distances_test.cc predictor_test.cc
  DEPS imapsim_learning)
imapsim_torch_pch(learning_test)

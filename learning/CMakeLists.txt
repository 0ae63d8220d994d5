# learning/: what every learned model family shares, independent of any one network: the scene
# tensors and their featurisation, the differentiable unicycle, the training windows (dataset,
# augmentation, NLLS), the model-file layout, ProcessGroup, the rollout losses, the prediction
# metrics and the training loop. It sits on env/ and LibTorch only; agents/imap, agents/sampp,
# planners/ and apps/eval build on it, so no model family has to include another to train.
find_package(Torch REQUIRED)
# Imported targets are directory-scoped; make Torch's visible to everything that links
# imapsim_learning (the model families, planners, apps, tests, bench), so that they need no
# find_package(Torch) of their own.
get_directory_property(_learning_torch_targets IMPORTED_TARGETS)
foreach(t ${_learning_torch_targets})
  set_target_properties(${t} PROPERTIES IMPORTED_GLOBAL TRUE)
endforeach()

imapsim_library(imapsim_learning
  SOURCES torch_unicycle.cc featurize.cc nlls.cc dataset.cc model_file.cc distributed.cc losses.cc
          prediction_metrics.cc predictor.cc baseline_predictors.cc segment_distances.cc training_loop.cc
  PUBLIC_DEPS imapsim_env imapsim_env_core ${TORCH_LIBRARIES}
  PRIVATE_DEPS nlohmann_json::nlohmann_json)
target_compile_options(imapsim_learning PUBLIC ${TORCH_CXX_FLAGS})
# The first static library to ask hosts the libraries' shared LibTorch PCH.
imapsim_torch_pch(imapsim_learning)

# Data-parallel training and sharded evaluation (distributed.cc) use LibTorch's c10d with its
# Gloo backend; ProcessGroupGloo.hpp needs Gloo's headers (libgloo-dev) and USE_C10D_GLOO.
find_package(Gloo REQUIRED)
set_source_files_properties(distributed.cc PROPERTIES COMPILE_DEFINITIONS USE_C10D_GLOO)
target_link_libraries(imapsim_learning PRIVATE gloo)

# plugins/learning: context encoder with spatial soft-argmax, CMP (conditional VAE), NN baseline,
# localization network, grasp perception, the yaw from a crop (libtorch). cmpflow_learning_lib is the plain library (tested and
# benchmarked on its own); the learning plugin adds the nodes. Torch is included by eight .cpp
# files only (networks, context_inputs, training, objectives, data_parallel, evaluation, inference,
# model_export): each takes ~25 s to compile.
# SHARED, not static: the learning and sampling plugins both link it, and its process-wide state
# must exist once — the lock every network is built under (make_network: torch's layers draw their
# initial values from one global generator). Linked statically into two plugins, each had its own
# lock, and a checkpoint loaded in the sampling plugin while the learning plugin seeded a training
# changed that training's initial values (the kill test caught it: docs/framework.md).
add_library(cmpflow_learning_lib SHARED
  src/context_inputs.cpp
  src/networks.cpp
  src/training.cpp
  src/objectives.cpp
  src/data_parallel.cpp
  src/evaluation.cpp
  src/inference.cpp
  src/model_export.cpp
  src/data.cpp
  src/model_weights.cpp
  src/perception_data.cpp
  src/yaw_data.cpp
  src/environment.cpp)
set_target_properties(cmpflow_learning_lib PROPERTIES POSITION_INDEPENDENT_CODE ON
                      INSTALL_RPATH "$ORIGIN")
target_include_directories(cmpflow_learning_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
# Torch's headers are third-party: SYSTEM, so -Werror applies to our code only.
target_include_directories(cmpflow_learning_lib SYSTEM PUBLIC ${TORCH_INCLUDE_DIRS})
target_link_libraries(cmpflow_learning_lib PUBLIC cmpflow_dataset ${TORCH_LIBRARIES} ${OpenCV_LIBS}
                      ${CMAKE_DL_LIBS})
cmpflow_warnings(cmpflow_learning_lib)

cmpflow_add_plugin(learning SOURCES src/nodes.cpp src/eval_nodes.cpp src/export_node.cpp
                   src/perception_eval.cpp src/yaw_nodes.cpp
                   LIBS cmpflow_learning_lib cmpflow_report)

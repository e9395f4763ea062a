# plugins/common: what the domain plugins share, as small libraries (namespace cmpflow::common),
# each linked only by those that need it:
#   cmpflow_types    lib/libcmpflow_types.so    the value types (Camera, Image, Scene, Task,
#                    Trajectory, Weights, Goal, Model, Outcome, ReachMap, Perception) and their
#                    serializers;
#                    headers cmpflow/types/*.hpp
#   cmpflow_dataset  lib/libcmpflow_dataset.so  the HDF5 dataset codec and the Dataset handle
#                    (HDF5 private), the .npz export; cmpflow/dataset/*.hpp
#   cmpflow_report   lib/libcmpflow_report.so   the report Table; cmpflow/report/*.hpp
#   cmpflow_draw     lib/libcmpflow_draw.so     text in pictures, any script (OpenCV's freetype
#                    module, DejaVu Sans); cmpflow/draw/*.hpp
#   cmpflow_policy   header-only                the Policy interface; cmpflow/policy/policy.hpp
# and a small plugin (lib/cmpflow/libcmpflow_common_types.so) that registers the types' names and
# serializers with the framework, and the node common.ExportDataset.
set(common_dir ${CMAKE_CURRENT_SOURCE_DIR})

add_library(cmpflow_types SHARED
  types/src/camera.cpp
  types/src/crop.cpp
  types/src/scene_types.cpp
  types/src/motion_types.cpp
  types/src/model_types.cpp
  types/src/outcome_types.cpp
  types/src/reach_map.cpp
  types/src/perception_types.cpp
  types/src/register.cpp)
target_include_directories(cmpflow_types PUBLIC $<BUILD_INTERFACE:${common_dir}/types/include>
                           $<INSTALL_INTERFACE:include>)
# (Installed: the include directory is the framework's; cmpflowConfig.cmake adds OpenCV's.)
target_include_directories(cmpflow_types SYSTEM PUBLIC $<BUILD_INTERFACE:${OpenCV_INCLUDE_DIRS}>)
target_link_libraries(cmpflow_types PUBLIC cmpflow_framework Eigen3::Eigen opencv_core
                      PRIVATE opencv_imgproc)  # crop.cpp: the top view's warp
cmpflow_warnings(cmpflow_types)

add_library(cmpflow_dataset SHARED dataset/src/dataset.cpp dataset/src/hdf5_io.cpp
  dataset/src/dataset_writer.cpp dataset/src/dataset_reader.cpp dataset/src/dataset_type.cpp
  dataset/src/npz.cpp dataset/src/npz_export.cpp)
target_include_directories(cmpflow_dataset PUBLIC $<BUILD_INTERFACE:${common_dir}/dataset/include>
                           $<INSTALL_INTERFACE:include>)
target_link_libraries(cmpflow_dataset PUBLIC cmpflow_types PRIVATE cmpflow_hdf5)
cmpflow_warnings(cmpflow_dataset)

add_library(cmpflow_report SHARED report/src/table.cpp)
target_include_directories(cmpflow_report PUBLIC $<BUILD_INTERFACE:${common_dir}/report/include>
                           $<INSTALL_INTERFACE:include>)
target_link_libraries(cmpflow_report PUBLIC cmpflow_framework)
cmpflow_warnings(cmpflow_report)

add_library(cmpflow_draw SHARED draw/src/text.cpp)
target_include_directories(cmpflow_draw PUBLIC ${common_dir}/draw/include)
target_include_directories(cmpflow_draw SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(cmpflow_draw PUBLIC cmpflow_framework opencv_core opencv_imgproc opencv_freetype)
target_compile_definitions(cmpflow_draw PRIVATE CMPFLOW_FONT="${CMPFLOW_FONT}")
cmpflow_warnings(cmpflow_draw)

add_library(cmpflow_policy INTERFACE)
target_include_directories(cmpflow_policy INTERFACE $<BUILD_INTERFACE:${common_dir}/policy/include>
                           $<INSTALL_INTERFACE:include>)
target_link_libraries(cmpflow_policy INTERFACE Eigen3::Eigen)

cmpflow_add_plugin(common_types SOURCES plugin/register.cpp plugin/export_dataset_node.cpp
                   LIBS cmpflow_types cmpflow_dataset cmpflow_report cmpflow_policy)

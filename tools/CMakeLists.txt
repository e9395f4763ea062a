# tools/: programs for the people working on cmpflow, built with the project, never run by CTest.
#   build/bin/primitives_make_figure     docs/img of docs/primitives.md (MCS vs trajectory solver)
#   build/bin/scene_contact_sheet        docs/img/scene_contact_sheet.png (docs/scene.md)
#   build/bin/baxter_episode_pictures    docs/img/baxter_{success,wrong,unfeasible}.png
#   build/bin/baxter_reach_map           the top-down reachability map of docs/baxter.md
# identity-check.sh compares two builds' outputs of the same graphs byte for byte.
# table2_replicates.py aggregates Table 2 over several trainings (docs/eval.md).
add_executable(primitives_make_figure pictures/primitives_figure.cpp)
target_link_libraries(primitives_make_figure PRIVATE cmpflow_primitives_lib cmpflow_draw ${OpenCV_LIBS})
target_include_directories(primitives_make_figure PRIVATE ${CMAKE_SOURCE_DIR}/tests/primitives)
target_include_directories(primitives_make_figure SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
cmpflow_warnings(primitives_make_figure)

add_executable(scene_contact_sheet pictures/scene_contact_sheet.cpp)
target_link_libraries(scene_contact_sheet PRIVATE cmpflow_scene_lib cmpflow_draw)
cmpflow_warnings(scene_contact_sheet)

add_executable(baxter_episode_pictures pictures/baxter_episode_pictures.cpp)
target_link_libraries(baxter_episode_pictures PRIVATE cmpflow_baxter_lib)
cmpflow_warnings(baxter_episode_pictures)

add_executable(baxter_reach_map pictures/baxter_reach_map.cpp)
target_link_libraries(baxter_reach_map PRIVATE cmpflow_baxter_lib opencv_core opencv_imgproc
                      opencv_imgcodecs)
target_include_directories(baxter_reach_map SYSTEM PRIVATE ${OpenCV_INCLUDE_DIRS})
cmpflow_warnings(baxter_reach_map)

# weight_variance: how much of a dataset's variance the goal explains (docs/learning.md).
add_executable(weight_variance main.cpp)
target_link_libraries(weight_variance PRIVATE cmpflow_dataset)
cmpflow_warnings(weight_variance)

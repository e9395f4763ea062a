# cll_paired: the paired difference of two models' CLL on the same demonstrations (docs/results.md).
add_executable(cll_paired main.cpp)
target_link_libraries(cll_paired PRIVATE cmpflow_framework)
cmpflow_warnings(cll_paired)

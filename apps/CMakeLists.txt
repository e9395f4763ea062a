add_subdirectory(c10d)
add_subdirectory(cll_paired)
add_subdirectory(cmpflow)
add_subdirectory(weight_variance)

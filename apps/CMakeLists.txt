add_subdirectory(cmpflow)

# cmpflow_dist_settings: the rank, world size and rendezvous address from torch.distributed's
# environment and the flags (no torch; always built).
# cmpflow_c10d: cmpflow::Communicator on PyTorch's c10d (ProcessGroupGloo over a TCPStore), the
# rendezvous checks and the heartbeat. Linked by the CLI; the framework never sees torch. The c10d
# headers need libgloo-dev, and ProcessGroupGloo.hpp declares its class only with USE_C10D_GLOO
# (and USE_DISTRIBUTED) defined. Not in a CMPFLOW_CORE_ONLY tree (the sanitizer tree has no torch).
add_library(cmpflow_dist_settings STATIC src/dist_settings.cpp)
target_include_directories(cmpflow_dist_settings PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(cmpflow_dist_settings PUBLIC cmpflow_framework)
cmpflow_warnings(cmpflow_dist_settings)

if(CMPFLOW_WITH_C10D)
  add_library(cmpflow_c10d SHARED src/rendezvous.cpp src/heartbeat.cpp src/c10d_communicator.cpp)
  target_include_directories(cmpflow_c10d PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
  target_include_directories(cmpflow_c10d SYSTEM PRIVATE ${TORCH_INCLUDE_DIRS})
  target_compile_definitions(cmpflow_c10d PRIVATE USE_C10D_GLOO USE_DISTRIBUTED)
  target_link_libraries(cmpflow_c10d PUBLIC cmpflow_framework cmpflow_dist_settings
                        PRIVATE ${TORCH_LIBRARIES})
  set_target_properties(cmpflow_c10d PROPERTIES INSTALL_RPATH "$ORIGIN")
  cmpflow_warnings(cmpflow_c10d)
  install(TARGETS cmpflow_c10d LIBRARY DESTINATION lib)
endif()

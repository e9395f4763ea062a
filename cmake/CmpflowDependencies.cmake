# All third-party dependencies, found once. Every one is a Debian 12 package (see run.sh).
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs)
# Text in pictures (plugins/common/draw): OpenCV's freetype module and the DejaVu Sans font.
if(NOT TARGET opencv_freetype)
  message(FATAL_ERROR "OpenCV's freetype module (opencv_freetype, for the pictures' text) was not "
                      "found: install Debian's libopencv-contrib-dev (./run.sh installs it)")
endif()
if(NOT TARGET opencv_videoio)
  message(FATAL_ERROR "OpenCV's videoio module (opencv_videoio, for the episodes' MP4 videos) was "
                      "not found: install Debian's libopencv-dev (./run.sh installs it)")
endif()
find_file(CMPFLOW_FONT DejaVuSans.ttf PATHS /usr/share/fonts/truetype/dejavu
          DOC "the TrueType font of the pictures' text")
if(NOT CMPFLOW_FONT)
  message(FATAL_ERROR "the font DejaVuSans.ttf (for the pictures' text) was not found in "
                      "/usr/share/fonts/truetype/dejavu: install Debian's fonts-dejavu-core "
                      "(./run.sh installs it), or configure with -DCMPFLOW_FONT=<a .ttf file>")
endif()
find_package(HDF5 REQUIRED COMPONENTS CXX)
# Bullet: the float64 build only (adds -DBT_USE_DOUBLE_PRECISION); never mix with the float build.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
pkg_check_modules(URDFDOM REQUIRED IMPORTED_TARGET urdfdom)
pkg_check_modules(OMPL REQUIRED IMPORTED_TARGET ompl)
find_package(Torch QUIET)
if(NOT Torch_FOUND)
  message(FATAL_ERROR "libtorch not found: install Debian's libtorch-dev (./run.sh installs it)")
endif()
if(CMPFLOW_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(CMPFLOW_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()

# A yaml-cpp target name that works with Debian's 0.7 config.
if(TARGET yaml-cpp::yaml-cpp)
  set(CMPFLOW_YAML_TARGET yaml-cpp::yaml-cpp)
else()
  set(CMPFLOW_YAML_TARGET yaml-cpp)
endif()
add_library(cmpflow_hdf5 INTERFACE)
target_include_directories(cmpflow_hdf5 SYSTEM INTERFACE ${HDF5_INCLUDE_DIRS})
target_link_libraries(cmpflow_hdf5 INTERFACE ${HDF5_LIBRARIES})
target_compile_definitions(cmpflow_hdf5 INTERFACE ${HDF5_DEFINITIONS})

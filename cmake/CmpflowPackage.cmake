# The Debian package: `cpack -G DEB` in the build directory writes cmpflow_<version>_amd64.deb,
# the install layout (cmake/CmpflowInstall.cmake) under /usr. One package holds both the runtime
# (programs, libraries, plugins, data, the Python package) and the development part (headers, CMake
# config, cmpflow.pc): the headers are small and a plugin author needs the runtime anyway.
# Depends: come from dpkg-shlibdeps (the runtime libraries the ELF files link, e.g. libyaml-cpp0.7,
# never the -dev packages); Suggests: names what building a plugin against the headers needs.
set(CPACK_GENERATOR DEB)
set(CPACK_PACKAGE_NAME cmpflow)
set(CPACK_PACKAGE_VERSION ${PROJECT_VERSION})
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "typed dataflow graphs with plugins (Contextual Movement Primitives on a simulated Baxter)")
set(CPACK_PACKAGE_CONTACT "cmpflow developers <cmpflow@localhost>")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)  # cmpflow_0.2.0_amd64.deb
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SUGGESTS
    "cmake, g++, pkg-config, libgtest-dev, libeigen3-dev, libopencv-dev, libhdf5-dev")
include(CPack)

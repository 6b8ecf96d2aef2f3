cmake_minimum_required(VERSION 3.20)
# C is enabled because VTK's MPI target (pulled in by PCL's config) needs it.
project(strnav VERSION 0.1.0 LANGUAGES C CXX)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(BUILD_SHARED_LIBS "Build the strnav libraries as shared libraries" ON)
option(STRNAV_BUILD_TESTS "Build the GoogleTest suites" ON)
option(STRNAV_BUILD_BENCHMARKS "Build the Google Benchmark micro-benchmarks" ON)
option(STRNAV_BUILD_ROS "Build the ROS 1 nodes (strnav_node, strnav_sim_node)" ON)
option(STRNAV_WERROR "Treat warnings in strnav's own code as errors" OFF)

include(GNUInstallDirs)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(StrnavDependencies)
include(StrnavModule)
include(StrnavSanitize)

# Installed binaries and libraries find strnav's libraries relative to themselves
# (bin/../lib and lib/../lib), so the install prefix can move.
set(CMAKE_INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")

add_subdirectory(common)
add_subdirectory(optimization)
add_subdirectory(vehicle)
add_subdirectory(planning)
add_subdirectory(estimation)
add_subdirectory(apps)
strnav_write_link_interfaces()

# The data folder (configs, maps, scenarios, the public datasets) is installed to
# share/strnav; strnav finds it beside its executable's prefix, so a build tree gets
# BUILD/share/strnav -> data/.
file(MAKE_DIRECTORY ${CMAKE_BINARY_DIR}/share)
file(CREATE_LINK ${CMAKE_SOURCE_DIR}/data ${CMAKE_BINARY_DIR}/share/strnav SYMBOLIC)
install(DIRECTORY data/ DESTINATION ${CMAKE_INSTALL_DATADIR}/strnav)

if(STRNAV_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

# ---- install: headers, libraries and a CMake package config ----------------
include(CMakePackageConfigHelpers)
install(EXPORT strnavTargets
        NAMESPACE strnav::
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/strnav)
configure_package_config_file(cmake/strnavConfig.cmake.in
        ${CMAKE_CURRENT_BINARY_DIR}/strnavConfig.cmake
        INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/strnav)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/strnavConfigVersion.cmake
        COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/strnavConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/strnavConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/strnav)

# ---- a Debian package: `cpack -G DEB` in the build folder ----------------------
# Its run-time dependencies are those of the installed binaries and libraries, found
# by dpkg-shlibdeps (strnav's own libraries are in the package itself).
set(CPACK_PACKAGE_NAME strnav)
set(CPACK_PACKAGE_VENDOR "strnav developers")
set(CPACK_PACKAGE_CONTACT "strnav developers")
set(CPACK_PACKAGE_DESCRIPTION_SUMMARY
    "Navigation for Ackermann robots: planning, MPC tracking, estimation, simulation")
set(CPACK_PACKAGING_INSTALL_PREFIX /usr)
set(CPACK_DEBIAN_FILE_NAME DEB-DEFAULT)
set(CPACK_DEBIAN_PACKAGE_SECTION science)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS ON)
set(CPACK_DEBIAN_PACKAGE_SHLIBDEPS_PRIVATE_DIRS
    "${CMAKE_BINARY_DIR}/_CPack_Packages/Linux/DEB/${CPACK_PACKAGE_NAME}-${PROJECT_VERSION}-Linux/usr/${CMAKE_INSTALL_LIBDIR}")
include(CPack)

# Finds the third-party packages strnav builds against (Debian 12 versions; see
# scripts/install-deps.sh). Heavy packages are found only by the modules that use them.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Ceres 2.1 REQUIRED)
find_package(NLopt 2.7 REQUIRED)
find_package(PkgConfig REQUIRED)
# Ipopt 3.11 ships only a pkg-config file.
pkg_check_modules(IPOPT REQUIRED IMPORTED_TARGET ipopt)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
# The CARMEN logs of the SLAM benchmark are bzip2-compressed (estimation/ reads them).
find_package(BZip2 REQUIRED)
# PCL 1.13: estimation/datasets/src/pcd_io.cc (io) and apps/bench_icp3d_pcl.cc (the PCL ICP
# and GICP of the B5 icp3d comparison) are the only files that include PCL headers;
# both link the component targets PRIVATE. PCL's config pulls VTK, whose MPI target
# needs MPI's C component found first (and the C language enabled, see CMakeLists.txt).
find_package(MPI COMPONENTS C)
find_package(PCL 1.13 REQUIRED COMPONENTS common io kdtree search registration)
if(STRNAV_BUILD_TESTS)
  find_package(GTest REQUIRED)
endif()
if(STRNAV_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
endif()
# ROS1 bags: librosbag-dev's CMake config and pkg-config files are broken on Debian 12,
# so strnav_rosbag is an INTERFACE target made from the libraries found by name and
# the include folders the ROS headers expect. Modules link it PRIVATE (only
# vehicle/sim/src/bag_recorder.cc and estimation/datasets/src/bag_reader.cc include ROS headers).
set(STRNAV_ROSBAG_LIBRARIES)
foreach(lib rosbag rosbag_storage roscpp_serialization rostime cpp_common roslz4
            console_bridge boost_filesystem)
  find_library(STRNAV_ROSBAG_${lib} NAMES ${lib} REQUIRED)
  list(APPEND STRNAV_ROSBAG_LIBRARIES ${STRNAV_ROSBAG_${lib}})
endforeach()
add_library(strnav_rosbag INTERFACE)
target_link_libraries(strnav_rosbag INTERFACE ${STRNAV_ROSBAG_LIBRARIES})
set(STRNAV_ROSBAG_INCLUDE_DIRS /usr/include)
foreach(dir pluginlib class_loader rcpputils rcutils ament_index_cpp)
  list(APPEND STRNAV_ROSBAG_INCLUDE_DIRS /usr/include/${dir})
endforeach()
target_include_directories(strnav_rosbag SYSTEM INTERFACE ${STRNAV_ROSBAG_INCLUDE_DIRS})

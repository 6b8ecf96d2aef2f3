# strnav on ROS 1 (Debian 12's roscpp 1.15 and tf2_ros, through their pkg-config files):
# strnav_node (the navigator) and strnav_sim_node (the simulator standing in for
# Gazebo). ROS headers stay in these executables and in the two conversion files of
# the libraries (vehicle/sim's bag_recorder.cc, estimation/datasets' bag_reader.cc).
pkg_check_modules(STRNAV_ROSCPP REQUIRED IMPORTED_TARGET roscpp tf2_ros)

# rosconsole's macros (ROS_INFO, ...) record __FILE__: relative to the source tree, so that
# no build machine's path is compiled into what is installed.
add_compile_options(-fmacro-prefix-map=${PROJECT_SOURCE_DIR}/=)

add_library(strnav_ros_wire STATIC ros_wire.cc ros_params.cc)
target_include_directories(strnav_ros_wire PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(strnav_ros_wire PUBLIC strnav::navigation PkgConfig::STRNAV_ROSCPP
                      strnav_rosbag fmt::fmt)
strnav_warnings(strnav_ros_wire)

add_executable(strnav_node strnav_node.cc)
target_link_libraries(strnav_node PRIVATE strnav_ros_wire strnav::datasets)
# The joint names of the wheel encoders (constants only: the simulator is not linked).
target_include_directories(strnav_node PRIVATE ${PROJECT_SOURCE_DIR}/vehicle/sim/include)
strnav_warnings(strnav_node)

add_executable(strnav_sim_node strnav_sim_node.cc)
target_link_libraries(strnav_sim_node PRIVATE strnav_ros_wire strnav_commands)
strnav_warnings(strnav_sim_node)

# Beside the strnav executable, so that the data folder resolves alike (../share/strnav).
set_target_properties(strnav_node strnav_sim_node PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                      ${PROJECT_BINARY_DIR}/apps)
# The ROS package `strnav` for roslaunch (catkin's layout): share/strnav holds
# package.xml, launch/ and configs/ (the data folder), lib/strnav the executables. The
# build tree has it in build/ros (ROS_PACKAGE_PATH=build/ros/share,
# CMAKE_PREFIX_PATH=build/ros; `make ros-sim` sets both).
set(ros_prefix ${PROJECT_BINARY_DIR}/ros)
file(MAKE_DIRECTORY ${ros_prefix}/share/strnav ${ros_prefix}/lib/strnav)
file(WRITE ${ros_prefix}/.catkin "")
configure_file(package.xml ${ros_prefix}/share/strnav/package.xml COPYONLY)
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/launch ${ros_prefix}/share/strnav/launch SYMBOLIC)
file(CREATE_LINK ${PROJECT_SOURCE_DIR}/data/configs ${ros_prefix}/share/strnav/configs SYMBOLIC)
foreach(node strnav_node strnav_sim_node)
  file(CREATE_LINK ${PROJECT_BINARY_DIR}/apps/${node} ${ros_prefix}/lib/strnav/${node} SYMBOLIC)
endforeach()

install(TARGETS strnav_node strnav_sim_node RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(FILES package.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/strnav)
install(DIRECTORY launch/ DESTINATION ${CMAKE_INSTALL_DATADIR}/strnav/launch)
install(CODE "
  set(lib \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/lib/strnav\")
  file(MAKE_DIRECTORY \"\${lib}\")
  foreach(node strnav_node strnav_sim_node)
    file(CREATE_LINK ../../${CMAKE_INSTALL_BINDIR}/\${node} \"\${lib}/\${node}\" SYMBOLIC)
  endforeach()
  # catkin's marker of a workspace, for roslaunch to look in PREFIX/lib/strnav (Debian's
  # ROS knows /usr without one).
  if(NOT \"\${CMAKE_INSTALL_PREFIX}\" STREQUAL \"/usr\")
    file(TOUCH \"\$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/.catkin\")
  endif()")

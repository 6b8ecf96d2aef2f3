# strnav on ROS 1: the wire encodings (unit tests), and missions with a rosmaster of the
# test's own on a free loopback port (tests/ros/ros_lib.sh).
strnav_add_test(ros_wire_test SOURCES ros_wire_test.cc LIBS strnav_ros_wire)
add_test(NAME ros_mission
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros_mission_test.sh ${PROJECT_BINARY_DIR}/apps
                 ${STRNAV_DATA_DIR})
set_tests_properties(ros_mission PROPERTIES ENVIRONMENT "STRNAV_DATA_DIR=${STRNAV_DATA_DIR}"
                     TIMEOUT 600 RESOURCE_LOCK ros_cpu COST 40)
# The navigator config of the simulated robot is the one `strnav demo` runs.
add_test(NAME ros_navigator_config
         COMMAND bash -c "diff <(grep -v '^#' ${STRNAV_DATA_DIR}/configs/navigator_sim.yaml) <($<TARGET_FILE:strnav_sim_node> --print-navigator-config)")
set_tests_properties(ros_navigator_config PROPERTIES ENVIRONMENT "STRNAV_DATA_DIR=${STRNAV_DATA_DIR}")
add_test(NAME ros_ekf_bag
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros_ekf_bag_test.sh ${PROJECT_BINARY_DIR}/apps
                 ${STRNAV_DATA_DIR})
set_tests_properties(ros_ekf_bag PROPERTIES TIMEOUT 300 RESOURCE_LOCK ros_cpu COST 25
                     SKIP_REGULAR_EXPRESSION "SKIPPED:")
add_test(NAME ros_faults
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros_faults_test.sh ${PROJECT_BINARY_DIR}/apps
                 ${STRNAV_DATA_DIR})
set_tests_properties(ros_faults PROPERTIES ENVIRONMENT "STRNAV_DATA_DIR=${STRNAV_DATA_DIR}"
                     TIMEOUT 600 RESOURCE_LOCK ros_cpu)
add_test(NAME ros_launch_sim
         COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/ros_launch_test.sh ${PROJECT_BINARY_DIR})
set_tests_properties(ros_launch_sim PROPERTIES TIMEOUT 300 RESOURCE_LOCK ros_cpu)

strnav_add_test(vehicle_test SOURCES ackermann_test.cc models_test.cc plant_test.cc
                world_test.cc sensors_test.cc
                scenario_test.cc simulator_test.cc tracking_test.cc tuning_test.cc
                command_limits_test.cc tracking_floor_test.cc LIBS strnav::vehicle)
# Reads bags back with rosbag::View (the only test that includes ROS headers).
strnav_add_test(vehicle_bag_test SOURCES bag_test.cc LIBS strnav::vehicle strnav_rosbag)

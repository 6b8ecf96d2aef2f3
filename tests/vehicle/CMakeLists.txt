strnav_add_test(vehicle_model_test SOURCES ackermann_test.cc models_test.cc plant_test.cc
                LIBS strnav::model)
strnav_add_test(vehicle_control_test SOURCES tracking_test.cc command_limits_test.cc
                LIBS strnav::control)
strnav_add_test(vehicle_sim_test
                SOURCES world_test.cc sensors_test.cc scenario_test.cc simulator_test.cc
                        scene_from_grid_test.cc
                LIBS strnav::sim)
strnav_add_test(vehicle_tuning_test SOURCES tuning_test.cc tracking_floor_test.cc
                LIBS strnav::tuning)
# Reads bags back with rosbag::View (the only test that includes ROS headers).
strnav_add_test(vehicle_bag_test SOURCES bag_test.cc
                LIBS strnav::sim strnav::datasets strnav_rosbag BZip2::BZip2)

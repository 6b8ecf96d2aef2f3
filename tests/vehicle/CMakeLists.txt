strnav_add_test(vehicle_test SOURCES ackermann_test.cc models_test.cc plant_test.cc
                world_test.cc sensors_test.cc
                scenario_test.cc simulator_test.cc LIBS strnav::vehicle)

strnav_add_test(planning_test SOURCES occupancy_grid_test.cc LIBS strnav::planning)

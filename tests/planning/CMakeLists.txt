strnav_add_test(planning_test
  SOURCES occupancy_grid_test.cc map_io_test.cc grid_planner_test.cc jump_point_search_test.cc
          smoothing_test.cc map_generator_test.cc
          avoidance_test.cc maneuver_test.cc polyline_test.cc
          reeds_shepp_test.cc hybrid_astar_test.cc
  LIBS strnav::planning strnav::control PNG::PNG)

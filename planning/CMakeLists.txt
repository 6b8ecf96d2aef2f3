# strnav::planning — occupancy grids and map IO, generated maps, inflation, A* and Jump
# Point Search, smoothing, references, local avoidance, Reeds-Shepp paths, Hybrid A*
# (manoeuvres). The map images' codecs (libpng, libnetpbm) stay inside image_io.cc, OpenCV
# (distance transform, drawing) inside inflation.cc and map_render.cc, yaml-cpp inside
# map_io.cc.
find_package(OpenCV 4 REQUIRED COMPONENTS core imgproc)
find_package(PNG REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(NETPBM REQUIRED IMPORTED_TARGET netpbm)
find_package(yaml-cpp REQUIRED)
strnav_add_module(planning
  SOURCES src/occupancy_grid.cc src/map_io.cc src/inflation.cc src/grid_planner.cc
          src/jump_point_search.cc src/any_angle.cc src/demo_map.cc src/map_drawing.cc src/map_generator.cc
          src/map_render.cc src/image_io.cc src/smoothing.cc src/queries.cc src/avoidance.cc src/maneuver.cc
          src/polyline.cc src/reeds_shepp.cc src/hybrid_astar.cc
          src/planning_options.cc
  PUBLIC_DEPS strnav::model strnav::optimization strnav::common Eigen3::Eigen
  PRIVATE_DEPS opencv_core opencv_imgproc PNG::PNG PkgConfig::NETPBM yaml-cpp)

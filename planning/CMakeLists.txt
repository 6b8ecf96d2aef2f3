# strnav::planning — occupancy grids and map IO, A*, smoothing, references.
strnav_add_module(planning
  SOURCES src/occupancy_grid.cc
  PUBLIC_DEPS strnav::vehicle)

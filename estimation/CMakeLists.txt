# strnav::estimation — EKF, scan matching, ICP, LIO, dataset readers, metrics.
strnav_add_module(estimation
  SOURCES src/tum_io.cc
  PUBLIC_DEPS strnav::planning Eigen3::Eigen)

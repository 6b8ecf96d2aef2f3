strnav_add_test(estimation_test
  SOURCES tum_io_test.cc carmen_test.cc metrics_test.cc mat_v5_test.cc bag_reader_test.cc
          ekf_test.cc scan_matching_test.cc scan_to_map_test.cc localizer_test.cc icp3d_test.cc
          point_cloud_io_test.cc cloud_to_grid_test.cc
  LIBS strnav::datasets strnav::sim)
# IMU preintegration and the LIO (the LIO tests record short simulated bags).
strnav_add_test(lio_test
  SOURCES imu_preintegration_test.cc lio_test.cc voxel_map_test.cc
  LIBS strnav::datasets strnav::sim Ceres::ceres)

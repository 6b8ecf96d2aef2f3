find_package(yaml-cpp REQUIRED)
# strnav::estimation — EKF, scan matching, ICP, LIO, dataset readers, metrics.
strnav_add_module(estimation
  SOURCES src/tum_io.cc src/text_lines.cc src/carmen.cc src/kitti_io.cc src/mat_v5.cc
          src/metrics.cc src/bag_reader.cc src/ekf.cc src/ekf_config.cc src/scan_matching.cc
          src/scan_to_map.cc src/grid_mapping.cc src/scan_to_map_slam.cc src/localizer.cc
          src/point_cloud_io.cc src/pcd_io.cc src/icp3d.cc src/cloud_to_grid.cc
          src/imu_preintegration.cc src/lio.cc src/lio_io.cc src/voxel_map.cc
  PUBLIC_DEPS strnav::planning Eigen3::Eigen
  # Only src/bag_reader.cc includes ROS headers, only src/pcd_io.cc PCL's.
  PRIVATE_DEPS $<BUILD_INTERFACE:strnav_rosbag> $<BUILD_INTERFACE:pcl_io> BZip2::BZip2 yaml-cpp)

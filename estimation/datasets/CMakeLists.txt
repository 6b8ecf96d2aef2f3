# strnav::datasets — the dataset readers with heavy dependencies, kept out of the
# estimators: ROS1 bags (src/bag_reader.cc is its only file that includes ROS headers,
# src/bag_structure.cc roslz4's C header for compressed chunks), point clouds (PCD by
# hand with PCL's LZF and PLY through PCL's io, in src/pcd_io.cc; VTK, CSV and KITTI .bin
# by hand), and the EKF, the LIO and the localizer run from a bag.
strnav_add_module(datasets
  SOURCES src/bag_reader.cc src/point_cloud_io.cc src/pcd_io.cc src/lio_bag.cc src/ekf_bag.cc
          src/localizer_bag.cc src/bag_structure.cc src/message_wire.cc
  PUBLIC_DEPS strnav::estimation
  PRIVATE_DEPS strnav::common $<BUILD_INTERFACE:strnav_rosbag> $<BUILD_INTERFACE:pcl_io>)

// The one message set of strnav: what a robot's sensors and estimators exchange. The
// simulator makes them, the bag reader reads them, the bag recorder writes them, and the
// EKF, the dual-layer localizer, the LIO and the navigator take them. They carry the
// content of the ROS 1 messages of the same names (sensor_msgs/Imu, nav_msgs/Odometry,
// sensor_msgs/LaserScan, sensor_msgs/PointCloud2 with a per-point time,
// sensor_msgs/NavSatFix, geometry_msgs/PoseWithCovarianceStamped, a TF transform) in SI
// units and Eigen types, with no ROS dependency.
//
// Frames follow REP-105 and REP-103 (x forward, y left, z up; base_link, odom, map).
// Covariances are the messages' row-major arrays as matrices, in the messages' units;
// an all-zero covariance means "unknown" (as in ROS).
#pragma once

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace strnav::msg {

using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// std_msgs/Header without the sequence number.
struct Header {
  double stamp_s = 0.0;  ///< when the data were measured (a scan, a sweep: its first beam)
  std::string frame_id;  ///< the frame the data are expressed in
};

/// sensor_msgs/Imu, in the IMU's frame.
struct Imu {
  Header header;
  /// false: the orientation is not measured (ROS: orientation_covariance[0] == -1).
  bool has_orientation = false;
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  ///< q_world_imu
  Eigen::Matrix3d orientation_covariance = Eigen::Matrix3d::Zero();
  Eigen::Vector3d angular_velocity_radps = Eigen::Vector3d::Zero();
  Eigen::Matrix3d angular_velocity_covariance = Eigen::Matrix3d::Zero();
  /// Specific force (gravity included: at rest with z up it reads +g on z).
  Eigen::Vector3d linear_acceleration_mps2 = Eigen::Vector3d::Zero();
  Eigen::Matrix3d linear_acceleration_covariance = Eigen::Matrix3d::Zero();
};

/// nav_msgs/Odometry: the pose of child_frame_id in header.frame_id (wheel odometry:
/// base_link in odom) and the twist in child_frame_id.
struct Odometry {
  Header header;
  std::string child_frame_id;
  Eigen::Isometry3d T_frame_child = Eigen::Isometry3d::Identity();
  Matrix6d pose_covariance = Matrix6d::Zero();  ///< (x, y, z, roll, pitch, yaw)
  Eigen::Vector3d linear_velocity_mps = Eigen::Vector3d::Zero();
  Eigen::Vector3d angular_velocity_radps = Eigen::Vector3d::Zero();
  Matrix6d twist_covariance = Matrix6d::Zero();
};

/// sensor_msgs/LaserScan: ranges_m[k] at angle_min_rad + k angle_increment_rad in the
/// scanner's frame, measured at header.stamp_s + k time_increment_s; +inf (or a range
/// outside [range_min_m, range_max_m]): no return.
struct LaserScan {
  Header header;
  double angle_min_rad = 0.0;
  double angle_max_rad = 0.0;
  double angle_increment_rad = 0.0;
  double time_increment_s = 0.0;
  double scan_time_s = 0.0;  ///< between two scans
  double range_min_m = 0.0;
  double range_max_m = 0.0;
  std::vector<float> ranges_m;
  std::vector<float> intensities;
};

/// One point of a PointCloud, in the sensor's frame at its own time.
struct CloudPoint {
  float x_m = 0.0f;
  float y_m = 0.0f;
  float z_m = 0.0f;
  float intensity = 0.0f;
  std::uint16_t ring = 0;
  float time_s = 0.0f;  ///< offset from header.stamp_s (the sweep's start)
};

/// sensor_msgs/PointCloud2 with the fields x, y, z and optionally intensity, ring and a
/// per-point time (the layout of strnav/vehicle/bag_layout.h). Absent fields read 0.
struct PointCloud {
  Header header;
  bool has_intensity = false;
  bool has_ring = false;
  bool has_time = false;
  std::vector<CloudPoint> points;  ///< all height * width points, row by row
};

/// sensor_msgs/NavSatFix.
struct GpsFix {
  Header header;
  int status = 0;   ///< NavSatStatus: -1 no fix, 0 fix, 1 SBAS, 2 GBAS
  int service = 1;  ///< NavSatStatus bit mask: 1 GPS, 2 GLONASS, 4 COMPASS, 8 GALILEO
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double altitude_m = 0.0;
  Eigen::Matrix3d position_covariance_m2 = Eigen::Matrix3d::Zero();  ///< ENU
  int position_covariance_type = 0;  ///< 0 unknown, 1 approximated, 2 diagonal, 3 known
};

/// geometry_msgs/PoseWithCovarianceStamped (and PoseStamped: covariance zero): the pose
/// of a body in header.frame_id.
struct Pose {
  Header header;
  Eigen::Isometry3d T_frame_body = Eigen::Isometry3d::Identity();
  Matrix6d covariance = Matrix6d::Zero();  ///< (x, y, z, roll, pitch, yaw)
};

/// One transform of a tf2_msgs/TFMessage: child_frame_id's pose in header.frame_id.
struct Transform {
  Header header;
  std::string child_frame_id;
  Eigen::Isometry3d T_parent_child = Eigen::Isometry3d::Identity();
};

/// The pose (x, y, yaw) in the plane z = 0, as an Isometry3d.
inline Eigen::Isometry3d PlanarPose(double x_m, double y_m, double yaw_rad) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::AngleAxisd(yaw_rad, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T.translation() = Eigen::Vector3d(x_m, y_m, 0.0);
  return T;
}

/// The heading of a pose: the angle of its x axis in the x-y plane (rad, (-pi, pi]).
inline double Yaw(const Eigen::Isometry3d& T) { return std::atan2(T(1, 0), T(0, 0)); }

}  // namespace strnav::msg

// The EKF (ekf.h) run over a recorded ROS1 bag.
#pragma once

#include <string>

#include "strnav/estimation/ekf.h"

namespace strnav::estimation {

/// Runs the filter over a bag: reads each sensor's topic (BagReader), turns the
/// messages into measurements (odometry: pose in its frame, twist in its child frame;
/// IMU: orientation, angular velocity and linear acceleration rotated from the
/// sensor's mount into base_link, gravity removed with the IMU's own orientation),
/// sorts them by header time and processes them in order; between measurements, at
/// the filter frequency, predicts alone when no measurement came for sensor_timeout.
/// Throws std::runtime_error naming the bag and topic (see BagReader).
EkfRunResult RunEkfOnBag(const std::string& bag_path, const EkfConfig& config);

}  // namespace strnav::estimation

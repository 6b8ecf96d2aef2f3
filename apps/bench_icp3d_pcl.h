// PCL's IterativeClosestPoint and GeneralizedIterativeClosestPoint behind a PCL-free
// interface, for the B5 icp3d comparison (bench_icp3d.cc). Only bench_icp3d_pcl.cc
// includes PCL headers.
#pragma once

#include <vector>

#include <Eigen/Core>

namespace strnav::app {

struct PclRegistrationSettings {
  bool gicp = false;  ///< GeneralizedIterativeClosestPoint, else ICP
  double max_correspondence_distance_m = 1.0;
  int max_iterations = 50;
  double transformation_epsilon = 1e-8;  ///< PCL's convergence on the squared update
  int correspondence_randomness = 20;    ///< GICP: neighbours for the covariances
};

struct PclRegistrationRun {
  Eigen::Matrix4d T_target_source = Eigen::Matrix4d::Identity();
  bool converged = false;
  double fitness = 0.0;  ///< PCL's getFitnessScore() (mean squared distance)
  double time_ms = 0.0;  ///< setInputSource/Target + align (the clouds already converted)
};

/// Aligns `source` to `target` from the identity.
PclRegistrationRun RunPclRegistration(const std::vector<Eigen::Vector3d>& target,
                                      const std::vector<Eigen::Vector3d>& source,
                                      const PclRegistrationSettings& settings);

}  // namespace strnav::app

#include "bench_icp3d_pcl.h"

// GCC 12 reports a false -Warray-bounds inside Eigen's umeyama (instantiated by PCL's
// point-to-point SVD estimator) with float 3-vectors; it is not in strnav's code.
#pragma GCC diagnostic ignored "-Warray-bounds"

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>

#include <chrono>

namespace strnav::app {
namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr ToPcl(const std::vector<Eigen::Vector3d>& points) {
  pcl::PointCloud<pcl::PointXYZ>::Ptr c(new pcl::PointCloud<pcl::PointXYZ>);
  c->reserve(points.size());
  for (const auto& p : points) {
    c->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                               static_cast<float>(p.z())));
  }
  return c;
}

template <typename Registration>
PclRegistrationRun Align(Registration& reg, const pcl::PointCloud<pcl::PointXYZ>::Ptr& target,
                         const pcl::PointCloud<pcl::PointXYZ>::Ptr& source,
                         const PclRegistrationSettings& s) {
  reg.setMaxCorrespondenceDistance(s.max_correspondence_distance_m);
  reg.setMaximumIterations(s.max_iterations);
  reg.setTransformationEpsilon(s.transformation_epsilon);
  pcl::PointCloud<pcl::PointXYZ> aligned;
  const auto t0 = std::chrono::steady_clock::now();
  reg.setInputTarget(target);
  reg.setInputSource(source);
  reg.align(aligned);
  const auto t1 = std::chrono::steady_clock::now();
  PclRegistrationRun run;
  run.time_ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
  run.T_target_source = reg.getFinalTransformation().template cast<double>();
  run.converged = reg.hasConverged();
  run.fitness = reg.getFitnessScore();
  return run;
}

}  // namespace

PclRegistrationRun RunPclRegistration(const std::vector<Eigen::Vector3d>& target,
                                      const std::vector<Eigen::Vector3d>& source,
                                      const PclRegistrationSettings& settings) {
  const auto t = ToPcl(target);
  const auto s = ToPcl(source);
  if (settings.gicp) {
    pcl::GeneralizedIterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> gicp;
    gicp.setCorrespondenceRandomness(settings.correspondence_randomness);
    return Align(gicp, t, s, settings);
  }
  pcl::IterativeClosestPoint<pcl::PointXYZ, pcl::PointXYZ> icp;
  return Align(icp, t, s, settings);
}

}  // namespace strnav::app

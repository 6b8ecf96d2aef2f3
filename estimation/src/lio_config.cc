// The LIO's options as a params::Schema: LoadLioOptions, ValidateLioOptions and
// `strnav config describe lio` (see lio.h).
#include <cmath>
#include <string>

#include "strnav/estimation/lio.h"

namespace strnav::estimation {

const params::Schema<LioOptions>& LioOptionsSchema() {
  using O = LioOptions;
  using params::AboveUpTo;
  using params::Between;
  static const params::Schema<O> s =
      params::Schema<O>("lio",
                        "The LiDAR-inertial odometry (`strnav eval lio --config`, "
                        "data/configs/lio_wheel.yaml). Keys not given keep their defaults.")
          .Bool("lidar_only", &O::lidar_only, "no IMU: a constant-velocity prior instead")
          .Number("min_range_m", &O::min_range_m, "m", Between(0.0, 1000.0),
                  "closer returns are dropped")
          .Number("max_range_m", &O::max_range_m, "m", AboveUpTo(0.0, 1000.0),
                  "farther returns are dropped")
          .Number("scan_voxel_m", &O::scan_voxel_m, "m", AboveUpTo(0.0, 100.0),
                  "downsampling of the points registered")
          .Number("map_voxel_m", &O::map_voxel_m, "m", AboveUpTo(0.0, 100.0),
                  "one map point per voxel")
          .Number("map_radius_m", &O::map_radius_m, "m", AboveUpTo(0.0, 1e4),
                  "the local map's crop radius round the robot")
          .Integer("map_update_every", &O::map_update_every, 1, 1000,
                   "scans between local map updates")
          .Integer("plane_neighbors", &O::plane_neighbors, 3, 1000, "the points of a plane fit")
          .Number("max_plane_distance_m", &O::max_plane_distance_m, "m", AboveUpTo(0.0, 100.0),
                  "the farthest neighbour of a plane")
          .Number("max_plane_thickness_m", &O::max_plane_thickness_m, "m", AboveUpTo(0.0, 100.0),
                  "every neighbour this close to the plane")
          .Number("min_plane_width_m", &O::min_plane_width_m, "m", Between(0.0, 100.0),
                  "RMS spread along the plane's second axis")
          .Integer("max_iterations", &O::max_iterations, 1, 1000, "re-associations per scan")
          .Integer("ceres_iterations", &O::ceres_iterations, 1, 1000,
                   "Levenberg-Marquardt iterations per re-association")
          .Enum("loss", &O::loss,
                {{RobustLoss::kCauchy, "cauchy"},
                 {RobustLoss::kHuber, "huber"},
                 {RobustLoss::kNone, "none"}},
                "the robust loss of the point-to-plane residuals")
          .Number("loss_scale_m", &O::loss_scale_m, "m", AboveUpTo(0.0, 100.0),
                  "the robust loss's scale, at point_sigma_m")
          .Number("point_sigma_m", &O::point_sigma_m, "m", AboveUpTo(0.0, 10.0),
                  "a residual's sigma (weighs the LiDAR against the IMU)")
          .Number("point_angular_sigma_rad", &O::point_angular_sigma_rad, "rad", Between(0.0, 1.0),
                  "a point's angular error: sigma = sqrt(point_sigma^2 + (a |ray x n|)^2) (0: off)")
          .Number("convergence_m", &O::convergence_m, "m", AboveUpTo(0.0, 10.0),
                  "a scan converges below this translation step")
          .Number("convergence_rad", &O::convergence_rad, "rad", AboveUpTo(0.0, 3.2),
                  "and this rotation step")
          .Integer("min_correspondences", &O::min_correspondences, 6, 10000000,
                   "fewer: the scan keeps its prediction")
          .Number("degeneracy_threshold", &O::degeneracy_threshold, "", Between(0.0, 1e12),
                  "pose directions of less LiDAR information keep the prediction (0: off)")
          .Integer("num_threads", &O::num_threads, 1, 256, "threads of the plane fits")
          .Nested("imu_noise", &O::imu_noise, ImuNoiseSchema(), "the IMU's noise")
          .Number("gravity_mps2", &O::gravity_mps2, "m/s^2", AboveUpTo(0.0, 100.0), "|g|")
          .Number("init_static_s", &O::init_static_s, "s", AboveUpTo(0.0, 60.0),
                  "the IMU's initialization window, standing still")
          .Bool("marginal_prior", &O::marginal_prior,
                "the window's prior: the last solve's marginal (else fixed sigmas)")
          .Bool("imu_tilt", &O::imu_tilt, "roll and pitch from the IMU alone")
          .Number("map_drift_rotation_sigma", &O::map_drift_rotation_sigma, "rad/sqrt(s)",
                  Between(0.0, 1.0), "marginal_prior: random walk of the carried attitude")
          .Number("prior_velocity_sigma_mps", &O::prior_velocity_sigma_mps, "m/s",
                  AboveUpTo(0.0, 100.0), "fixed prior on the previous velocity")
          .Number("prior_rotation_sigma_rad", &O::prior_rotation_sigma_rad, "rad",
                  Between(0.0, 10.0), "fixed prior on the previous attitude (0: held)")
          .Number("prior_gyro_bias_sigma", &O::prior_gyro_bias_sigma, "rad/s", AboveUpTo(0.0, 10.0),
                  "prior on the gyro bias")
          .Number("prior_accel_bias_sigma", &O::prior_accel_bias_sigma, "m/s^2",
                  AboveUpTo(0.0, 100.0), "prior on the accelerometer bias")
          .Number("wheel_speed_sigma_mps", &O::wheel_speed_sigma_mps, "m/s", Between(0.0, 100.0),
                  "the wheel-odometry factor's speed sigma (0: no wheel factor)")
          .Number("wheel_lateral_sigma_mps", &O::wheel_lateral_sigma_mps, "m/s",
                  AboveUpTo(0.0, 100.0), "the non-holonomic constraint's sigma")
          .Number("wheel_prior_velocity_sigma_mps", &O::wheel_prior_velocity_sigma_mps, "m/s",
                  AboveUpTo(0.0, 100.0), "prior_velocity_sigma_mps with the wheel factor")
          .Number("nhc_vertical_sigma_mps", &O::nhc_vertical_sigma_mps, "m/s", Between(0.0, 100.0),
                  "the vertical non-holonomic constraint without the wheels (0: off)")
          .Number("cv_prior_translation_sigma_m", &O::cv_prior_translation_sigma_m, "m",
                  AboveUpTo(0.0, 100.0), "lidar_only: the constant-velocity prior's translation")
          .Number("cv_prior_rotation_sigma_rad", &O::cv_prior_rotation_sigma_rad, "rad",
                  AboveUpTo(0.0, 10.0), "lidar_only: and its rotation")
          .Rule([](const O& o) -> std::string {
            if (!(o.max_range_m > o.min_range_m)) return "max_range_m: must be > min_range_m";
            // Without them nothing carries the tilt from scan to scan, or keeps the LiDAR
            // off it.
            if (o.imu_tilt && o.lidar_only)
              return "imu_tilt: true needs the IMU (lidar_only is set)";
            if (o.imu_tilt && !o.marginal_prior) {
              return "imu_tilt: true needs marginal_prior: true (the fixed sigmas carry no "
                     "attitude between scans)";
            }
            if (o.imu_tilt && !(o.degeneracy_threshold > 0.0)) {
              return "imu_tilt: true needs degeneracy_threshold > 0 (the LiDAR's tied copy of the "
                     "pose)";
            }
            return "";
          });
  return s;
}

void ValidateLioOptions(const LioOptions& o) { LioOptionsSchema().Validate(o); }

LioOptions LoadLioOptions(const std::string& path) { return LioOptionsSchema().Load(path); }

}  // namespace strnav::estimation

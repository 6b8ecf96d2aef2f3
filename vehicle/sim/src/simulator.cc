#include "strnav/vehicle/simulator.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "strnav/common/params.h"
#include "strnav/vehicle/bag_layout.h"

namespace strnav::vehicle {
namespace {

void CheckRate(const char* name, double rate_hz, double sim_rate_hz) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz) || rate_hz > sim_rate_hz + 1e-9) {
    throw std::invalid_argument(std::string("Simulator: ") + name +
                                ".rate_hz = " + params::Shortest(rate_hz) + " must be in (0, " +
                                std::to_string(sim_rate_hz) + "]");
  }
}

void CheckLidar(const char* name, const LidarParams& p, double sim_rate_hz) {
  if (!p.enabled) return;
  CheckRate(name, p.rate_hz, sim_rate_hz);
  const std::string n = std::string("Simulator: ") + name;
  if (!(p.resolution_rad > 0.0) || p.resolution_rad > M_PI) {
    throw std::invalid_argument(n + ".resolution_rad must be in (0, pi]");
  }
  if (!(p.fov_rad > 0.0) || p.fov_rad > 2.0 * M_PI + 1e-9) {
    throw std::invalid_argument(n + ".fov_rad must be in (0, 2 pi]");
  }
  if (p.rings < 1 || p.rings > 256) throw std::invalid_argument(n + ".rings must be in [1, 256]");
  if (!(p.min_range_m >= 0.0) || !(p.max_range_m > p.min_range_m)) {
    throw std::invalid_argument(n + ": need 0 <= min_range_m < max_range_m");
  }
}

std::unique_ptr<LidarModel> MakeLidar(const LidarParams& p, std::uint64_t seed) {
  return p.enabled ? std::make_unique<LidarModel>(p, seed) : nullptr;
}

double SimRate(double rate_hz) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz)) {
    throw std::invalid_argument("Simulator: rate_hz = " + params::Shortest(rate_hz) +
                                " must be > 0");
  }
  return rate_hz;
}

}  // namespace

PlantState Interpolate(const PlantState& a, const PlantState& b, double alpha) {
  auto lerp = [alpha](double x, double y) { return x + alpha * (y - x); };
  PlantState s;
  s.t_s = lerp(a.t_s, b.t_s);
  s.pose = {lerp(a.pose.x_m, b.pose.x_m), lerp(a.pose.y_m, b.pose.y_m),
            lerp(a.pose.yaw_rad, b.pose.yaw_rad)};
  s.v_mps = lerp(a.v_mps, b.v_mps);
  s.steer_rad = lerp(a.steer_rad, b.steer_rad);
  s.yaw_rate_radps = lerp(a.yaw_rate_radps, b.yaw_rate_radps);
  s.lateral_velocity_mps = lerp(a.lateral_velocity_mps, b.lateral_velocity_mps);
  // The plant's acceleration is the mean over its step: constant within it.
  s.accel_x_mps2 = b.accel_x_mps2;
  s.accel_y_mps2 = b.accel_y_mps2;
  return s;
}

Simulator::Simulator(const SimulatorConfig& config, Scene scene, std::uint64_t seed)
    : config_(config),
      scene_(std::move(scene)),
      seed_(seed),
      plant_(config.profile.plant, config.nominal, 1.0 / SimRate(config.rate_hz)),
      encoders_(config.sensors.encoders, SensorSeed(seed, SensorId::kEncoders)),
      odometry_(config.nominal),
      imu_(config.sensors.imu, SensorSeed(seed, SensorId::kImu)),
      gps_(config.sensors.gps, SensorSeed(seed, SensorId::kGps)) {
  const SensorSuite& s = config_.sensors;
  const double r = config_.rate_hz;
  if (s.encoders.enabled) CheckRate("encoders", s.encoders.rate_hz, r);
  if (s.imu.enabled) CheckRate("imu", s.imu.rate_hz, r);
  if (s.gps.enabled) CheckRate("gps", s.gps.rate_hz, r);
  if (s.ground_truth_rate_hz > 0.0) CheckRate("ground_truth", s.ground_truth_rate_hz, r);
  CheckLidar("lidar_2d", s.lidar_2d, r);
  CheckLidar("lidar_3d", s.lidar_3d, r);
  lidar_2d_ = MakeLidar(s.lidar_2d, SensorSeed(seed, SensorId::kLidar2d));
  lidar_3d_ = MakeLidar(s.lidar_3d, SensorSeed(seed, SensorId::kLidar3d));
  Reset({});
}

Simulator::~Simulator() = default;

void Simulator::Reset(const Pose2& start) {
  plant_.Reset(start);
  state_ = plant_.state();
  step_ = 0;
  const SensorSuite& s = config_.sensors;
  gt_ = {s.ground_truth_rate_hz, 0};
  enc_ = {s.encoders.rate_hz, 0};
  imu_s_ = {s.imu.rate_hz, 0};
  gps_s_ = {s.gps.rate_hz, 0};
  encoders_ = EncoderModel(s.encoders, SensorSeed(seed_, SensorId::kEncoders));
  odometry_.Reset();
  imu_ = ImuModel(s.imu, SensorSeed(seed_, SensorId::kImu));
  gps_ = GpsModel(s.gps, SensorSeed(seed_, SensorId::kGps));
  lidar_2d_ = MakeLidar(s.lidar_2d, SensorSeed(seed_, SensorId::kLidar2d));
  lidar_3d_ = MakeLidar(s.lidar_3d, SensorSeed(seed_, SensorId::kLidar3d));
  feedback_rng_.seed(SensorSeed(seed_, SensorId::kFeedback));
}

void Simulator::Relocate(const Pose2& pose) {
  plant_.Reset(pose);
  const double t = state_.t_s;
  state_ = plant_.state();
  state_.t_s = t;
}

Pose2 Simulator::FeedbackPose() {
  const FeedbackParams& f = config_.profile.feedback;
  Pose2 p = state_.pose;
  if (f.source == FeedbackParams::Source::kNoisyTruth) {
    std::normal_distribution<double> n;
    p.x_m += f.position_sigma_m * n(feedback_rng_);
    p.y_m += f.position_sigma_m * n(feedback_rng_);
    p.yaw_rad += f.yaw_sigma_rad * n(feedback_rng_);
  }
  return p;
}

void Simulator::Step(double cmd_v, double cmd_delta) {
  const PlantState s0 = state_;
  const double t0 = time_s(), dt = dt_s();
  plant_.Step(cmd_v, cmd_delta);
  ++step_;
  const double t1 = time_s();
  state_ = plant_.state();
  state_.t_s = t1;
  const PlantState& s1 = state_;
  const double yaw_accel = (s1.yaw_rate_radps - s0.yaw_rate_radps) / dt;

  // Calls emit(t, state at t) for each sample of `sched` in [t0, t1).
  auto due = [&](Schedule& sched, bool enabled, auto&& emit) {
    if (!enabled || sched.rate_hz <= 0.0) return;
    for (double t = sched.NextTime(); t < t1 - 1e-9; t = sched.NextTime()) {
      PlantState s = Interpolate(s0, s1, std::clamp((t - t0) / dt, 0.0, 1.0));
      s.t_s = t;
      emit(t, s);
      ++sched.next;
    }
  };
  SimulatorListener* out = listener_;
  const SensorSuite& cfg = config_.sensors;
  due(gt_, true, [&](double t, const PlantState& s) {
    if (out) out->OnGroundTruth({t, s});
  });
  due(enc_, cfg.encoders.enabled, [&](double t, const PlantState& s) {
    const EncoderMsg m = encoders_.Measure(t, s);
    const msg::Odometry o = odometry_.Update(m);
    if (out) out->OnEncoders(m, o);
  });
  due(imu_s_, cfg.imu.enabled, [&](double t, const PlantState& s) {
    const msg::Imu m = imu_.Measure(t, s, yaw_accel);
    if (out) out->OnImu(m);
  });
  due(gps_s_, cfg.gps.enabled, [&](double t, const PlantState& s) {
    const msg::GpsFix m = gps_.Measure(t, s);
    if (out) out->OnGps(m);
  });
  if (lidar_2d_) {
    lidar_2d_->Advance(scene_, t0, s0.pose, t1, s1.pose, [&](const LidarSweep& sweep) {
      if (out) out->OnScan(lidar_2d_->MakeScan(sweep, bag::kLaserFrame));
    });
  }
  if (lidar_3d_) {
    lidar_3d_->Advance(scene_, t0, s0.pose, t1, s1.pose, [&](const LidarSweep& sweep) {
      if (!out) return;
      lidar_3d_->MakeCloud(sweep, bag::kLidarFrame, &cloud_);
      out->OnCloud(cloud_, sweep.end_t_s);
    });
  }
}

}  // namespace strnav::vehicle

// The simulator: a fixed-step deterministic clock that owns the Plant (the simulated
// vehicle), the Scene and the sensor models, and hands each sensor message to a
// listener as it falls due.
//
// Clock: step n covers [n dt, (n + 1) dt), dt = 1 / rate_hz (times are computed as
// n / rate_hz, never accumulated). A sensor of rate r has its k-th sample at exactly
// k / r (k = 0, 1, ...); the sample is made during the step whose interval holds it,
// from the true state interpolated linearly between the step's start and end. Rates
// that divide rate_hz (200 Hz sim: 200, 100, 50, 40, 20, 10, 5 Hz ...) fall on step
// boundaries and use the state there exactly; other rates (e.g. 30 Hz) are still
// stamped at exact multiples of 1 / r, with the interpolated state. The LiDARs do
// the same per column (see LidarModel).
//
// Commands: Step(v, delta) applies the command over the step (through the plant's
// actuators); a controller running at its own rate calls Step as often as it wants
// between its updates, reading time_s() and the messages it received.
//
// Same config, scene and seed: the same messages, bit for bit.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <random>

#include "strnav/vehicle/ackermann.h"
#include "strnav/vehicle/plant.h"
#include "strnav/vehicle/sensors.h"
#include "strnav/vehicle/world.h"

namespace strnav::vehicle {

struct SimulatorConfig {
  double rate_hz = 200.0;  ///< the fixed step; every sensor rate must be <= this
  Profile profile = IdealProfile();
  AckermannParams nominal;  ///< the controller's vehicle (the plant may differ: profile)
  SensorSuite sensors;
};

/// Receives the messages (in the frames of bag_layout.h). Called from inside
/// Simulator::Step, in the order ground truth, encoders (+ the wheel odometry), IMU,
/// GPS, 2D scan, 3D cloud; messages of one kind come in time order. References are
/// valid during the call only.
class SimulatorListener {
 public:
  virtual ~SimulatorListener() = default;
  virtual void OnGroundTruth(const GroundTruthMsg&) {}
  virtual void OnEncoders(const EncoderMsg&, const msg::Odometry&) {}
  virtual void OnImu(const msg::Imu&) {}
  virtual void OnGps(const msg::GpsFix&) {}
  virtual void OnScan(const msg::LaserScan&) {}
  /// A 3D sweep (stamped at its first column), delivered when its last column has
  /// been measured, at complete_s.
  virtual void OnCloud(const msg::PointCloud&, double /*complete_s*/) {}
};

class Simulator {
 public:
  /// Throws std::invalid_argument naming the bad field (a rate <= 0 or above rate_hz,
  /// a LiDAR with no columns, ...).
  Simulator(const SimulatorConfig& config, Scene scene, std::uint64_t seed);
  ~Simulator();

  /// Puts the vehicle at rest at `start` (world frame), the clock at 0 and every
  /// sensor at its first sample; the odom frame is the base pose at time 0.
  void Reset(const Pose2& start);
  /// Moves the vehicle to `pose` and stops it there (a kidnapping: the robot carried
  /// off). The clock and the sensors go on; the wheel odometry does not see the move.
  void Relocate(const Pose2& pose);
  /// Not owned; nullptr: messages are made and dropped.
  void set_listener(SimulatorListener* listener) { listener_ = listener; }
  /// Advances one step with the command (v, delta) and delivers the messages due.
  void Step(double cmd_v_mps, double cmd_delta_rad);

  double time_s() const { return static_cast<double>(step_) / config_.rate_hz; }
  std::int64_t step_index() const { return step_; }
  double dt_s() const { return 1.0 / config_.rate_hz; }
  /// The true state at time_s().
  const PlantState& state() const { return state_; }
  const Scene& scene() const { return scene_; }
  /// Moving obstacles added or re-aimed while the simulation runs (Scene::AddAgent,
  /// Scene::SetAgentMotion; times are the simulator's clock): the sensors see them
  /// from the next step on.
  int AddAgent(const MovingObstacle& agent) { return scene_.AddAgent(agent); }
  void SetAgentMotion(int id, const AgentMotion& motion) { scene_.SetAgentMotion(id, motion); }
  const SimulatorConfig& config() const { return config_; }
  /// The pose the profile lets a controller see (FeedbackParams): the truth, or the
  /// truth with Gaussian noise from its own seeded stream.
  Pose2 FeedbackPose();

 private:
  struct Schedule {  // a periodic sensor's next sample
    double rate_hz = 0.0;
    std::int64_t next = 0;
    double NextTime() const { return static_cast<double>(next) / rate_hz; }
  };
  SimulatorConfig config_;
  Scene scene_;
  std::uint64_t seed_;
  Plant plant_;
  PlantState state_;
  std::int64_t step_ = 0;
  SimulatorListener* listener_ = nullptr;
  EncoderModel encoders_;
  WheelOdometry odometry_;
  ImuModel imu_;
  GpsModel gps_;
  std::unique_ptr<LidarModel> lidar_2d_, lidar_3d_;
  Schedule gt_, enc_, imu_s_, gps_s_;
  msg::PointCloud cloud_;
  std::mt19937_64 feedback_rng_;
};

/// The state a fraction alpha in [0, 1] of the way from a to b (every field linear;
/// yaw is unwrapped, so this is the shorter turn for small steps).
PlantState Interpolate(const PlantState& a, const PlantState& b, double alpha);

}  // namespace strnav::vehicle

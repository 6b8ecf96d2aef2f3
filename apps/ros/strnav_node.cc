// strnav_node: the navigator (strnav/navigation/navigator.h) as a ROS 1 node. Topics,
// frames and parameters: docs/ros.md. It drives the goals it is given on the map it is
// given from wheel odometry, an IMU and a 2D LiDAR (the dual-layer localizer), or from
// a pose another localization publishes, and publishes the command, the map -> odom
// transform (REP-105), the pose, the plan, the reference, the tick records and
// diagnostics.
//
// The control loop runs at the vehicle's control rate on ROS time: the wall clock, or
// /clock with use_sim_time. Stale or bad inputs (no scan or odometry for stale_after_s,
// a non-finite value, time going backwards, a missing mount in TF) stop the robot with
// a warning; it drives on when they are good again.
#include <sys/resource.h>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/PoseWithCovarianceStamped.h>
#include <geometry_msgs/Twist.h>
#include <nav_msgs/OccupancyGrid.h>
#include <nav_msgs/Path.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <sensor_msgs/JointState.h>
#include <std_msgs/Float64.h>
#include <tf2_msgs/TFMessage.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_broadcaster.h>
#include <tf2_ros/transform_listener.h>

#include <fmt/format.h>

#include "ros_params.h"
#include "ros_wire.h"
#include "strnav/estimation/ekf.h"
#include "strnav/estimation/ros_messages.h"
#include "strnav/estimation/tum_io.h"
#include "strnav/planning/map_io.h"
#include "strnav/vehicle/bag_layout.h"

namespace strnav::ros_node {
namespace {

// Control inputs go out at once: TCP_NODELAY (Nagle's algorithm with delayed ACKs held
// small messages for tens of milliseconds).
ros::TransportHints NoDelay() { return ros::TransportHints().tcpNoDelay(); }

using Eigen::Vector2d;

// The node's own parameters (beside the navigator's config).
struct NodeParams {
  std::string map_frame = "map", odom_frame = "odom", base_frame = "base_link";
  // The frames of the scans and of the IMU messages (their mounts are looked up in TF).
  std::string laser_frame = vehicle::bag::kLaserFrame, imu_frame = vehicle::bag::kImuFrame;
  std::string map_yaml;  // empty: the latched /map topic
  double stale_after_s = 0.5;
  // The quiet time that ends a tick's intake of messages (a delay of the command).
  double input_settle_s = 0.0005;
  bool publish_odom_tf = false;  // odom -> base_link from the localizer's own EKF
  std::string speed_joint = vehicle::bag::kSpeedJoint, steer_joint = vehicle::bag::kSteerJoint;
};

// One input's health: when it last came (ROS time), how many were refused and why.
struct InputHealth {
  explicit InputHealth(const char* n) : name(n) {}
  const char* name;
  double last_s = -1.0;
  long received = 0, refused = 0;
  std::string last_problem;
  double last_warn_wall_s = -1e18;
  // Arrival (wall clock) of the messages taken since the last command, and the delays
  // from an arrival to the command that followed it (the last 10000).
  std::vector<double> arrivals_wall_s;
  std::deque<double> latency_s;
  void Commanded(double wall) {
    for (double a : arrivals_wall_s) latency_s.push_back(wall - a);
    arrivals_wall_s.clear();
    while (latency_s.size() > 10000) latency_s.pop_front();
  }
  /// No message for `after` s: since the last one, or since `since` (the first tick)
  /// before any came.
  bool Stale(double now, double after, double since) const {
    return now - (last_s < 0.0 ? since : last_s) > after;
  }
};

std::string PoseText(const vehicle::Pose2& p) {
  std::ostringstream s;
  s.precision(3);
  s << std::fixed << '(' << p.x_m << ", " << p.y_m << ", " << p.yaw_rad << ')';
  return s.str();
}

double Median(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  const size_t k = std::min(v.size() - 1, static_cast<size_t>(p * static_cast<double>(v.size())));
  std::nth_element(v.begin(), v.begin() + static_cast<long>(k), v.end());
  return v[k];
}

class NavigatorNode {
 public:
  NavigatorNode(ros::NodeHandle nh, ros::NodeHandle pnh)
      : nh_(nh), pnh_(pnh), tf_buffer_(ros::Duration(30.0)), tf_listener_(tf_buffer_) {
    config_ = LoadNavigatorParams(pnh_);
    NodeParams& p = params_;
    pnh_.param("map_frame", p.map_frame, p.map_frame);
    pnh_.param("odom_frame", p.odom_frame, p.odom_frame);
    pnh_.param("base_frame", p.base_frame, p.base_frame);
    pnh_.param("laser_frame", p.laser_frame, p.laser_frame);
    pnh_.param("imu_frame", p.imu_frame, p.imu_frame);
    pnh_.param("map_yaml", p.map_yaml, p.map_yaml);
    p.stale_after_s = NumberParam(pnh_, "stale_after_s", p.stale_after_s, 0.05, 60.0, "s");
    p.input_settle_s = NumberParam(pnh_, "input_settle_s", p.input_settle_s, 0.0, 0.01, "s");
    pnh_.param("publish_odom_tf", p.publish_odom_tf, p.publish_odom_tf);
    goals_ = PointListParam(pnh_, "goals");
    if (const auto start = PoseParam(pnh_, "initial_pose")) start_ = *start;
    pnh_.setParam("effective_config", navigation::NavigatorConfigSchema().Yaml(config_));

    cmd_pub_ = nh_.advertise<geometry_msgs::Twist>("cmd_vel", 10);
    steer_pub_ = nh_.advertise<std_msgs::Float64>("cmd_steering_angle", 10);
    pose_pub_ = pnh_.advertise<geometry_msgs::PoseWithCovarianceStamped>("pose", 10);
    plan_pub_ = pnh_.advertise<nav_msgs::Path>("plan", 2, true);
    reference_pub_ = pnh_.advertise<nav_msgs::Path>("reference", 2, true);
    maneuver_pub_ = pnh_.advertise<nav_msgs::Path>("maneuver", 2, true);
    detour_pub_ = pnh_.advertise<nav_msgs::Path>("detour", 2, true);
    tick_pub_ = pnh_.advertise<diagnostic_msgs::DiagnosticArray>("tick", 50);
    diag_pub_ = nh_.advertise<diagnostic_msgs::DiagnosticArray>("/diagnostics", 10);

    subs_.push_back(nh_.subscribe("odom", 50, &NavigatorNode::OnOdometry, this, NoDelay()));
    subs_.push_back(nh_.subscribe("imu/data", 200, &NavigatorNode::OnImu, this, NoDelay()));
    subs_.push_back(nh_.subscribe("scan", 5, &NavigatorNode::OnScan, this, NoDelay()));
    subs_.push_back(
        nh_.subscribe("wheel/encoders", 50, &NavigatorNode::OnEncoders, this, NoDelay()));
    subs_.push_back(nh_.subscribe("obstacles", 5, &NavigatorNode::OnObstacles, this, NoDelay()));
    subs_.push_back(
        nh_.subscribe("move_base_simple/goal", 5, &NavigatorNode::OnGoal, this, NoDelay()));
    subs_.push_back(
        nh_.subscribe("initialpose", 2, &NavigatorNode::OnInitialPose, this, NoDelay()));
    if (config_.pose_source == navigation::PoseSource::kExternal)
      subs_.push_back(
          nh_.subscribe("external_pose", 20, &NavigatorNode::OnExternalPose, this, NoDelay()));
    if (params_.map_yaml.empty()) {
      subs_.push_back(nh_.subscribe("map", 1, &NavigatorNode::OnMap, this, NoDelay()));
    } else {
      SetMap(planning::LoadRosMap(params_.map_yaml), params_.map_yaml);
    }
    ROS_INFO(
        "strnav_node: %s pose, control at %.0f Hz, cruise %.2f m/s, %zu goal(s) from "
        "~goals",
        config_.pose_source == navigation::PoseSource::kLocalizer ? "localizer" : "external",
        config_.vehicle.control_rate_hz, config_.speed_mps, goals_.size());
  }

  // Takes the messages still arriving (published before the tick, read from another
  // connection after the clock) until none comes for input_settle_s, at most 10 of those.
  void Settle(ros::CallbackQueue* queue, std::chrono::steady_clock::time_point wall0) {
    if (params_.input_settle_s <= 0.0) return;
    const ros::WallDuration wait(params_.input_settle_s);
    while (queue->callOne(wait) == ros::CallbackQueue::Called) {
      if (std::chrono::steady_clock::now() - wall0 >
          std::chrono::duration<double>(10.0 * params_.input_settle_s))
        break;
    }
  }

  int Run() {
    const double period = 1.0 / config_.vehicle.control_rate_hz;
    ros::CallbackQueue* queue = ros::getGlobalCallbackQueue();
    double next = -1.0, last_diag = -1e18;
    while (ros::ok()) {
      queue->callAvailable(ros::WallDuration(0.001));
      const ros::Time now_t = ros::Time::now();
      const double now = now_t.toSec();
      if (now <= 0.0) continue;  // use_sim_time and no /clock yet
      if (last_now_ >= 0.0 && now < last_now_) {
        ROS_WARN(
            "strnav_node: time went backwards (%.3f s -> %.3f s): the navigator starts "
            "again from its pose",
            last_now_, now);
        ++time_jumps_;
        Restart();
        origin_ = ros::Time();
        first_tick_s_ = -1.0;
        for (InputHealth* h : {&odom_, &imu_, &scan_, &encoders_, &external_, &obstacles_})
          h->last_s = -1.0;
        next = -1.0;
      }
      last_now_ = now;
      if (next < 0.0) next = now;
      if (now + 1e-4 < next) continue;
      const auto wall0 = std::chrono::steady_clock::now();
      Settle(queue, wall0);
      Tick(now_t);
      const double busy =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      tick_busy_s_.push_back(busy);
      if (tick_busy_s_.size() > 3000) tick_busy_s_.pop_front();
      next += period;
      if (busy > period) ++overruns_;
      if (now - next > period) {  // fell behind by more than a tick: skip the missed ones
        missed_ticks_ += static_cast<long>((now - next) / period);
        next = now + period;
      }
      if (now - last_diag >= 1.0) {
        PublishDiagnostics(now_t);
        last_diag = now;
      }
    }
    WriteStats();
    return 0;
  }

  // At exit: the run's figures on rosout and, with ~stats_json, as JSON.
  void WriteStats() {
    std::string path;
    pnh_.param("stats_json", path, path);
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    const double cpu_s = static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
                         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
    const double wall_s = ros::WallTime::now().toSec() - start_wall_s_;
    auto stats = [](const std::deque<double>& d) {
      const std::vector<double> v(d.begin(), d.end());
      return fmt::format("{{\"count\": {}, \"median_s\": {:.9f}, \"p99_s\": {:.9f}}}", v.size(),
                         Median(v, 0.5), Median(v, 0.99));
    };
    const std::vector<double> busy(tick_busy_s_.begin(), tick_busy_s_.end());
    const std::string json = fmt::format(
        "{{\"ticks\": {}, \"deadline_overruns\": {}, \"missed_ticks\": {}, \"holds\": {}, "
        "\"time_jumps\": {}, \"wall_s\": {:.3f}, \"cpu_s\": {:.3f}, \"tick_wall_median_s\": "
        "{:.9f}, \"tick_wall_p99_s\": {:.9f}, \"odometry_to_command\": {}, "
        "\"scan_to_command\": {}, \"refused\": {}}}\n",
        ticks_, overruns_, missed_ticks_, holds_, time_jumps_, wall_s, cpu_s, Median(busy, 0.5),
        Median(busy, 0.99), stats(odom_.latency_s), stats(scan_.latency_s),
        odom_.refused + imu_.refused + scan_.refused + encoders_.refused + external_.refused +
            obstacles_.refused);
    ROS_INFO("strnav_node: %s", json.c_str());
    if (path.empty()) return;
    std::FILE* f = std::fopen(path.c_str(), "w");
    if (f == nullptr) {
      ROS_ERROR("strnav_node: cannot write %s", path.c_str());
      return;
    }
    std::fputs(json.c_str(), f);
    std::fclose(f);
  }

 private:
  ros::NodeHandle nh_, pnh_;
  navigation::NavigatorConfig config_;
  NodeParams params_;
  tf2_ros::Buffer tf_buffer_;
  tf2_ros::TransformListener tf_listener_;
  tf2_ros::TransformBroadcaster tf_broadcaster_;
  ros::Publisher cmd_pub_, steer_pub_, pose_pub_, plan_pub_, reference_pub_, maneuver_pub_,
      detour_pub_, tick_pub_, diag_pub_;
  std::vector<ros::Subscriber> subs_;

  std::unique_ptr<navigation::NavigationMap> map_;
  std::unique_ptr<navigation::Navigator> nav_;
  std::vector<Vector2d> goals_;
  std::optional<vehicle::Pose2> start_, external_pose_;
  std::optional<opt::SE2> T_base_laser_;
  std::optional<Eigen::Quaterniond> q_base_imu_;
  double first_tick_s_ = -1.0;  // ROS time of the first tick
  // The navigator's times are seconds from origin_ (an integer second of ROS time): an
  // absolute time of 1e9 s and more kept in a double would lose 1e-7 s.
  ros::Time origin_;
  double Rel(const ros::Time& t) {
    if (origin_.isZero()) origin_ = ros::Time(t.sec, 0);
    return (t - origin_).toSec();
  }
  // The latest wheel odometry's pose (odom -> base) for map -> odom.
  std::optional<opt::SE2> T_odom_base_;
  double speed_mps_ = 0.0, steer_rad_ = 0.0;
  bool have_encoders_ = false;
  vehicle::Pose2 pose_;
  long published_revision_ = -1;
  double last_now_ = -1.0;
  InputHealth odom_{"odometry"}, imu_{"imu"}, scan_{"scan"}, encoders_{"encoders"},
      external_{"external_pose"}, obstacles_{"obstacles"};
  std::string hold_reason_;  // non-empty: the robot is held (stopped) for this reason
  long overruns_ = 0, missed_ticks_ = 0, holds_ = 0, time_jumps_ = 0, ticks_ = 0;
  std::deque<double> tick_busy_s_;
  const double start_wall_s_ = ros::WallTime::now().toSec();
  std::vector<double> solve_s_;

  // ---- inputs -------------------------------------------------------------------

  // Refuses a message: counted, and warned (per input at most once a second, unless the
  // problem is another one).
  bool Refuse(InputHealth* h, const std::string& problem) {
    ++h->refused;
    const double wall = ros::WallTime::now().toSec();
    if (problem != h->last_problem || wall - h->last_warn_wall_s >= 1.0) {
      ROS_WARN("strnav_node: %s message refused: %s (%ld refused so far)", h->name, problem.c_str(),
               h->refused);
      h->last_warn_wall_s = wall;
    }
    h->last_problem = problem;
    return true;
  }
  // A stamp more than stale_after_s from now (late, or ahead of the clock) is refused.
  bool BadStamp(InputHealth* h, double stamp) {
    const double now = Rel(ros::Time::now());
    if (!std::isfinite(stamp)) return Refuse(h, "no stamp");
    if (std::abs(stamp - now) > params_.stale_after_s) {
      return Refuse(h, fmt::format("stamped {:+.3f} s from now (more than stale_after_s {} s)",
                                   stamp - now, params_.stale_after_s));
    }
    return false;
  }
  // A message converted, its stamp made relative to origin_ and checked; nullopt (refused,
  // counted) for no stamp or one off by more than stale_after_s.
  template <typename Ros, typename Convert>
  auto Take(InputHealth* h, const Ros& m, Convert convert) -> std::optional<decltype(convert(m))> {
    if (m.header.stamp.isZero()) {
      Refuse(h, "no stamp");
      return std::nullopt;
    }
    auto out = convert(m);
    out.header.stamp_s = Rel(m.header.stamp);
    if (BadStamp(h, out.header.stamp_s)) return std::nullopt;
    return out;
  }

  void Accept(InputHealth* h) {
    ++h->received;
    h->last_s = ros::Time::now().toSec();
    h->arrivals_wall_s.push_back(ros::WallTime::now().toSec());
  }

  void OnOdometry(const nav_msgs::Odometry& m) {
    std::optional<msg::Odometry> in = Take(&odom_, m, estimation::ros_in::Odometry);
    if (!in) return;
    const msg::Odometry& o = *in;
    if (!o.T_frame_child.matrix().allFinite() || !o.linear_velocity_mps.allFinite() ||
        !o.angular_velocity_radps.allFinite())
      return void(Refuse(&odom_, "a non-finite pose or twist"));
    if (o.linear_velocity_mps.norm() > 100.0 || o.angular_velocity_radps.norm() > 100.0)
      return void(Refuse(&odom_, "a twist beyond 100 m/s or 100 rad/s"));
    Accept(&odom_);
    T_odom_base_ = opt::SE2(o.T_frame_child.translation().x(), o.T_frame_child.translation().y(),
                            msg::Yaw(o.T_frame_child));
    if (!have_encoders_) speed_mps_ = o.linear_velocity_mps.x();
    if (nav_) nav_->AddOdometry(o);
  }

  void OnImu(const sensor_msgs::Imu& m) {
    std::optional<msg::Imu> in = Take(&imu_, m, estimation::ros_in::Imu);
    if (!in) return;
    const msg::Imu& i = *in;
    if (!i.angular_velocity_radps.allFinite() || !i.linear_acceleration_mps2.allFinite() ||
        i.angular_velocity_radps.norm() > 100.0 || i.linear_acceleration_mps2.norm() > 1000.0)
      return void(Refuse(&imu_,
                         "an angular rate or acceleration that is not finite or beyond "
                         "100 rad/s, 1000 m/s^2"));
    if (i.header.frame_id != params_.imu_frame)
      return void(Refuse(&imu_, "in frame '" + i.header.frame_id + "', not ~imu_frame '" +
                                    params_.imu_frame + "'"));
    if (!q_base_imu_) return;  // its mount is not known yet (LookUpMounts)
    Accept(&imu_);
    if (nav_) nav_->AddImu(i);
  }

  void OnScan(const sensor_msgs::LaserScan& m) {
    std::optional<msg::LaserScan> in = Take(&scan_, m, estimation::ros_in::Scan);
    if (!in) return;
    msg::LaserScan& s = *in;
    for (double v : {s.angle_min_rad, s.angle_max_rad, s.angle_increment_rad, s.time_increment_s,
                     s.range_min_m, s.range_max_m}) {
      if (!std::isfinite(v)) return void(Refuse(&scan_, "a non-finite angle, time or range limit"));
    }
    if (s.ranges_m.empty() || s.ranges_m.size() > 100000 || s.angle_increment_rad == 0.0)
      return void(Refuse(&scan_, "no ranges, more than 100000, or a zero angle increment"));
    for (float& r : s.ranges_m) {
      if (std::isnan(r)) r = INFINITY;  // no return, as some drivers say it
    }
    if (s.header.frame_id != params_.laser_frame)
      return void(Refuse(&scan_, "in frame '" + s.header.frame_id + "', not ~laser_frame '" +
                                     params_.laser_frame + "'"));
    if (!T_base_laser_) return;
    Accept(&scan_);
    if (nav_) nav_->AddScan(s);
  }

  void OnEncoders(const sensor_msgs::JointState& m) {
    double speed = NAN, steer = NAN;
    for (size_t k = 0; k < m.name.size(); ++k) {
      if (m.name[k] == params_.speed_joint && k < m.velocity.size()) speed = m.velocity[k];
      if (m.name[k] == params_.steer_joint && k < m.position.size()) steer = m.position[k];
    }
    if (!std::isfinite(speed) || !std::isfinite(steer) || std::abs(speed) > 100.0 ||
        std::abs(steer) > M_PI)
      return void(Refuse(&encoders_, "no finite speed (" + params_.speed_joint + ") or steering (" +
                                         params_.steer_joint + ") within range"));
    Accept(&encoders_);
    have_encoders_ = true;
    speed_mps_ = speed;
    steer_rad_ = steer;
  }

  void OnObstacles(const sensor_msgs::PointCloud2& m) {
    try {
      std::vector<navigation::Obstacle> obstacles = ObstaclesFromRos(m);
      Accept(&obstacles_);
      if (nav_) nav_->SetObstacles(std::move(obstacles));
    } catch (const std::exception& e) {
      Refuse(&obstacles_, e.what());
    }
  }

  void OnExternalPose(const nav_msgs::Odometry& m) {
    std::optional<msg::Odometry> in = Take(&external_, m, estimation::ros_in::Odometry);
    if (!in) return;
    const msg::Odometry& o = *in;
    if (!o.T_frame_child.matrix().allFinite()) return void(Refuse(&external_, "a non-finite pose"));
    Accept(&external_);
    external_pose_ = vehicle::Pose2{o.T_frame_child.translation().x(),
                                    o.T_frame_child.translation().y(), msg::Yaw(o.T_frame_child)};
  }

  void OnGoal(const geometry_msgs::PoseStamped& m) {
    const Vector2d g(m.pose.position.x, m.pose.position.y);
    if (!g.allFinite()) {
      ROS_WARN("strnav_node: goal refused: not finite");
      return;
    }
    if (!m.header.frame_id.empty() && m.header.frame_id != params_.map_frame) {
      ROS_WARN("strnav_node: goal refused: in frame '%s', expected '%s'", m.header.frame_id.c_str(),
               params_.map_frame.c_str());
      return;
    }
    ROS_INFO("strnav_node: new goal (%.2f, %.2f)", g.x(), g.y());
    goals_ = {g};
    if (nav_) nav_->SetGoals(goals_);
  }

  void OnInitialPose(const geometry_msgs::PoseWithCovarianceStamped& m) {
    const msg::Pose p = estimation::ros_in::Pose(m);
    if (!p.T_frame_body.matrix().allFinite()) {
      ROS_WARN("strnav_node: initial pose refused: not finite");
      return;
    }
    start_ = vehicle::Pose2{p.T_frame_body.translation().x(), p.T_frame_body.translation().y(),
                            msg::Yaw(p.T_frame_body)};
    ROS_INFO("strnav_node: initial pose %s", PoseText(*start_).c_str());
    nav_.reset();  // made again from the new pose at the next tick
  }

  void OnMap(const nav_msgs::OccupancyGrid& m) {
    try {
      SetMap(FromRos(m), "/map");
    } catch (const std::exception& e) {
      ROS_ERROR("strnav_node: map refused: %s", e.what());
    }
  }

  void SetMap(planning::OccupancyGrid grid, const std::string& from) {
    map_ = std::make_unique<navigation::NavigationMap>(
        std::move(grid), config_.vehicle.half_width_m + config_.margin_m);
    nav_.reset();
    ROS_INFO("strnav_node: map %d x %d cells at %.3f m from %s", map_->raw().width(),
             map_->raw().height(), map_->raw().resolution_m(), from.c_str());
  }

  // The mounts of the laser and the IMU (base_link -> their frames), once.
  bool LookUpMounts() {
    auto lookup = [&](const std::string& frame) -> std::optional<Eigen::Isometry3d> {
      try {
        const auto t = tf_buffer_.lookupTransform(params_.base_frame, frame, ros::Time(0));
        msg::Transform m = estimation::ros_in::Transform(t);
        return m.T_parent_child;
      } catch (const std::exception& e) {
        ROS_WARN_THROTTLE(2.0, "strnav_node: no transform %s -> %s in TF yet (%s): holding",
                          params_.base_frame.c_str(), frame.c_str(), e.what());
        return std::nullopt;
      }
    };
    if (!T_base_laser_) {
      if (const auto T = lookup(params_.laser_frame))
        T_base_laser_ = opt::SE2(T->translation().x(), T->translation().y(), msg::Yaw(*T));
    }
    if (!q_base_imu_) {
      if (const auto T = lookup(params_.imu_frame)) q_base_imu_ = Eigen::Quaterniond(T->linear());
    }
    return T_base_laser_ && q_base_imu_;
  }

  // ---- the tick -----------------------------------------------------------------

  // Why the navigator cannot drive now ("" when it can).
  std::string HoldReason(double now) {
    if (!map_) return "no map yet";
    if (config_.pose_source == navigation::PoseSource::kExternal) {
      if (external_.Stale(now, params_.stale_after_s, first_tick_s_)) return "no external pose";
    } else {
      if (!LookUpMounts()) return "the laser's or the IMU's mount is not in TF";
      if (odom_.Stale(now, params_.stale_after_s, first_tick_s_)) return "odometry is stale";
      if (scan_.Stale(now, params_.stale_after_s, first_tick_s_)) return "the scan is stale";
    }
    if (!start_ && !external_pose_) return "no initial pose (~initial_pose or /initialpose)";
    return "";
  }

  void Restart() {
    if (nav_) start_ = pose_;
    nav_.reset();
  }

  void MakeNavigator() {
    navigation::NavigatorConfig c = config_;
    if (T_base_laser_) c.T_base_laser = *T_base_laser_;
    if (q_base_imu_) c.q_base_imu = *q_base_imu_;
    const vehicle::Pose2 start = start_ ? *start_ : *external_pose_;
    nav_ = std::make_unique<navigation::Navigator>(c, *map_, start);
    nav_->SetGoals(goals_);
    pose_ = start;
    published_revision_ = -1;
    ROS_INFO("strnav_node: navigating from %s, %zu goal(s)", PoseText(start).c_str(),
             goals_.size());
  }

  void Tick(const ros::Time& stamp) {
    const double now = stamp.toSec();
    if (first_tick_s_ < 0.0) first_tick_s_ = now;
    ++ticks_;
    const std::string hold = HoldReason(now);
    TickRecord record;
    record.stamp = stamp;
    record.reference_revision = published_revision_;
    if (hold.empty() && !nav_) {
      try {
        MakeNavigator();
      } catch (const std::exception& e) {
        ROS_ERROR_THROTTLE(5.0, "strnav_node: cannot start the navigator: %s", e.what());
      }
    }
    if (!hold.empty() || !nav_) {
      if (hold != hold_reason_) {
        ROS_WARN("strnav_node: stopping: %s", hold.empty() ? "no navigator" : hold.c_str());
        ++holds_;
      }
      hold_reason_ = hold.empty() ? "no navigator" : hold;
      record.out.mode = nav_ ? nav_->mode() : navigation::Mode::kIdle;
      record.out.source = "hold: " + hold_reason_;
      record.out.pose = nav_ || !start_ ? pose_ : *start_;
      record.out.steer_rad = steer_rad_;
      PublishCommand(0.0, steer_rad_);
      tick_pub_.publish(ToRos(record));
      return;
    }
    if (!hold_reason_.empty()) {
      ROS_INFO("strnav_node: driving on (%s no more)", hold_reason_.c_str());
      hold_reason_.clear();
    }
    navigation::TickInput in;
    in.t_s = Rel(stamp);
    in.speed_mps = speed_mps_;
    in.steer_rad = steer_rad_;
    if (config_.pose_source == navigation::PoseSource::kExternal) in.pose = external_pose_;
    navigation::TickOutput out;
    try {
      out = nav_->Tick(in);
    } catch (const std::exception& e) {
      ROS_ERROR("strnav_node: tick refused (%s): starting again", e.what());
      Restart();
      PublishCommand(0.0, steer_rad_);
      record.out.source = "hold: tick refused";
      record.out.pose = pose_;
      tick_pub_.publish(ToRos(record));
      return;
    }
    if (!have_encoders_) steer_rad_ = out.steer_rad;  // no steering feedback: the command
    pose_ = out.pose;
    if (out.solve_time_s > 0.0) solve_s_.push_back(out.solve_time_s);
    if (solve_s_.size() > 3000) solve_s_.erase(solve_s_.begin(), solve_s_.begin() + 1000);
    PublishCommand(out.v_mps, out.steer_rad);
    PublishPose(stamp, out);
    for (const navigation::Event& e : out.events) PublishEvent(stamp, e);
    if (nav_->reference_revision() != published_revision_ && !nav_->reference().empty()) {
      published_revision_ = nav_->reference_revision();
      reference_pub_.publish(ToPath(nav_->reference(), params_.map_frame, stamp, origin_));
    }
    record.out = std::move(out);
    for (navigation::Event& e : record.out.events) e.t_s = (origin_ + ros::Duration(e.t_s)).toSec();
    record.reference_revision = published_revision_;
    tick_pub_.publish(ToRos(record));
  }

  void PublishCommand(double v, double steer) {
    geometry_msgs::Twist t;
    t.linear.x = v;
    t.angular.z = v * std::tan(steer) / config_.vehicle.ackermann.wheelbase_m;
    cmd_pub_.publish(t);
    std_msgs::Float64 d;
    d.data = steer;
    steer_pub_.publish(d);
    const double wall = ros::WallTime::now().toSec();
    odom_.Commanded(wall);
    scan_.Commanded(wall);
  }

  void PublishPose(const ros::Time& stamp, const navigation::TickOutput& out) {
    geometry_msgs::PoseWithCovarianceStamped p;
    p.header.stamp = stamp;
    p.header.frame_id = params_.map_frame;
    p.pose.pose.position.x = out.pose.x_m;
    p.pose.pose.position.y = out.pose.y_m;
    p.pose.pose.orientation = YawQuaternion(out.pose.yaw_rad);
    if (const estimation::DualLayerLocalizer* loc = nav_->localizer()) {
      const Eigen::MatrixXd P = loc->ekf().covariance();
      // The EKF's (x, y, yaw) block into (x, y, z, roll, pitch, yaw).
      const int idx[3] = {0, 1, 5};
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
          p.pose.covariance[static_cast<size_t>(idx[r] * 6 + idx[c])] = P(idx[r], idx[c]);
    }
    pose_pub_.publish(p);
    // map -> odom (REP-105): the estimate times the inverse of odom -> base.
    const opt::SE2 T_map_base(out.pose.x_m, out.pose.y_m, out.pose.yaw_rad);
    opt::SE2 T_odom_base = T_odom_base_ ? *T_odom_base_ : opt::SE2();
    const estimation::DualLayerLocalizer* loc = nav_->localizer();
    if (params_.publish_odom_tf && loc) T_odom_base = loc->T_odom_base();
    const opt::SE2 T_map_odom = T_map_base * T_odom_base.Inverse();
    std::vector<geometry_msgs::TransformStamped> tfs;
    auto add = [&](const std::string& parent, const std::string& child, const opt::SE2& T) {
      geometry_msgs::TransformStamped t;
      t.header.stamp = stamp;
      t.header.frame_id = parent;
      t.child_frame_id = child;
      t.transform.translation.x = T.x();
      t.transform.translation.y = T.y();
      t.transform.rotation = YawQuaternion(T.angle());
      tfs.push_back(t);
    };
    add(params_.map_frame, params_.odom_frame, T_map_odom);
    if (params_.publish_odom_tf && loc) add(params_.odom_frame, params_.base_frame, T_odom_base);
    tf_broadcaster_.sendTransform(tfs);
  }

  void PublishEvent(const ros::Time& stamp, const navigation::Event& e) {
    using navigation::EventKind;
    const bool warn =
        e.kind == EventKind::kGoalUnreachable || e.kind == EventKind::kGaveUp ||
        e.kind == EventKind::kProtectiveStop || e.kind == EventKind::kControllerFallback ||
        (e.kind == EventKind::kLocalization && e.text.find("lost") != std::string::npos);
    if (warn) {
      ROS_WARN("strnav_node: [%s] %s", navigation::ToString(e.kind), e.text.c_str());
    } else {
      ROS_INFO("strnav_node: [%s] %s", navigation::ToString(e.kind), e.text.c_str());
    }
    if (e.path.empty()) return;
    const nav_msgs::Path path = ToPath(e.path, params_.map_frame, stamp);
    if (e.kind == EventKind::kRoutePlanned) plan_pub_.publish(path);
    if (e.kind == EventKind::kManeuverPlanned) maneuver_pub_.publish(path);
    if (e.kind == EventKind::kDetour) detour_pub_.publish(path);
  }

  void PublishDiagnostics(const ros::Time& stamp) {
    diagnostic_msgs::DiagnosticArray a;
    a.header.stamp = stamp;
    auto kv = [](const std::string& k, const std::string& v) {
      diagnostic_msgs::KeyValue x;
      x.key = k;
      x.value = v;
      return x;
    };
    auto num = [](double v) { return std::to_string(v); };
    diagnostic_msgs::DiagnosticStatus s;
    s.name = "strnav_node: control";
    s.hardware_id = "strnav";
    s.level = hold_reason_.empty() ? diagnostic_msgs::DiagnosticStatus::OK
                                   : diagnostic_msgs::DiagnosticStatus::WARN;
    s.message = hold_reason_.empty() ? (nav_ ? navigation::ToString(nav_->mode()) : "idle")
                                     : "stopped: " + hold_reason_;
    const std::vector<double> busy(tick_busy_s_.begin(), tick_busy_s_.end());
    s.values = {kv("ticks", num(ticks_)),
                kv("deadline_overruns", num(overruns_)),
                kv("missed_ticks", num(missed_ticks_)),
                kv("holds", num(holds_)),
                kv("time_jumps", num(time_jumps_)),
                kv("tick_wall_median_s", num(Median(busy, 0.5))),
                kv("tick_wall_p99_s", num(Median(busy, 0.99))),
                kv("solve_median_s", num(Median(solve_s_, 0.5))),
                kv("solve_p99_s", num(Median(solve_s_, 0.99)))};
    for (const InputHealth* h : {&odom_, &scan_}) {
      const std::vector<double> l(h->latency_s.begin(), h->latency_s.end());
      s.values.push_back(kv(std::string(h->name) + "_to_command_median_s", num(Median(l, 0.5))));
      s.values.push_back(kv(std::string(h->name) + "_to_command_p99_s", num(Median(l, 0.99))));
    }
    a.status.push_back(s);
    diagnostic_msgs::DiagnosticStatus in;
    in.name = "strnav_node: inputs";
    in.hardware_id = "strnav";
    in.level = diagnostic_msgs::DiagnosticStatus::OK;
    for (const InputHealth* h : {&odom_, &imu_, &scan_, &encoders_, &external_, &obstacles_}) {
      in.values.push_back(kv(std::string(h->name) + "_received", num(h->received)));
      in.values.push_back(kv(std::string(h->name) + "_refused", num(h->refused)));
      if (h->refused > 0) {
        in.level = diagnostic_msgs::DiagnosticStatus::WARN;
        in.values.push_back(kv(std::string(h->name) + "_last_problem", h->last_problem));
      }
    }
    a.status.push_back(in);
    if (nav_ && nav_->localizer()) {
      const estimation::DualLayerLocalizer& l = *nav_->localizer();
      diagnostic_msgs::DiagnosticStatus ls;
      ls.name = "strnav_node: localization";
      ls.hardware_id = "strnav";
      ls.level = l.status() == estimation::LocalizationStatus::kTracking
                     ? diagnostic_msgs::DiagnosticStatus::OK
                     : diagnostic_msgs::DiagnosticStatus::ERROR;
      ls.message = estimation::ToString(l.status());
      ls.values = {kv("matches", num(l.matches())), kv("rejected", num(l.rejected())),
                   kv("gated", num(l.gated())),
                   kv("last_match_age_s", num(Rel(stamp) - l.last_match_time_s()))};
      a.status.push_back(ls);
    }
    diag_pub_.publish(a);
  }
};

// Estimation only (~mode estimate): robot_localization's EKF (strnav/estimation/ekf.h)
// on the odometry and IMU topics its config names, as `strnav eval ekf` runs it over a
// bag. Messages are buffered and processed in stamp order once every sensor has
// delivered past them (or ~ekf_lag_s of ROS time has passed).
// Publishes ~odometry (world frame -> base_link) and its TF; at exit it processes what is
// left and writes ~trajectory_tum (if set).
class EstimatorNode {
 public:
  EstimatorNode(ros::NodeHandle nh, ros::NodeHandle pnh) : pnh_(pnh) {
    std::string path;
    if (!pnh_.getParam("ekf_config", path) || path.empty())
      throw std::runtime_error("parameter " + pnh_.resolveName("ekf_config") +
                               ": required in mode estimate (a robot_localization EKF YAML)");
    config_ = estimation::LoadEkfConfig(path);
    make_ = std::make_unique<estimation::EkfMeasurements>(config_);
    loop_ = std::make_unique<estimation::EkfLoop>(config_);
    latest_stamp_s_.assign(config_.sensors.size(), -INFINITY);
    lag_s_ = NumberParam(pnh_, "ekf_lag_s", lag_s_, 0.0, 5.0, "s");
    pnh_.param("trajectory_tum", tum_path_, tum_path_);
    pnh_.param("world_frame", world_frame_, world_frame_);
    pnh_.param("base_frame", base_frame_, base_frame_);
    odom_pub_ = pnh_.advertise<nav_msgs::Odometry>("odometry", 50);
    for (size_t k = 0; k < config_.sensors.size(); ++k) {
      const estimation::EkfSensorConfig& sc = config_.sensors[k];
      if (sc.kind == estimation::EkfSensorConfig::Kind::kOdometry) {
        subs_.push_back(nh.subscribe<nav_msgs::Odometry>(
            sc.topic, 200,
            [this, k](const nav_msgs::Odometry::ConstPtr& m) {
              const msg::Odometry o = estimation::ros_in::Odometry(*m);
              Take(k, o.header.stamp_s,
                   [&](std::string* why) { return make_->FromOdometry(k, o, why); });
            },
            ros::VoidConstPtr(), NoDelay()));
      } else {
        subs_.push_back(nh.subscribe<sensor_msgs::Imu>(
            sc.topic, 500,
            [this, k](const sensor_msgs::Imu::ConstPtr& m) {
              const msg::Imu i = estimation::ros_in::Imu(*m);
              Take(k, i.header.stamp_s,
                   [&](std::string* why) { return make_->FromImu(k, i, why); });
            },
            ros::VoidConstPtr(), NoDelay()));
      }
      ROS_INFO("strnav_node: EKF sensor %s on %s", sc.name.c_str(), sc.topic.c_str());
    }
  }

  int Run() {
    ros::CallbackQueue* queue = ros::getGlobalCallbackQueue();
    double next = -1.0;
    const double period = 1.0 / config_.frequency_hz;
    while (ros::ok()) {
      queue->callAvailable(ros::WallDuration(0.001));
      const double now = ros::Time::now().toSec();
      if (now <= 0.0 || now < next) continue;
      next = now + period;
      // Every sensor has delivered up to its latest stamp (each topic arrives in order):
      // what is older than the earliest of those is complete; beyond ~ekf_lag_s, a silent
      // sensor is not waited for.
      double complete = INFINITY;
      for (double t : latest_stamp_s_) complete = std::min(complete, t);
      Flush(std::max(complete, now - lag_s_));
    }
    Flush(INFINITY);
    ROS_INFO("strnav_node: EKF processed %ld measurements (%ld gated out), %ld left out (%s)",
             processed_, rejected_, skipped_,
             first_skipped_.empty() ? "none" : first_skipped_.c_str());
    if (!tum_path_.empty()) estimation::WriteTum(tum_path_, trajectory_);
    return 0;
  }

 private:
  ros::NodeHandle pnh_;
  estimation::EkfConfig config_;
  std::unique_ptr<estimation::EkfMeasurements> make_;
  std::unique_ptr<estimation::EkfLoop> loop_;
  double lag_s_ = 0.1, processed_until_s_ = -INFINITY;
  std::string tum_path_, world_frame_ = "odom", base_frame_ = "base_link", first_skipped_;
  ros::Publisher odom_pub_;
  tf2_ros::TransformBroadcaster tf_;
  std::vector<ros::Subscriber> subs_;
  std::vector<estimation::EkfMeasurement> pending_;
  std::vector<double> latest_stamp_s_;  // per sensor
  std::vector<estimation::StampedPose> trajectory_;
  long processed_ = 0, rejected_ = 0, skipped_ = 0, late_ = 0;

  template <typename Measure>
  void Take(size_t k, double stamp, const Measure& measure) {
    std::string why;
    const double now = ros::Time::now().toSec();
    if (!std::isfinite(stamp) || std::abs(stamp - now) > estimation::kMaxStampSkew_s) {
      why = "stamped " + std::to_string(stamp - now) + " s from now";
    } else if (std::optional<estimation::EkfMeasurement> m = measure(&why)) {
      // Older than what the filter has processed: corrected without prediction (as
      // robot_localization does), counted.
      if (stamp < processed_until_s_) ++late_;
      latest_stamp_s_[k] = std::max(latest_stamp_s_[k], stamp);
      pending_.push_back(*m);
      return;
    }
    if (skipped_++ == 0) first_skipped_ = config_.sensors[k].topic + ": " + why;
    ROS_WARN_THROTTLE(1.0, "strnav_node: %s message left out: %s (%ld so far)",
                      config_.sensors[k].topic.c_str(), why.c_str(), skipped_);
  }

  // Processes the buffered measurements stamped up to `until`, in time order.
  void Flush(double until) {
    std::stable_sort(pending_.begin(), pending_.end(),
                     [](const auto& a, const auto& b) { return a.t_s < b.t_s; });
    size_t n = 0;
    for (; n < pending_.size() && pending_[n].t_s <= until; ++n) {
      try {
        rejected_ += !loop_->Process(pending_[n]);
        ++processed_;
      } catch (const std::exception& e) {
        ROS_WARN("strnav_node: EKF measurement refused: %s", e.what());
      }
    }
    if (n == 0) return;
    processed_until_s_ = std::max(processed_until_s_, pending_[n - 1].t_s);
    pending_.erase(pending_.begin(), pending_.begin() + static_cast<long>(n));
    Publish();
  }

  void Publish() {
    const estimation::Ekf& ekf = loop_->ekf();
    if (!ekf.initialized()) return;
    const Eigen::Isometry3d T = ekf.Pose();
    const Eigen::Quaterniond q(T.linear());
    nav_msgs::Odometry o;
    o.header.stamp = ros::Time(ekf.time_s());
    o.header.frame_id = world_frame_;
    o.child_frame_id = base_frame_;
    o.pose.pose.position.x = T.translation().x();
    o.pose.pose.position.y = T.translation().y();
    o.pose.pose.position.z = T.translation().z();
    o.pose.pose.orientation.x = q.x();
    o.pose.pose.orientation.y = q.y();
    o.pose.pose.orientation.z = q.z();
    o.pose.pose.orientation.w = q.w();
    const estimation::EkfVector& x = ekf.state();
    o.twist.twist.linear.x = x(estimation::kVx);
    o.twist.twist.linear.y = x(estimation::kVx + 1);
    o.twist.twist.linear.z = x(estimation::kVx + 2);
    o.twist.twist.angular.x = x(estimation::kVroll);
    o.twist.twist.angular.y = x(estimation::kVroll + 1);
    o.twist.twist.angular.z = x(estimation::kVroll + 2);
    odom_pub_.publish(o);
    geometry_msgs::TransformStamped t;
    t.header = o.header;
    t.child_frame_id = base_frame_;
    t.transform.translation.x = T.translation().x();
    t.transform.translation.y = T.translation().y();
    t.transform.translation.z = T.translation().z();
    t.transform.rotation = o.pose.pose.orientation;
    tf_.sendTransform(t);
    estimation::StampedPose p;
    p.t_s = ekf.time_s();
    p.position = T.translation();
    p.orientation = q;
    trajectory_.push_back(p);
  }
};

}  // namespace
}  // namespace strnav::ros_node

int main(int argc, char** argv) {
  ros::init(argc, argv, "strnav_node");
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // each log line as it comes, also into a file
  try {
    ros::NodeHandle pnh("~");
    std::string mode = "navigate";
    pnh.param("mode", mode, mode);
    if (mode == "estimate") {
      strnav::ros_node::EstimatorNode node{ros::NodeHandle(), pnh};
      return node.Run();
    }
    if (mode != "navigate")
      throw std::runtime_error("parameter " + pnh.resolveName("mode") + ": '" + mode +
                               "' is not navigate or estimate");
    strnav::ros_node::NavigatorNode node{ros::NodeHandle(), pnh};
    return node.Run();
  } catch (const std::exception& e) {
    // On stderr as well: rosconsole may not be set up when the failure comes early.
    std::fprintf(stderr, "strnav_node: %s\n", e.what());
    ROS_FATAL("strnav_node: %s", e.what());
    return 2;
  }
}

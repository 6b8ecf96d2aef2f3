// strnav_sim_node: the simulator as a ROS 1 node, standing in for Gazebo. It runs the
// mission of `strnav demo` (the same options: map, start, goals, profile, pedestrians,
// faults, seed; see `strnav_sim_node --help`) with the navigator on the other side of
// ROS topics, strnav_node's: it publishes /clock, the simulated sensors with the
// topics and frames of vehicle/sim/bag_layout.h, the map (latched), the obstacles and
// the true pose (/ground_truth), and it drives the plant with cmd_vel (v) and
// cmd_steering_angle (delta). The judge is the demo's: goals reached on the true pose,
// collisions, cross-track error against the reference the navigator publishes, ATE of
// the pose it publishes; the outputs are the demo's (--out: summary.json, ...).
//
// Time is simulated and in lockstep with the navigator: each control tick the node
// publishes /clock and waits (on the wall clock, at most --tick-timeout) for the
// navigator's answer to that tick (its command and its tick record on
// /strnav_node/tick) before the plant moves on, so the mission does not depend on the
// machine's speed, as a Gazebo run at a real-time factor below 1 would not.
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <map>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <thread>

#include <fmt/format.h>
#include <geometry_msgs/Twist.h>
#include <ros/callback_queue.h>
#include <ros/ros.h>
#include <rosgraph_msgs/Clock.h>
#include <std_msgs/Float64.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <CLI/CLI.hpp>

#include "demo_commands.h"
#include "ros_wire.h"
#include "strnav/vehicle/sim_ros_messages.h"

namespace strnav::ros_node {
namespace {

namespace bag = vehicle::bag;
using vehicle::ros_out::Stamp;

// Faults on the wire, beyond the demo's --fault (which act inside the simulated robot):
// what a robot's drivers and network do to the navigator's inputs.
enum class WireFaultKind {
  kOdometryStall,  // /odom and its /tf not published for D s (a driver that hangs)
  kNanMessage,     // one /odom and one /scan with NaN values
  kLateMessage,    // one /odom and one /imu/data stamped 1 s before their time
  kTfLate,         // the sensors' mounts (/tf_static) published only at T s
};
struct WireFault {
  WireFaultKind kind;
  double t_s = 0.0, duration_s = 0.0;
  bool done = false;  // an instant fault that has fired
};
constexpr std::pair<WireFaultKind, const char*> kWireFaultNames[] = {
    {WireFaultKind::kOdometryStall, "odometry_stall"},
    {WireFaultKind::kNanMessage, "nan_message"},
    {WireFaultKind::kLateMessage, "late_message"},
    {WireFaultKind::kTfLate, "tf_late"},
};

// "NAME@T[:D]": odometry_stall@T:D, nan_message@T, late_message@T, tf_late@T.
WireFault ParseWireFault(const std::string& spec) {
  auto bad = [&](const std::string& why) {
    return app::InputError(
        fmt::format("--wire-fault '{}': {} (expected odometry_stall@T:D, "
                    "nan_message@T, late_message@T or tf_late@T; s)",
                    spec, why));
  };
  const size_t at = spec.find('@');
  if (at == std::string::npos) throw bad("no '@'");
  const std::string name = spec.substr(0, at), rest = spec.substr(at + 1);
  std::optional<WireFaultKind> kind;
  for (const auto& [k, n] : kWireFaultNames)
    if (name == n) kind = k;
  if (!kind) throw bad("unknown fault '" + name + "'");
  auto number = [&](const std::string& text) {
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (text.empty() || *end != '\0' || !(v >= 0.0 && v <= 1e6))
      throw bad("'" + text + "' is not a time within [0, 1e6] s");
    return v;
  };
  const size_t colon = rest.find(':');
  WireFault f{*kind};
  f.t_s = number(rest.substr(0, colon));
  const bool needs_duration = *kind == WireFaultKind::kOdometryStall;
  if (needs_duration != (colon != std::string::npos))
    throw bad(needs_duration ? "needs a duration (:D)" : "takes no duration");
  if (needs_duration) f.duration_s = number(rest.substr(colon + 1));
  return f;
}

struct LinkOptions {
  double tick_timeout_s = 10.0;   // wall seconds for the navigator's answer to a tick
  double start_timeout_s = 60.0;  // wall seconds for strnav_node to come up
  std::string node = "/strnav_node";
  std::vector<WireFault> faults;
  double realtime = 0.0;  // 0: lockstep; F > 0: ticks at F x real time, no waiting
};

// The navigator over ROS: publishes what the world senses, answers ticks with what
// strnav_node publishes.
class RosNavigatorLink : public app::NavigatorLink {
 public:
  RosNavigatorLink(const app::LinkSetup& s, const LinkOptions& o) : o_(o) {
    ros::NodeHandle nh;
    clock_pub_ = nh.advertise<rosgraph_msgs::Clock>("/clock", 10);
    odom_pub_ = nh.advertise<nav_msgs::Odometry>(bag::kOdomTopic, 50);
    tf_pub_ = nh.advertise<tf2_msgs::TFMessage>(bag::kTfTopic, 100);
    imu_pub_ = nh.advertise<sensor_msgs::Imu>(bag::kImuTopic, 200);
    scan_pub_ = nh.advertise<sensor_msgs::LaserScan>(bag::kScanTopic, 10);
    encoders_pub_ = nh.advertise<sensor_msgs::JointState>(bag::kEncodersTopic, 50);
    truth_pub_ = nh.advertise<nav_msgs::Odometry>(bag::kGroundTruthTopic, 50);
    obstacles_pub_ = nh.advertise<sensor_msgs::PointCloud2>("/obstacles", 10);
    map_pub_ = nh.advertise<nav_msgs::OccupancyGrid>("/map", 1, true);
    map_pub_.publish(ToRos(s.map.raw(), bag::kWorldFrame, Stamp(0.0)));
    mounts_ = vehicle::ros_out::Mounts(s.sensors);
    tf_late_s_ = 0.0;
    for (const WireFault& f : o_.faults)
      if (f.kind == WireFaultKind::kTfLate) tf_late_s_ = std::max(tf_late_s_, f.t_s);
    if (tf_late_s_ <= 0.0) PublishMounts();
    cmd_sub_ = nh.subscribe("/cmd_vel", 10, &RosNavigatorLink::OnCmd, this,
                            ros::TransportHints().tcpNoDelay());
    steer_sub_ = nh.subscribe("/cmd_steering_angle", 10, &RosNavigatorLink::OnSteer, this,
                              ros::TransportHints().tcpNoDelay());
    tick_sub_ = nh.subscribe(o_.node + "/tick", 50, &RosNavigatorLink::OnTick, this,
                             ros::TransportHints().tcpNoDelay());
    reference_sub_ = nh.subscribe(o_.node + "/reference", 5, &RosNavigatorLink::OnReference, this,
                                  ros::TransportHints().tcpNoDelay());
    plan_sub_ = nh.subscribe(o_.node + "/plan", 5, &RosNavigatorLink::OnPlan, this,
                             ros::TransportHints().tcpNoDelay());
    maneuver_sub_ = nh.subscribe(o_.node + "/maneuver", 5, &RosNavigatorLink::OnManeuver, this,
                                 ros::TransportHints().tcpNoDelay());
    detour_sub_ = nh.subscribe(o_.node + "/detour", 5, &RosNavigatorLink::OnDetour, this,
                               ros::TransportHints().tcpNoDelay());
    last_out_.pose = s.start;  // before the first record (real time): where it stands
    WaitForNode();
    CheckConfig(s.config);
  }

  void AddOdometry(const msg::Odometry& o) override {
    const double t = o.header.stamp_s;
    if (Active(WireFaultKind::kOdometryStall, t)) return;
    nav_msgs::Odometry m = vehicle::ros_out::Odometry(o);
    if (Fire(WireFaultKind::kNanMessage, t, "odometry with NaN"))
      m.twist.twist.linear.x = m.pose.pose.position.x = NAN;
    if (Fire(WireFaultKind::kLateMessage, t, "odometry stamped 1 s late"))
      m.header.stamp = Stamp(t - 1.0);
    odom_pub_.publish(m);
    tf_pub_.publish(vehicle::ros_out::OdometryTf(m));
  }
  void AddImu(const msg::Imu& i) override {
    sensor_msgs::Imu m = vehicle::ros_out::Imu(i);
    if (late_imu_pending_) {
      m.header.stamp = Stamp(i.header.stamp_s - 1.0);
      late_imu_pending_ = false;
    }
    imu_pub_.publish(m);
  }
  void AddScan(const msg::LaserScan& s) override {
    sensor_msgs::LaserScan m = vehicle::ros_out::Scan(s);
    if (nan_scan_pending_) {
      m.angle_increment = NAN;
      nan_scan_pending_ = false;
    }
    scan_pub_.publish(m);
  }
  void OnGroundTruth(const vehicle::GroundTruthMsg& m) override {
    truth_pub_.publish(vehicle::ros_out::GroundTruth(m));
  }
  void SetObstacles(std::vector<navigation::Obstacle> o) override { obstacles_ = std::move(o); }

  navigation::TickOutput Tick(const navigation::TickInput& in) override {
    const ros::Time stamp = Stamp(in.t_s);
    if (!mounts_published_ && in.t_s >= tf_late_s_) PublishMounts();
    vehicle::EncoderMsg enc;
    enc.t_s = in.t_s;
    enc.speed_mps = in.speed_mps;
    enc.steer_rad = in.steer_rad;
    encoders_pub_.publish(vehicle::ros_out::Encoders(enc));
    obstacles_pub_.publish(ToRos(obstacles_, bag::kWorldFrame, stamp));
    const long cmds = cmds_, steers = steers_;
    rosgraph_msgs::Clock clock;
    clock.clock = stamp;
    clock_pub_.publish(clock);
    if (o_.realtime > 0.0) {
      Pace(in.t_s);
    } else {
      AwaitAnswer(stamp, in.t_s, cmds, steers);
    }
    // The records that came since the last tick: the newest one's state, all their events.
    navigation::TickOutput out = last_out_;
    out.events.clear();
    for (TickRecord& r : records_) {
      record_revision_ = r.reference_revision;
      std::vector<navigation::Event> events = std::move(r.out.events);
      out = std::move(r.out);
      out.events.clear();
      for (navigation::Event& e : events) carried_.push_back(std::move(e));
    }
    records_.clear();
    out.events = std::move(carried_);
    carried_.clear();
    last_out_ = out;
    last_out_.events.clear();
    out.v_mps = v_;
    out.steer_rad = steer_;
    for (navigation::Event& e : out.events) {
      e.t_s -= bag::kEpochS;
      if (e.kind == navigation::EventKind::kRoutePlanned) {
        e.path = plan_;
        e.reference = std::make_shared<vehicle::ReferenceTrajectory>(reference_);
      }
      if (e.kind == navigation::EventKind::kManeuverPlanned) e.path = maneuver_;
      if (e.kind == navigation::EventKind::kDetour) e.path = detour_;
      Count(e, out);
    }
    if (out.solve_time_s > 0.0) stats_.solve_us.push_back(1e6 * out.solve_time_s);
    if (out.source.find("fallback") != std::string::npos ||
        out.source == vehicle::ToString(vehicle::CommandSource::kShiftedPlan) ||
        out.source == vehicle::ToString(vehicle::CommandSource::kStop))
      ++stats_.fallbacks;
    return out;
  }

  navigation::NavigatorStats stats() const override { return stats_; }
  const vehicle::ReferenceTrajectory& reference() const override { return reference_; }
  long reference_revision() const override { return revision_; }

 private:
  LinkOptions o_;
  ros::Publisher clock_pub_, odom_pub_, tf_pub_, imu_pub_, scan_pub_, encoders_pub_, truth_pub_,
      obstacles_pub_, map_pub_;
  tf2_ros::StaticTransformBroadcaster static_tf_;
  ros::Subscriber cmd_sub_, steer_sub_, tick_sub_, reference_sub_, plan_sub_, maneuver_sub_,
      detour_sub_;
  std::vector<navigation::Obstacle> obstacles_;
  long ticks_ = 0, cmds_ = 0, steers_ = 0;
  double v_ = 0.0, steer_ = 0.0;
  std::vector<TickRecord> records_;         // received since the last tick
  std::vector<navigation::Event> carried_;  // their events
  navigation::TickOutput last_out_;
  std::chrono::steady_clock::time_point wall_start_;
  // The reference and paths received, with their stamps.
  vehicle::ReferenceTrajectory reference_;
  ros::Time reference_stamp_, plan_stamp_, maneuver_stamp_, detour_stamp_;
  long revision_ = -1;         // references received
  long record_revision_ = -1;  // the navigator's revision in the last tick answered
  std::vector<Eigen::Vector2d> plan_, maneuver_, detour_;
  navigation::NavigatorStats stats_;

  tf2_msgs::TFMessage mounts_;
  double tf_late_s_ = 0.0;
  bool mounts_published_ = false, late_imu_pending_ = false, nan_scan_pending_ = false;

  void PublishMounts() {
    static_tf_.sendTransform(mounts_.transforms);
    mounts_published_ = true;
    if (tf_late_s_ > 0.0) ROS_WARN("strnav_sim_node: FAULT the sensors' mounts published now");
  }
  bool Active(WireFaultKind kind, double t) {
    for (WireFault& f : o_.faults) {
      if (f.kind != kind || t < f.t_s || t >= f.t_s + f.duration_s) continue;
      if (!f.done)
        ROS_WARN("strnav_sim_node: FAULT %s at %.1f s for %.1f s", Name(kind), t, f.duration_s);
      f.done = true;
      return true;
    }
    return false;
  }
  // An instant fault due at t fires once (the IMU and scan parts of it on their next message).
  bool Fire(WireFaultKind kind, double t, const char* what) {
    for (WireFault& f : o_.faults) {
      if (f.kind != kind || f.done || t < f.t_s) continue;
      f.done = true;
      ROS_WARN("strnav_sim_node: FAULT %s at %.1f s: %s", Name(kind), t, what);
      if (kind == WireFaultKind::kLateMessage) late_imu_pending_ = true;
      if (kind == WireFaultKind::kNanMessage) nan_scan_pending_ = true;
      return true;
    }
    return false;
  }
  static const char* Name(WireFaultKind kind) {
    for (const auto& [k, n] : kWireFaultNames)
      if (k == kind) return n;
    return "?";
  }

  // Lockstep: waits for the tick record stamped now, a command, and what it announces.
  void AwaitAnswer(const ros::Time& stamp, double t_s, long cmds, long steers) {
    const double timeout = ticks_++ == 0 ? o_.start_timeout_s : o_.tick_timeout_s;
    const auto wall0 = std::chrono::steady_clock::now();
    for (;;) {
      ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.0005));
      if (!ros::ok()) throw std::runtime_error("ROS shut down during the mission");
      if (Answered(stamp, cmds, steers)) return;
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count() >
          timeout) {
        const bool record = !records_.empty() && records_.back().stamp == stamp;
        throw std::runtime_error(fmt::format(
            "{} did not answer the tick at t = {:.3f} s within {:.0f} s (record: {}, command: "
            "{}, steering: {})",
            o_.node, t_s, timeout, record ? "yes" : "no", cmds_ > cmds ? "yes" : "no",
            steers_ > steers ? "yes" : "no"));
      }
    }
  }

  // Real time (--realtime F): the tick at wall time start + t / F, whatever came by then.
  void Pace(double t_s) {
    if (ticks_++ == 0) wall_start_ = std::chrono::steady_clock::now();
    const auto due = wall_start_ + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                       std::chrono::duration<double>(t_s / o_.realtime));
    do {
      ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.0002));
      if (!ros::ok()) throw std::runtime_error("ROS shut down during the mission");
    } while (std::chrono::steady_clock::now() < due);
  }

  void WaitForNode() {
    const auto wall0 = std::chrono::steady_clock::now();
    while (tick_sub_.getNumPublishers() == 0 || cmd_sub_.getNumPublishers() == 0 ||
           steer_sub_.getNumPublishers() == 0 || clock_pub_.getNumSubscribers() == 0 ||
           scan_pub_.getNumSubscribers() == 0 || odom_pub_.getNumSubscribers() == 0) {
      ros::getGlobalCallbackQueue()->callAvailable(ros::WallDuration(0.01));
      if (!ros::ok()) throw std::runtime_error("ROS shut down before the mission started");
      if (std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count() >
          o_.start_timeout_s)
        throw std::runtime_error(
            fmt::format("{} is not there after {:.0f} s (its tick, cmd_vel "
                        "and cmd_steering_angle, and its subscriptions to "
                        "/clock, /scan, /odom)",
                        o_.node, o_.start_timeout_s));
    }
    // The latched map and the static transforms reach the node's new subscriptions.
    std::this_thread::sleep_for(std::chrono::milliseconds(300));
    ROS_INFO("strnav_sim_node: %s is there; the mission starts", o_.node.c_str());
  }

  // The navigator's config (its effective_config parameter) against the in-process one.
  void CheckConfig(const navigation::NavigatorConfig& mine) {
    std::string theirs;
    if (!ros::param::get(o_.node + "/effective_config", theirs)) return;
    const auto& schema = navigation::NavigatorConfigSchema();
    navigation::NavigatorConfig c = mine;
    c.controller.wall_clock_budget = true;  // a robot's node enforces its deadline
    if (schema.Yaml(c) != theirs) {
      ROS_WARN(
          "strnav_sim_node: %s runs another navigator config than `strnav demo` would: "
          "the figures may differ from the in-process mission's",
          o_.node.c_str());
    }
  }

  bool Answered(const ros::Time& stamp, long cmds, long steers) const {
    if (records_.empty() || records_.back().stamp != stamp || cmds_ <= cmds || steers_ <= steers)
      return false;
    const TickRecord& record = records_.back();
    if (record.reference_revision >= 0 && record.reference_revision != record_revision_ &&
        reference_stamp_ != stamp)
      return false;
    for (const navigation::Event& e : record.out.events) {
      using navigation::EventKind;
      if (e.kind == EventKind::kRoutePlanned && plan_stamp_ != stamp) return false;
      if (e.kind == EventKind::kManeuverPlanned && maneuver_stamp_ != stamp) return false;
      if (e.kind == EventKind::kDetour && detour_stamp_ != stamp) return false;
    }
    return true;
  }

  void Count(const navigation::Event& e, const navigation::TickOutput&) {
    using navigation::EventKind;
    stats_.detours += e.kind == EventKind::kDetour;
    stats_.waits += e.kind == EventKind::kWait;
    stats_.maneuvers += e.kind == EventKind::kManeuverPlanned;
    stats_.protective_stops += e.kind == EventKind::kProtectiveStop;
    stats_.localization_losses +=
        e.kind == EventKind::kLocalization && e.text.find("lost") != std::string::npos;
  }

  void OnCmd(const geometry_msgs::Twist& t) {
    ++cmds_;
    v_ = std::isfinite(t.linear.x) ? t.linear.x : 0.0;
  }
  void OnSteer(const std_msgs::Float64& d) {
    ++steers_;
    steer_ = std::isfinite(d.data) ? d.data : 0.0;
  }
  void OnTick(const diagnostic_msgs::DiagnosticArray& a) {
    try {
      records_.push_back(FromRos(a));
    } catch (const std::exception& e) {
      ROS_ERROR("strnav_sim_node: a tick record refused: %s", e.what());
    }
  }
  void OnReference(const nav_msgs::Path& p) {
    try {
      reference_ = ReferenceFromPath(p, Stamp(0.0));
      reference_stamp_ = p.header.stamp;
      ++revision_;
    } catch (const std::exception& e) {
      ROS_ERROR("strnav_sim_node: a reference refused: %s", e.what());
    }
  }
  void OnPlan(const nav_msgs::Path& p) { Take(p, &plan_, &plan_stamp_); }
  void OnManeuver(const nav_msgs::Path& p) { Take(p, &maneuver_, &maneuver_stamp_); }
  void OnDetour(const nav_msgs::Path& p) { Take(p, &detour_, &detour_stamp_); }
  void Take(const nav_msgs::Path& p, std::vector<Eigen::Vector2d>* to, ros::Time* stamp) {
    try {
      *to = FromPath(p);
      *stamp = p.header.stamp;
    } catch (const std::exception& e) {
      ROS_ERROR("strnav_sim_node: a path refused: %s", e.what());
    }
  }
};

}  // namespace
}  // namespace strnav::ros_node

int main(int argc, char** argv) {
  ros::init(argc, argv, "strnav_sim_node");  // takes the ROS remapping arguments out
  std::setvbuf(stdout, nullptr, _IOLBF, 0);  // each log line as it comes, also into a file
  CLI::App app(
      "strnav_sim_node: the simulated robot over ROS; runs `strnav demo`'s mission with "
      "strnav_node as its navigator (topics and frames: docs/ros.md)");
  strnav::app::DemoArgs args;
  strnav::app::AddDemoOptions(&app, &args);
  strnav::ros_node::LinkOptions link;
  app.add_option("--tick-timeout", link.tick_timeout_s,
                 "Wall seconds to wait for the navigator's answer to a tick")
      ->capture_default_str()
      ->check(strnav::app::Within(0.1, 600.0, "s"));
  app.add_option("--start-timeout", link.start_timeout_s, "Wall seconds to wait for strnav_node")
      ->capture_default_str()
      ->check(strnav::app::Within(1.0, 3600.0, "s"));
  app.add_option("--realtime", link.realtime,
                 "Run at this factor of real time without waiting for the navigator (0: "
                 "lockstep, each tick waits for its answer)")
      ->capture_default_str()
      ->check(strnav::app::Within(0.0, 100.0, ""));
  app.add_option("--node", link.node, "The navigator node's name")->capture_default_str();
  std::vector<std::string> wire_faults;
  app.add_option("--wire-fault", wire_faults,
                 "A fault on the wire (repeatable): odometry_stall@T:D (no /odom for D s), "
                 "nan_message@T (an /odom and a /scan with NaN), late_message@T (an /odom and "
                 "an /imu/data stamped 1 s late), tf_late@T (the mounts only at T s)");
  bool print_config = false;
  app.add_flag("--print-navigator-config", print_config,
               "Print the navigator config (YAML) strnav_node needs to drive this mission as "
               "`strnav demo` does in its process, and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  try {
    if (print_config) {
      strnav::navigation::NavigatorConfig c =
          strnav::app::MissionNavigatorConfig(strnav::app::BaseSpec(args));
      c.controller.wall_clock_budget = true;  // a robot's node enforces its deadline
      std::fputs(strnav::navigation::NavigatorConfigSchema().Yaml(c).c_str(), stdout);
      return 0;
    }
    ros::NodeHandle nh;  // the node starts here
    for (const std::string& f : wire_faults)
      link.faults.push_back(strnav::ros_node::ParseWireFault(f));
    for (const std::string& f : args.faults) {
      if (f.rfind("solver_failure", 0) == 0)
        throw strnav::app::InputError(
            "--fault solver_failure: injected into an in-process solver; not over ROS");
    }
    const int code = strnav::app::RunDemo(args, [&](const strnav::app::LinkSetup& s) {
      return std::make_unique<strnav::ros_node::RosNavigatorLink>(s, link);
    });
    ros::shutdown();
    return code;
  } catch (const strnav::app::InputError& e) {
    std::fprintf(stderr, "strnav_sim_node: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "strnav_sim_node: %s\n", e.what());
    return 1;
  }
}

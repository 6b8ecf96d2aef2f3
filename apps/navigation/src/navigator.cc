#include "strnav/navigation/navigator.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <fmt/format.h>

#include "strnav/planning/avoidance.h"
#include "strnav/planning/grid_planner.h"
#include "strnav/planning/inflation.h"
#include "strnav/planning/maneuver.h"
#include "strnav/planning/polyline.h"
#include "strnav/vehicle/ackermann.h"
#include "strnav/vehicle/command_limits.h"

namespace strnav::navigation {
namespace {

using Eigen::Vector2d;

// Routes are smoothed to this share of the vehicle's maximum curvature: the realistic
// plant (longer wheelbase, steering offset, slip) turns wider than the model, and the
// tracker needs steering authority left to correct on the tightest turns.
constexpr double kCurvatureShare = 0.75;
// ... and slowed down in the turns to this lateral acceleration: less tyre slip, and
// time for the lagged, rate-limited steering.
constexpr double kLateralAccel_mps2 = 0.4;
// The reference's sampling step (s).
constexpr double kReferenceStep_s = 0.01;
// The manoeuvre search keeps the body disc this far off the map's obstacles: the first
// of these at which a manoeuvre exists (the follower leaves its arcs by up to about
// 0.15 m under the realistic plant; the last is for the tightest spots).
constexpr double kManeuverClearances_m[] = {0.25, 0.1};
// Manoeuvres are planned at this share of full lock: the plant's wheelbase error and
// steering offset leave the follower no authority on a full-lock arc.
constexpr double kManeuverLockShare = 0.85;
// A leg whose reference ends short of the goal (a wait or a detour left the robot
// off its route) is planned again from where the robot stands, up to kRetries times.
constexpr int kRetries = 2;
// The tracker takes over from a manoeuvre once the wheels are this straight (rad).
constexpr double kHandoverSteer_rad = 0.05;
// A manoeuvre the robot has left by this much (its arcs keep only kManeuverClearance_m
// off the map) is stopped and planned again from where the robot stands, up to
// kManeuverReplans times a leg.
constexpr double kManeuverOffTrack_m = 0.2;
constexpr int kManeuverReplans = 3;
// A route the smoother cannot get round a corner of is driven past that corner by a
// manoeuvre, up to kCornerManeuvers times a leg.
constexpr int kCornerManeuvers = 2;
// Where the smoother leaves the route unsmoothed: a kinematic route to the goal (Hybrid
// A*), up to kKinematicRoutes times a leg, within kKinematicExpansions expansions.
constexpr int kKinematicRoutes = 2;
constexpr int kKinematicExpansions = 60000;
// A tracked route the robot has left by kRouteOffTrackShare of the margin (at least
// kRouteOffTrackMin_m) is stopped and the leg planned again from where the robot stands,
// up to kRouteReplans times a leg: drifting on past the margin ends on the map.
constexpr double kRouteOffTrackShare = 0.75;
constexpr double kRouteOffTrackMin_m = 0.1;
constexpr int kRouteReplans = 3;
// ... and so is a robot more than kRouteOffTrackMin_m off its route heading into the map:
// the body would come closer than kMapGuardGap_m to it if it braked now (the gap less its
// rate of change times the time to stop: the speed over the reference's deceleration
// plus kStopLatency_s).
constexpr double kMapGuardGap_m = 0.1;
constexpr double kStopLatency_s = 0.2;
// The margin a smoothed route may come down to where the full one leaves no smooth
// path (a lane along a wall one cell wide on the inflated grid).
constexpr double kTightMargin_m = 0.15;
// Avoidance runs every kAvoidEvery ticks (0.5 s at 30 Hz) on the obstacles within
// kAvoidRange_m.
constexpr int kAvoidEvery = 15;
constexpr double kAvoidRange_m = 15.0;
// A wait ends when this many avoidance checks in a row find the way clear: a crossing
// pedestrian's prediction flips between blocked and clear, and setting off and stopping
// every half second swings the steering lock to lock.
constexpr int kClearChecks = 2;
// A conflict with an obstacle predicted farther ahead than this along the route, with
// no detour, slows the robot to kSlowShare of the mission speed instead of stopping it
// (stop-and-go for a crossing far ahead swings the steering and leaves the route).
constexpr double kSlowDownAhead_m = 3.0;
constexpr double kSlowShare = 0.5;
// The protective stop: an obstacle within this gap (m) plus kGuardPerSpeed_s times
// the speed, ahead in the direction of travel.
constexpr double kGuardGap_m = 0.3;
constexpr double kGuardPerSpeed_s = 0.8;
// A map-layer correction larger than this (m) is reported.
constexpr double kReportedJump_m = 0.3;
// The leg ends: arrived within kArrival_m of the goal at most kArrivalEarly_s before
// the reference ends; planned again kRetryAfter_s after its end when stopped short of
// the goal; given up kGiveUpAfter_s after its end or kLegTimeout_s after it was planned.
constexpr double kArrival_m = 0.5;
constexpr double kArrivalEarly_s = 1.0;
constexpr double kRetryAfter_s = 3.0;
constexpr double kGiveUpAfter_s = 15.0;
constexpr double kLegTimeout_s = 300.0;
// Standing still: below this speed (m/s).
constexpr double kStill_mps = 0.05;

// The centre of the nearest free cell of g within radius_m of p (p itself when it is
// free): rings of cells around p's cell, outwards, until a ring lies farther than the
// best cell found. std::nullopt when there is none (or p is off the grid).
std::optional<Vector2d> NearestFree(const planning::OccupancyGrid& g, const Vector2d& p,
                                    double radius_m) {
  if (!BlockedOn(g, p)) return p;
  const auto c0 = g.WorldToCell(p.x(), p.y());
  if (!c0) return std::nullopt;
  const double res = g.resolution_m();
  const int max_ring = static_cast<int>(std::ceil(radius_m / res));
  std::optional<Vector2d> best;
  double best_d = radius_m;
  for (int r = 1; r <= max_ring && (r - 0.5) * res <= best_d; ++r) {
    for (int dr = -r; dr <= r; ++dr) {
      for (int dc = -r; dc <= r; dc += (std::abs(dr) == r ? 1 : 2 * r)) {
        const planning::CellIndex c{c0->col + dc, c0->row + dr};
        if (g.IsBlocked(c)) continue;
        Vector2d q;
        g.CellToWorld(c, &q.x(), &q.y());
        const double d = (q - p).norm();
        if (d <= best_d) {
          best_d = d;
          best = q;
        }
      }
    }
  }
  return best;
}

// Arc length of the first vertex of a polyline where it turns by more than 30 degrees
// (0 if none).
double FirstCorner(const std::vector<Vector2d>& path) {
  double s = 0.0;
  for (size_t i = 1; i + 1 < path.size(); ++i) {
    const Vector2d a = path[i] - path[i - 1], b = path[i + 1] - path[i];
    s += a.norm();
    if (a.norm() > 1e-6 && b.norm() > 1e-6 &&
        std::abs(std::atan2(a.x() * b.y() - a.y() * b.x(), a.dot(b))) > M_PI / 6) {
      return s;
    }
  }
  return 0.0;
}

}  // namespace

Vector2d BodyCentre(const vehicle::AckermannParams& vehicle, const vehicle::Pose2& q) {
  return Vector2d(q.x_m, q.y_m) +
         0.5 * vehicle.wheelbase_m * Vector2d(std::cos(q.yaw_rad), std::sin(q.yaw_rad));
}

bool BlockedOn(const planning::OccupancyGrid& g, const Vector2d& p) {
  const auto c = g.WorldToCell(p.x(), p.y());
  return !c || g.IsBlocked(*c);
}

NavigationMap::NavigationMap(planning::OccupancyGrid raw, double inflation_m,
                             double field_truncation_m)
    : raw_(std::move(raw)), inflation_m_(inflation_m) {
  if (!std::isfinite(inflation_m) || inflation_m < 0.0) {
    throw std::invalid_argument(
        fmt::format("NavigationMap: inflation_m {} is not >= 0", inflation_m));
  }
  inflated_ = planning::Inflate(raw_, inflation_m);
  // The map's edge is a wall: nothing is known beyond it, and the body stays on the map.
  // A cell is blocked when the centre of the cell beyond the edge is within the
  // inflation (Inflate's rule, with the outside occupied).
  const int band = planning::InflationCells(inflation_m, raw_.resolution_m());
  const int w = raw_.width(), h = raw_.height();
  for (int r = 0; r < h; ++r) {
    for (int c = 0; c < w; ++c) {
      if (std::min({c, r, w - 1 - c, h - 1 - r}) < band &&
          inflated_.at({c, r}) == planning::Cell::kFree) {
        inflated_.set({c, r}, planning::Cell::kOccupied);
      }
    }
  }
  smoother_ = std::make_unique<planning::PathSmoother>(raw_, inflated_);
  field_ = estimation::DistanceGrid::FromOccupancyGrid(raw_, field_truncation_m);
}

NavigatorConfig::NavigatorConfig() : localizer(DefaultLocalizerOptions()) {}

estimation::LocalizerOptions NavigatorConfig::DefaultLocalizerOptions() {
  estimation::LocalizerOptions o;
  o.lost_after_s = 1.0;  // five map periods without a usable match: stop
  o.scan_odometry_every = 2;
  return o;
}

const params::Schema<NavigatorConfig>& NavigatorConfigSchema() {
  using C = NavigatorConfig;
  static const params::Schema<C> s =
      params::Schema<C>(
          "navigator",
          "The navigator (strnav/navigation/navigator.h): cruise speed, margin, where "
          "its pose comes from, and the vehicle, controller and localizer configs.")
          .Number("speed_mps", &C::speed_mps, "m/s", params::AboveUpTo(0.0, 100.0),
                  "cruise speed, at most the vehicle's max_speed_mps")
          .Number("margin_m", &C::margin_m, "m", params::Between(0.0, 10.0),
                  "clearance planned beyond the half-width D_s")
          .Enum("pose_source", &C::pose_source,
                {{PoseSource::kLocalizer, "localizer"}, {PoseSource::kExternal, "external"}},
                "its dual-layer localizer, or a pose given with each tick")
          .Nested("vehicle", &C::vehicle, vehicle::VehicleConfigSchema(), "the vehicle")
          .Nested("controller", &C::controller, vehicle::ControllerConfigSchema(),
                  "the tracking controller")
          .Nested("localizer", &C::localizer, estimation::LocalizerOptionsSchema(),
                  "the dual-layer localizer")
          .Rule([](const C& c) -> std::string {
            if (c.speed_mps > c.vehicle.ackermann.max_speed_mps) {
              return fmt::format("speed_mps: {} is above the vehicle's max_speed_mps {}",
                                 c.speed_mps, c.vehicle.ackermann.max_speed_mps);
            }
            return "";
          });
  return s;
}

NavigatorConfig LoadNavigatorConfig(const std::string& path, const NavigatorConfig& base) {
  return NavigatorConfigSchema().Load(path, base);
}

vehicle::ControllerConfig NavigatorConfig::TrackingController() const {
  vehicle::ControllerConfig c = controller;
  c.vehicle = vehicle.ackermann;
  c.vehicle.max_speed_mps = std::min(c.vehicle.max_speed_mps, 1.25 * speed_mps);
  return c;
}

const char* ToString(Mode mode) {
  switch (mode) {
    case Mode::kIdle:
      return "idle";
    case Mode::kManeuvering:
      return "maneuvering";
    case Mode::kStoppingToReplan:
      return "stopping_to_replan";
    case Mode::kTracking:
      return "tracking";
    case Mode::kSlowed:
      return "slowed";
    case Mode::kWaiting:
      return "waiting";
    case Mode::kFinished:
      return "finished";
  }
  return "?";
}

const char* ToString(EventKind kind) {
  switch (kind) {
    case EventKind::kGoalUnreachable:
      return "goal_unreachable";
    case EventKind::kRoutePlanned:
      return "route_planned";
    case EventKind::kManeuverPlanned:
      return "maneuver_planned";
    case EventKind::kNoManeuver:
      return "no_maneuver";
    case EventKind::kManeuverOffTrack:
      return "maneuver_off_track";
    case EventKind::kCornerManeuver:
      return "corner_maneuver";
    case EventKind::kKinematicRoute:
      return "kinematic_route";
    case EventKind::kRouteOffTrack:
      return "route_off_track";
    case EventKind::kDetour:
      return "detour";
    case EventKind::kSlowDown:
      return "slow_down";
    case EventKind::kBackToSpeed:
      return "back_to_speed";
    case EventKind::kWait:
      return "wait";
    case EventKind::kResume:
      return "resume";
    case EventKind::kProtectiveStop:
      return "protective_stop";
    case EventKind::kLocalization:
      return "localization";
    case EventKind::kMapCorrection:
      return "map_correction";
    case EventKind::kControllerFallback:
      return "controller_fallback";
    case EventKind::kControllerSolving:
      return "controller_solving";
    case EventKind::kArrived:
      return "arrived";
    case EventKind::kRetry:
      return "retry";
    case EventKind::kGaveUp:
      return "gave_up";
    case EventKind::kFinished:
      return "finished";
  }
  return "?";
}

class Navigator::Impl {
 public:
  Impl(const NavigatorConfig& config, const NavigationMap& map, const vehicle::Pose2& start);

  void SetGoals(std::vector<Vector2d> goals) { new_goals_ = std::move(goals); }
  void AddOdometry(const msg::Odometry& o) {
    if (localizer_) localizer_->AddOdometry(o);
  }
  void AddImu(const msg::Imu& m) {
    if (localizer_) localizer_->AddImu(m, c_.q_base_imu);
  }
  void AddScan(const msg::LaserScan& scan) {
    if (!localizer_) return;
    const auto r = localizer_->AddScan(scan, c_.T_base_laser);
    if (r) max_jump_m_ = std::max(max_jump_m_, r->correction_m());
  }
  void SetObstacles(std::vector<Obstacle> obstacles) { obstacles_ = std::move(obstacles); }
  TickOutput Tick(const TickInput& in);

  Mode mode() const { return mode_; }
  const NavigatorStats& stats() const { return stats_; }
  const vehicle::ReferenceTrajectory& reference() const { return ref_; }
  long reference_revision() const { return reference_revision_; }
  const vehicle::PathFollower* maneuver() const {
    return maneuver_.empty() ? nullptr : &maneuver_[std::min(stretch_, maneuver_.size() - 1)];
  }
  const estimation::DualLayerLocalizer* localizer() const { return localizer_.get(); }

 private:
  // How the end-of-leg check left the leg.
  enum class LegState { kDriving, kReached, kRetry, kFailed };

  void Emit(EventKind kind, std::string text, std::vector<Vector2d> path = {});
  bool BodyHits(const vehicle::Pose2& q, double clearance_m) const;
  // The body's gap to the map (m) when it brakes from pose q at the measured speed, by
  // the distance field's gradient along the heading (kMapGuardGap_m).
  double GapIfStoppedNow(const vehicle::Pose2& q) const;
  bool Blocked(const Vector2d& p) const { return BlockedOn(map_.inflated(), p); }
  double RouteCurvature() const {
    return kCurvatureShare * vehicle::MaxCurvature(c_.vehicle.ackermann);
  }
  const planning::PathSmoother& TightSmoother();
  bool PlanLeg();
  void PlanManeuver(double s_from = 0.0);
  bool PlanKinematicRoute(const std::string& why);
  void StartTracking();
  void TrackPath(const std::vector<Vector2d>& path, const std::string& note);
  void HandOverToTracker();
  void HoldHere();
  void RetimeFromHere(double max_speed_mps = 0.0);
  void SetReference(vehicle::ReferenceTrajectory r);
  std::vector<Vector2d> RouteAhead(double length_m = std::numeric_limits<double>::infinity()) const;
  void TimeAlong(const std::vector<Vector2d>& path, planning::ReferenceOptions rr);
  void FollowRoute(const Vector2d& p);
  void Avoid(const Vector2d& p);
  vehicle::Pose2 Localize(const TickInput& in);
  vehicle::TrackingCommand Command(const vehicle::Pose2& meas, std::string* source);
  void Safety(vehicle::TrackingCommand* cmd);
  Vector2d CrawlTarget() const;
  LegState LegEnd();

  const NavigatorConfig c_;
  const NavigationMap& map_;
  const vehicle::VehicleConfig& vc_;
  const double body_r_;  // D_s: the body lies within this of its centre
  std::unique_ptr<planning::GridPlanner> planner_;
  planning::PlannerOptions po_;
  // The map inflated by D_s + kTightMargin_m only, and a smoother checking on it (built
  // on first use; it shares the map's distance field): for routes along a narrow lane,
  // where no smooth path keeps the full margin.
  std::unique_ptr<planning::OccupancyGrid> tight_;
  std::unique_ptr<planning::PathSmoother> tight_smoother_;
  std::unique_ptr<vehicle::TrackingController> controller_;
  vehicle::AckermannParams maneuver_vehicle_;
  // Localization.
  bool recovering_ = false;  // lost: the map layer searches a wider window
  std::unique_ptr<estimation::DualLayerLocalizer> localizer_;
  double max_jump_m_ = 0.0;  // the largest map-layer correction since the last tick
  double last_meas_yaw_ = 0.0;
  vehicle::Pose2 pose_;  // the pose it plans and tracks from (Localize)
  vehicle::CommandSource last_source_ = vehicle::CommandSource::kOptimal;
  estimation::LocalizationStatus last_status_ = estimation::LocalizationStatus::kTracking;
  std::vector<Obstacle> obstacles_;
  NavigatorStats stats_;
  // The tick.
  double t_ = 0.0;
  int tick_ = 0;
  double meas_v_ = 0.0, meas_steer_ = 0.0;  // this tick's measured speed and steering
  TickOutput* out_ = nullptr;
  Mode mode_ = Mode::kIdle, reported_mode_ = Mode::kIdle;
  // The goals and the current leg.
  std::vector<Vector2d> goals_;
  std::optional<std::vector<Vector2d>> new_goals_;  // SetGoals, applied by the next tick
  double last_tick_s_ = -std::numeric_limits<double>::infinity();
  size_t leg_ = 0;
  bool leg_active_ = false;
  int retries_ = 0;
  double t_leg0_ = 0.0;  // when the leg was last planned
  planning::PlanResult plan_;
  std::vector<vehicle::PathFollower> maneuver_;
  double s_entry_ = 0.0;
  size_t stretch_ = 0;
  bool guarding_ = false;  // the protective stop holds
  int maneuver_replans_ = 0, corner_maneuvers_ = 0, kinematic_routes_ = 0;
  // Stops to plan again off the route (kRouteOffTrack) on leg route_replans_leg_.
  int route_replans_ = 0;
  size_t route_replans_leg_ = 0;
  bool replan_leg_ = false;  // kStoppingToReplan: plan the leg, not a manoeuvre
  // The last forward stretch of a kinematic route (PlanKinematicRoute), tracked after
  // the manoeuvre of the stretches before it.
  std::vector<Vector2d> kinematic_tail_;
  int clear_checks_ = 0;        // avoidance checks in a row that found the way clear, waiting
  double maneuver_from_ = 0.0;  // the manoeuvre's target lies a few metres past this
  planning::ReferenceOptions ro_;
  vehicle::ReferenceTrajectory ref_;
  long reference_revision_ = 0;  // SetReference calls
  // The command layer's limits on the tracker's command (the catch-up cap and the
  // crawl steering, vehicle/command_limits.h), with the missions' values.
  vehicle::CommandLimiter limiter_;
  std::vector<Vector2d> current_path_;
  // The estimate's arc length on current_path_, followed tick by tick by a windowed
  // search (a route that passes near itself must not make it jump to another stretch).
  double route_s_ = 0.0;
};

Navigator::Impl::Impl(const NavigatorConfig& config, const NavigationMap& map,
                      const vehicle::Pose2& start)
    : c_(config),
      map_(map),
      vc_(c_.vehicle),
      body_r_(c_.vehicle.half_width_m),
      limiter_(c_.vehicle.ackermann, vehicle::CommandLimitOptions::Missions()) {
  NavigatorConfigSchema().Validate(c_);
  if (std::abs(map_.inflation_m() - (vc_.half_width_m + c_.margin_m)) > 1e-9) {
    throw std::invalid_argument(
        fmt::format("navigator: the map is inflated by {} m, not the half-width + margin_m = {} m",
                    map_.inflation_m(), vc_.half_width_m + c_.margin_m));
  }
  if (!map_.raw().WorldToCell(start.x_m, start.y_m)) {
    throw std::invalid_argument(
        fmt::format("navigator: the start ({}, {}) is outside the map", start.x_m, start.y_m));
  }
  controller_ = vehicle::CreateController(c_.TrackingController());
  controller_->Reset();
  planner_ = std::make_unique<planning::GridPlanner>(map_.inflated());
  po_.kind = planning::PlannerKind::kImproved;
  maneuver_vehicle_ = vc_.ackermann;
  maneuver_vehicle_.max_steer_rad *= kManeuverLockShare;
  // The map layer: scan-to-map (Ceres on the map's distance field, scan_to_map.h);
  // while localization is lost, with a wider search window to find the robot again.
  estimation::MapMatcher matcher = [this](const std::vector<Vector2d>& points,
                                          const opt::SE2& prediction) {
    estimation::ScanToMapOptions o;
    if (recovering_) {
      o.search_below_inliers = 1.0;
      o.search_window_m = 1.5;
      o.search_window_rad = 0.5;
      o.search_step_rad = 0.02;
      o.max_jump_m = 2.0;
    }
    return estimation::MatchOnMap(map_.field(), points, prediction, o);
  };
  if (c_.pose_source == PoseSource::kLocalizer) {
    localizer_ = std::make_unique<estimation::DualLayerLocalizer>(
        opt::SE2(start.x_m, start.y_m, start.yaw_rad), matcher, c_.localizer);
  }
  last_meas_yaw_ = start.yaw_rad;
  pose_ = start;
}

void Navigator::Impl::Emit(EventKind kind, std::string text, std::vector<Vector2d> path) {
  Event e;
  e.t_s = t_;
  e.kind = kind;
  e.from = reported_mode_;
  e.to = mode_;
  reported_mode_ = mode_;
  e.leg = static_cast<int>(leg_);
  e.text = std::move(text);
  e.path = std::move(path);
  out_->events.push_back(std::move(e));
}

double Navigator::Impl::GapIfStoppedNow(const vehicle::Pose2& q) const {
  Vector2d grad;
  const double gap = map_.smoother().Clearance(BodyCentre(vc_.ackermann, q), &grad) - body_r_;
  const double rate = meas_v_ * grad.dot(Vector2d(std::cos(q.yaw_rad), std::sin(q.yaw_rad)));
  const double t_stop = std::abs(meas_v_) / ro_.max_accel_mps2 + kStopLatency_s;
  return gap + std::min(0.0, rate) * t_stop;
}

bool Navigator::Impl::BodyHits(const vehicle::Pose2& q, double clearance_m) const {
  return map_.smoother().Clearance(BodyCentre(vc_.ackermann, q)) < body_r_ + clearance_m;
}

const planning::PathSmoother& Navigator::Impl::TightSmoother() {
  if (!tight_smoother_) {
    tight_ = std::make_unique<planning::OccupancyGrid>(
        planning::Inflate(map_.raw(), vc_.half_width_m + std::min(kTightMargin_m, c_.margin_m)));
    tight_smoother_ = std::make_unique<planning::PathSmoother>(map_.smoother(), *tight_);
  }
  return *tight_smoother_;
}

TickOutput Navigator::Impl::Tick(const TickInput& in) {
  if (!std::isfinite(in.t_s) || !std::isfinite(in.speed_mps) || !std::isfinite(in.steer_rad)) {
    throw std::invalid_argument("navigator: Tick: a non-finite time, speed or steering angle");
  }
  if (in.t_s < last_tick_s_) {
    throw std::invalid_argument(fmt::format(
        "navigator: Tick: time {} s is before the last tick's {} s", in.t_s, last_tick_s_));
  }
  if (!localizer_ && !(in.pose && std::isfinite(in.pose->x_m) && std::isfinite(in.pose->y_m) &&
                       std::isfinite(in.pose->yaw_rad))) {
    throw std::invalid_argument("navigator: PoseSource::kExternal needs a finite TickInput::pose");
  }
  last_tick_s_ = in.t_s;
  TickOutput out;
  out_ = &out;
  struct Clear {  // out_ points at `out` for this call only
    TickOutput** p;
    ~Clear() { *p = nullptr; }
  } clear{&out_};
  t_ = in.t_s;
  meas_v_ = in.speed_mps;
  meas_steer_ = in.steer_rad;
  if (new_goals_) {  // SetGoals: the current leg is dropped
    goals_ = std::move(*new_goals_);
    new_goals_.reset();
    leg_ = 0;
    retries_ = 0;
    leg_active_ = false;
  }
  // The end of the leg, judged on the pose of the previous tick, and the next leg.
  if (leg_active_) {
    const LegState state = LegEnd();
    if (state != LegState::kDriving) leg_active_ = false;
    if (state == LegState::kReached || state == LegState::kFailed) {
      ++leg_;
      retries_ = 0;
    }
  }
  while (!leg_active_ && leg_ < goals_.size()) {
    leg_active_ = PlanLeg();
    if (!leg_active_) {
      ++leg_;
      retries_ = 0;
    }
  }
  if (!leg_active_) {
    if (mode_ != Mode::kFinished) {
      mode_ = Mode::kFinished;
      Emit(EventKind::kFinished, "");
    }
    out.v_mps = 0.0;
    out.steer_rad = in.steer_rad;
    out.mode = mode_;
    out.leg = static_cast<int>(leg_);
    out.pose = pose_;
    return out;
  }
  const vehicle::Pose2 meas = Localize(in);
  if (IsTracking(mode_)) FollowRoute({meas.x_m, meas.y_m});
  if (IsTracking(mode_) && tick_ % kAvoidEvery == 0) Avoid({meas.x_m, meas.y_m});
  std::string source;
  vehicle::TrackingCommand cmd = Command(meas, &source);
  Safety(&cmd);
  ++tick_;
  out.v_mps = cmd.v_mps;
  out.steer_rad = cmd.steer_rad;
  out.source = source;
  out.solve_time_s = cmd.solve_time_s;
  out.mode = mode_;
  out.leg = static_cast<int>(leg_);
  out.pose = meas;
  out.protective_stop = guarding_;
  return out;
}

// Plans the current leg from where the robot stands; false when the goal is
// unreachable (the leg is skipped).
bool Navigator::Impl::PlanLeg() {
  const vehicle::Pose2& q = pose_;
  const Vector2d pos(q.x_m, q.y_m);
  const Vector2d goal = goals_[leg_];
  // Where the route may start: the robot's position, or, when tracking error left it
  // in the inflated margin, the nearest free cell within 1.5 m.
  const Vector2d free_from = NearestFree(map_.inflated(), pos, 1.5).value_or(pos);
  // Plan from a point ahead of the robot when the way ahead is free (2 m of straight
  // leave the smoother room for a turn at the minimum radius; else 1 m) and the plan
  // leaves within 60 degrees of the heading: the tracker drives on from where it is.
  planning::PlanResult pr;
  bool aligned = false;
  for (double ahead_m : {2.0, 1.0}) {
    if (Blocked(pos) || aligned) break;
    const Vector2d ahead = pos + ahead_m * Vector2d(std::cos(q.yaw_rad), std::sin(q.yaw_rad));
    bool free = true;
    for (double f = 0.0; f <= 1.0 && free; f += 0.05) free = !Blocked(pos + f * (ahead - pos));
    if (!free) continue;
    pr = planner_->PlanWorld(ahead, goal, po_);
    if (pr.status != planning::PlanStatus::kSolved) break;
    const Vector2d d0 =
        pr.points_m.size() >= 2 ? Vector2d(pr.points_m[1] - pr.points_m[0]) : Vector2d(ahead - pos);
    aligned =
        std::abs(std::remainder(std::atan2(d0.y(), d0.x()) - q.yaw_rad, 2 * M_PI)) <= M_PI / 3;
  }
  if (!aligned) pr = planner_->PlanWorld(free_from, goal, po_);
  if (pr.status != planning::PlanStatus::kSolved) {
    Emit(EventKind::kGoalUnreachable,
         fmt::format("goal {} ({:.1f}, {:.1f}) unreachable: {} -- skipped", leg_ + 1, goal.x(),
                     goal.y(), pr.message));
    return false;
  }
  plan_ = pr;
  maneuver_.clear();
  s_entry_ = 0.0;
  guarding_ = false;
  maneuver_replans_ = corner_maneuvers_ = kinematic_routes_ = 0;  // the leg's counts start here
  kinematic_tail_.clear();
  replan_leg_ = false;
  if (!aligned) PlanManeuver();
  t_leg0_ = t_;
  ro_ = {};
  ro_.max_speed_mps = c_.speed_mps;
  ro_.max_lateral_accel_mps2 = kLateralAccel_mps2;
  ro_.dt_s = kReferenceStep_s;
  SetReference({});
  current_path_.clear();
  route_s_ = 0.0;
  stretch_ = 0;
  if (maneuver_.empty()) {
    mode_ = Mode::kTracking;
    StartTracking();
  }
  return true;
}

// A manoeuvre first (forward and reverse arcs, planning/maneuver.h) onto the plan, a
// few metres along it and along its direction there.
void Navigator::Impl::PlanManeuver(double s_from) {
  maneuver_from_ = s_from;
  const double plan_length = planning::PolylineLength(plan_.points_m);
  for (const double clearance : kManeuverClearances_m) {
    for (double s_e : {2.5, 1.5, 4.0}) {
      s_e = std::min(s_from + s_e, std::max(s_from + 0.5, 0.8 * plan_length));
      const std::vector<Vector2d> rest = planning::PolylineFrom(plan_.points_m, s_e);
      const Vector2d dir = rest[1] - rest[0];
      const vehicle::Pose2 entry{rest[0].x(), rest[0].y(), std::atan2(dir.y(), dir.x())};
      const planning::ManeuverResult mr =
          planning::PlanManeuver(pose_, entry, maneuver_vehicle_,
                                 [&](const vehicle::Pose2& q) { return BodyHits(q, clearance); });
      if (!mr.found) continue;
      for (const auto& seg : mr.segments)
        maneuver_.emplace_back(vc_.ackermann, seg.poses, seg.reverse);
      std::vector<Vector2d> drawn;
      for (const auto& seg : mr.segments)
        for (const auto& q : seg.poses) drawn.emplace_back(q.x_m, q.y_m);
      ++stats_.maneuvers;
      s_entry_ = s_e;
      mode_ = Mode::kManeuvering;
      Emit(
          EventKind::kManeuverPlanned,
          fmt::format("manoeuvre onto the route first: {:.1f} m in {} stretch{} ({} gear change{}, "
                      "{} expansions)",
                      mr.length_m, mr.segments.size(), mr.segments.size() > 1 ? "es" : "",
                      mr.gear_changes, mr.gear_changes == 1 ? "" : "s", mr.expansions),
          std::move(drawn));
      return;
    }
  }
  Emit(EventKind::kNoManeuver, "no manoeuvre onto the route found: the tracker drives from here");
}

// A kinematic route from the robot's pose to the goal, where no smooth route exists:
// Hybrid A* (planning/hybrid_astar.h) forward and reverse at the route curvature, its
// body disc the margin off the map (else kTightMargin_m), arriving in any heading. Its
// stretches up to the last forward one become the manoeuvre; that one is tracked
// (kinematic_tail_). False when none is found.
bool Navigator::Impl::PlanKinematicRoute(const std::string& why) {
  const Vector2d goal = goals_[leg_];
  planning::HybridAStarOptions o = planning::HybridAStarOptions::AnyHeadingPlanner();
  o.goal_position_tol_m = 0.5 * kArrival_m;
  o.max_expansions = kKinematicExpansions;
  o.max_length_m = std::max(20.0, 3.0 * planning::PolylineLength(plan_.points_m));
  vehicle::AckermannParams kin = vc_.ackermann;
  kin.max_steer_rad = std::atan(RouteCurvature() * kin.wheelbase_m);
  const vehicle::Pose2 goal_pose{goal.x(), goal.y(), 0.0};
  for (const double clearance : {c_.margin_m, std::min(kTightMargin_m, c_.margin_m)}) {
    const planning::CircleFootprint fp = planning::CircleFootprint::Disc(kin, body_r_ + clearance);
    const planning::ObstacleDistance od(planning::ReferencePointSpace(map_.raw(), fp), goal.x(),
                                        goal.y(), o.xy_resolution_m);
    const planning::HybridAStarResult r = planning::PlanHybridAStar(
        pose_, goal_pose, kin, [&](const vehicle::Pose2& q) { return BodyHits(q, clearance); }, o,
        &od);
    if (!r.found) continue;
    ++stats_.kinematic_routes;
    maneuver_.clear();
    stretch_ = 0;
    kinematic_tail_.clear();
    const size_t n = r.segments.size();
    // The tracked stretch; none when the robot stands at the goal already.
    const size_t tail = n == 0 || r.segments.back().reverse ? n : n - 1;
    std::vector<Vector2d> drawn;
    for (size_t i = 0; i < n; ++i) {
      if (i < tail)
        maneuver_.emplace_back(vc_.ackermann, r.segments[i].poses, r.segments[i].reverse);
      for (const auto& q : r.segments[i].poses) {
        drawn.emplace_back(q.x_m, q.y_m);
        if (i == tail) kinematic_tail_.push_back(drawn.back());
      }
    }
    if (kinematic_tail_.empty()) kinematic_tail_ = {goal};  // it arrives in reverse, or is there
    if (!maneuver_.empty()) mode_ = Mode::kManeuvering;
    Emit(EventKind::kKinematicRoute,
         fmt::format("no smooth route ({}): kinematic route {:.1f} m, {} gear change{}, clearance "
                     "{:.2f} m ({} expansions, {:.0f} ms)",
                     why, r.length_m, r.gear_changes, r.gear_changes == 1 ? "" : "s", clearance,
                     r.expansions, r.time_s * 1e3),
         std::move(drawn));
    return true;
  }
  return false;
}

// The tracked leg from the robot's position: smoothed and timed.
void Navigator::Impl::StartTracking() {
  const Vector2d p0(pose_.x_m, pose_.y_m);
  std::vector<Vector2d> path = {p0};
  if (!kinematic_tail_.empty()) {  // a kinematic route's last forward stretch: as it is
    for (const Vector2d& p : kinematic_tail_)
      if ((p - path.back()).norm() > 1e-3) path.push_back(p);
    kinematic_tail_.clear();
    if (path.size() < 2) path.push_back(goals_[leg_]);
    TrackPath(path, " (the kinematic route's last forward stretch)");
    return;
  }
  if (s_entry_ <= 0.0) {  // no manoeuvre: the plan from its start
    path.insert(path.end(), plan_.points_m.begin(), plan_.points_m.end());
  } else {
    const std::vector<Vector2d> rest = planning::PolylineFrom(plan_.points_m, s_entry_);
    path.insert(path.end(), rest.begin() + 1, rest.end());
  }
  planning::SmootherOptions so;
  so.max_curvature_inv_m = RouteCurvature();
  so.clearance_m = body_r_ + c_.margin_m + 0.1;
  // Where the route cannot turn at that curvature without leaving the free space (a
  // tight turn in a narrow aisle), the smoother keeps the pruned A* polyline, whose
  // corners no car can follow: then a smaller clearance is tried (a tighter curvature
  // would be beyond what the plant follows), and a manoeuvre past the corner below.
  planning::SmoothResult sr = map_.smoother().Smooth(path, so);
  if (!sr.smoothed) {
    so.clearance_m = body_r_ + c_.margin_m;
    sr = map_.smoother().Smooth(path, so);
  }
  if (!sr.smoothed) sr = TightSmoother().Smooth(path, so);  // on the tight grid
  if (sr.smoothed) path = sr.points_m;
  if (!sr.smoothed && kinematic_routes_ < kKinematicRoutes) {
    ++kinematic_routes_;
    if (PlanKinematicRoute(sr.message)) {
      if (maneuver_.empty()) StartTracking();  // all forward: tracked from here
      return;
    }
  }
  if (!sr.smoothed && corner_maneuvers_ < kCornerManeuvers) {
    // The pruned polyline has a corner no smooth path within the free space gets
    // round (a turn into a narrow aisle): a manoeuvre, with reverse arcs, past it.
    const double s_corner = FirstCorner(path);
    if (s_corner > 0.0) {
      ++corner_maneuvers_;
      plan_.points_m = path;
      maneuver_.clear();
      stretch_ = 0;
      PlanManeuver(s_corner);
      if (!maneuver_.empty()) {
        Emit(EventKind::kCornerManeuver,
             fmt::format("the route cannot be smoothed round its corner {:.1f} m ahead ({}): "
                         "manoeuvring past it",
                         s_corner, sr.message));
        return;
      }
      s_entry_ = 0.0;
    }
  }
  TrackPath(path, sr.smoothed ? "" : " (not smoothed: " + sr.message + ")");
}

// The leg's route from here: timed (the reference) and tracked. `note` ends its event.
void Navigator::Impl::TrackPath(const std::vector<Vector2d>& path, const std::string& note) {
  ro_.start_speed_mps = std::clamp(meas_v_, 0.0, c_.speed_mps);
  SetReference(planning::MakeReference(path, ro_, t_, fmt::format("leg{}", leg_ + 1)));
  const double length = ref_.length_m();
  const Vector2d goal = goals_[leg_];
  current_path_ = path;
  route_s_ = 0.0;  // it starts where the robot is
  Emit(EventKind::kRoutePlanned,
       fmt::format("goal {} ({:.1f}, {:.1f}): planned {:.1f} m ({:.1f} ms), reference {:.1f} s{}",
                   leg_ + 1, goal.x(), goal.y(), length, plan_.summary.total_time_s * 1e3,
                   ref_.end_time_s() - t_, note),
       path);
  out_->events.back().reference = std::make_shared<const vehicle::ReferenceTrajectory>(ref_);
}

// Stop and wait. While tracking at speed, the reference brings the robot to a stop
// along its path at the reference's deceleration (a hold at the pose where it is now
// would lie behind it by the time it stops, and the tracker would swerve back to
// it); otherwise the reference holds the current pose.
void Navigator::Impl::HoldHere() {
  const bool tracking = IsTracking(mode_);
  mode_ = Mode::kWaiting;
  ++stats_.waits;
  const double v = meas_v_;
  if (tracking && v > 0.1 && current_path_.size() >= 2) {
    const double stop_m = v * v / (2.0 * ro_.max_accel_mps2);
    const std::vector<Vector2d> ahead = RouteAhead(stop_m);
    if (planning::PolylineLength(ahead) > 0.5 * stop_m) {
      planning::ReferenceOptions rr = ro_;
      rr.max_accel_mps2 = 1.2 * ro_.max_accel_mps2;  // room to stop within stop_m
      TimeAlong(ahead, rr);
      return;
    }
  }
  const vehicle::Pose2& q = pose_;
  std::vector<vehicle::ReferenceState> hold(2);
  hold[0].t_s = t_;
  hold[1].t_s = t_ + 1e3;
  for (auto& h : hold) {
    h.x_m = q.x_m;
    h.y_m = q.y_m;
    h.yaw_rad = q.yaw_rad;
  }
  SetReference(vehicle::ReferenceTrajectory(hold, ref_.name()));
}

// The reference along the rest of current_path_ from the robot's projection on it.
void Navigator::Impl::RetimeFromHere(double max_speed_mps) {
  planning::ReferenceOptions rr = ro_;
  if (max_speed_mps > 0.0) rr.max_speed_mps = std::min(rr.max_speed_mps, max_speed_mps);
  TimeAlong(RouteAhead(), rr);
}

void Navigator::Impl::SetReference(vehicle::ReferenceTrajectory r) {
  ref_ = std::move(r);
  ++reference_revision_;
  limiter_.Reset();
}

std::vector<Vector2d> Navigator::Impl::RouteAhead(double length_m) const {
  const std::vector<Vector2d> rest = planning::PolylineFrom(current_path_, route_s_);
  return std::isfinite(length_m) ? planning::PolylineUpTo(rest, length_m) : rest;
}

void Navigator::Impl::TimeAlong(const std::vector<Vector2d>& path, planning::ReferenceOptions rr) {
  rr.start_speed_mps = std::clamp(meas_v_, 0.0, c_.speed_mps);  // the wheel encoders'
  SetReference(planning::MakeReference(path, rr, t_, ref_.name()));
}

// The estimate moves at most a few centimetres along the route per tick; localization
// corrections (kidnap, recovery) up to about 2 m.
void Navigator::Impl::FollowRoute(const Vector2d& p) {
  constexpr double kBack_m = 2.0, kAhead_m = 3.0;
  if (current_path_.size() >= 2)
    route_s_ = planning::ProjectArcLength(current_path_, p, route_s_, kBack_m, kAhead_m);
}

// Local avoidance (Eq. 8 detour) on the obstacles it is told of.
void Navigator::Impl::Avoid(const Vector2d& p) {
  std::vector<planning::MovingObstacle> obs;
  for (const Obstacle& o : obstacles_) {
    if ((o.position_m - p).norm() < kAvoidRange_m)
      obs.push_back({o.position_m, o.velocity_mps, o.radius_m});
  }
  planning::AvoidanceOptions ao;
  ao.robot_radius_m = body_r_;
  ao.speed_mps = std::max(0.3, meas_v_);
  // No tighter than the smoothed route (a detour next to a corner could be).
  ao.max_curvature_inv_m = RouteCurvature();
  const double s_robot = route_s_;
  const planning::AvoidanceResult av =
      planning::AvoidMovingObstacles(current_path_, s_robot, obs, &map_.inflated(), ao);
  const bool waiting = mode_ == Mode::kWaiting;
  // While localization is lost the wait goes on whatever the obstacles do.
  const bool lost = localizer_ && localizer_->status() == estimation::LocalizationStatus::kLost;
  clear_checks_ = waiting && !av.blocked && !lost ? clear_checks_ + 1 : 0;
  if (waiting && (lost || (clear_checks_ < kClearChecks && !av.replaced))) return;
  if (waiting && !av.blocked) {  // the way is clear again: go on along the path
    mode_ = Mode::kTracking;
    RetimeFromHere();
    Emit(EventKind::kResume, "the way is clear: going on");
  } else if (mode_ == Mode::kSlowed && !av.blocked) {
    mode_ = Mode::kTracking;
    RetimeFromHere();
    Emit(EventKind::kBackToSpeed, "the way is clear: back to speed");
  } else if (av.replaced) {
    mode_ = Mode::kTracking;
    ++stats_.detours;
    current_path_ = av.path_m;
    FollowRoute(p);  // the detour leaves the route ahead of the robot
    RetimeFromHere();
    Emit(EventKind::kDetour,
         fmt::format("moving obstacle ahead: detour with offset {:+.1f} m", av.offset_m),
         av.path_m);
  } else if (av.blocked && !waiting && av.conflict_s_m - s_robot > kSlowDownAhead_m) {
    // No detour clears it, but the conflict is far ahead: slow down (the pedestrian
    // may well cross first; the prediction at the lower speed says so next time).
    if (mode_ != Mode::kSlowed) {
      mode_ = Mode::kSlowed;
      RetimeFromHere(kSlowShare * c_.speed_mps);
      Emit(EventKind::kSlowDown,
           fmt::format("moving obstacle ahead, no detour: slowing down ({:.1f} m to the conflict)",
                       av.conflict_s_m - s_robot));
    }
  } else if (av.blocked && !waiting) {
    // No detour clears it: stop and wait (re-checked every 0.5 s).
    HoldHere();
    Emit(EventKind::kWait,
         "moving obstacle ahead, no detour: stopping to wait (" + av.message + ")");
  }
}

// The pose it plans and tracks from this tick.
vehicle::Pose2 Navigator::Impl::Localize(const TickInput& in) {
  vehicle::Pose2 meas;
  if (localizer_) {
    if (max_jump_m_ > kReportedJump_m) {
      Emit(EventKind::kMapCorrection,
           fmt::format("map layer: the pose corrected by {:.2f} m", max_jump_m_));
    }
    max_jump_m_ = 0.0;
    localizer_->Update(t_);
    recovering_ = localizer_->status() == estimation::LocalizationStatus::kLost;
    const opt::SE2 T = localizer_->T_map_base();
    meas = {T.x(), T.y(), last_meas_yaw_ + std::remainder(T.angle() - last_meas_yaw_, 2 * M_PI)};
    if (localizer_->status() != last_status_) {
      last_status_ = localizer_->status();
      if (last_status_ == estimation::LocalizationStatus::kLost) ++stats_.localization_losses;
      Emit(EventKind::kLocalization,
           fmt::format("localization {}", estimation::ToString(last_status_)));
    }
  } else {
    meas = *in.pose;  // checked by Tick
  }
  last_meas_yaw_ = meas.yaw_rad;
  pose_ = meas;
  return meas;
}

// The manoeuvre's follower, then (on the route) the tracking controller.
vehicle::TrackingCommand Navigator::Impl::Command(const vehicle::Pose2& meas, std::string* source) {
  vehicle::TrackingCommand cmd;
  *source = "maneuver";
  if (route_replans_leg_ != leg_) {
    route_replans_leg_ = leg_;
    route_replans_ = 0;
  }
  if (mode_ == Mode::kManeuvering && maneuver_replans_ < kManeuverReplans) {
    const double off = maneuver_[stretch_].CrossTrack(meas);
    if (off > kManeuverOffTrack_m) {
      mode_ = Mode::kStoppingToReplan;
      // Off a kinematic route's manoeuvre: the leg is planned again (a manoeuvre onto
      // the grid route would lead back to the route that could not be smoothed).
      replan_leg_ = !kinematic_tail_.empty() && route_replans_ < kRouteReplans;
      Emit(EventKind::kManeuverOffTrack,
           fmt::format("{:.2f} m off the manoeuvre: stopping to plan {} again", off,
                       replan_leg_ ? "the leg" : "it"));
    }
  }
  if (IsTracking(mode_) && mode_ != Mode::kWaiting && route_replans_ < kRouteReplans &&
      current_path_.size() >= 2) {
    const double off =
        (planning::PointAtArcLength(current_path_, route_s_) - Vector2d(meas.x_m, meas.y_m)).norm();
    const bool far_off = off > std::max(kRouteOffTrackMin_m, kRouteOffTrackShare * c_.margin_m);
    const double gap = off > kRouteOffTrackMin_m ? GapIfStoppedNow(meas) : kMapGuardGap_m;
    if (far_off || gap < kMapGuardGap_m) {
      mode_ = Mode::kStoppingToReplan;
      replan_leg_ = true;
      Emit(EventKind::kRouteOffTrack,
           far_off ? fmt::format("{:.2f} m off the route: stopping to plan the leg again", off)
                   : fmt::format("{:.2f} m off the route, heading into the map (a gap of {:.2f} m "
                                 "if it braked now): stopping to plan the leg again",
                                 off, std::max(0.0, gap)));
    }
  }
  if (mode_ == Mode::kStoppingToReplan) {
    cmd.v_mps = 0.0;
    cmd.steer_rad = meas_steer_;
    if (std::abs(meas_v_) >= kStill_mps) return cmd;
    if (replan_leg_) {  // the leg from where the robot stands
      replan_leg_ = false;
      ++route_replans_;
      ++stats_.route_replans;
      leg_active_ = PlanLeg();
      if (!leg_active_) {
        ++leg_;
        retries_ = 0;
        return cmd;
      }
    } else {
      ++maneuver_replans_;
      maneuver_.clear();
      stretch_ = 0;
      PlanManeuver(maneuver_from_);
      if (maneuver_.empty()) HandOverToTracker();
    }
  }
  if (mode_ == Mode::kManeuvering) {
    const vehicle::PathFollower::Command fc = maneuver_[stretch_].Compute(meas, meas_steer_);
    cmd.v_mps = fc.v_mps;
    cmd.steer_rad = fc.steer_rad;
    if (fc.done && std::abs(meas_v_) < kStill_mps) {
      if (stretch_ + 1 < maneuver_.size()) {
        ++stretch_;
      } else if (std::abs(meas_steer_) > kHandoverSteer_rad) {
        // The last stretch often ends at full lock: straighten the wheels at
        // standstill first (the rate-limited steering would need most of a second
        // to swing across, turning the robot the wrong way meanwhile).
        cmd.v_mps = 0.0;
        cmd.steer_rad = 0.0;
      } else {
        HandOverToTracker();
      }
    }
  }
  if (IsTracking(mode_)) {
    cmd = controller_->Compute(ref_, {t_, meas});
    *source = vehicle::ToString(cmd.source);
    // At a crawl the wheels are steered towards the route (the reference may be a
    // hold while the robot waits).
    limiter_.Apply(ref_, t_, meas, *controller_, &cmd, [this] { return CrawlTarget(); });
    if (cmd.source == vehicle::CommandSource::kOptimal) {
      stats_.solve_us.push_back(cmd.solve_time_s * 1e6);
    } else {
      ++stats_.fallbacks;
    }
    if (cmd.source != last_source_) {  // each change of the command's source is told
      if (cmd.source == vehicle::CommandSource::kOptimal) {
        Emit(EventKind::kControllerSolving, "controller solving again");
      } else {
        Emit(EventKind::kControllerFallback,
             fmt::format("controller fallback ({}): {}", vehicle::ToString(cmd.source),
                         cmd.message));
      }
      last_source_ = cmd.source;
    }
  }
  return cmd;
}

// The point the wheels are steered towards at a crawl (pure pursuit, see
// command_limits.h): the crawl lookahead ahead of the robot's place on the route (the
// route's curvature, and back towards it when the robot stands off it); without a
// route the robot itself (straight wheels).
Vector2d Navigator::Impl::CrawlTarget() const {
  if (current_path_.size() < 2) return {pose_.x_m, pose_.y_m};
  return planning::PointAtArcLength(current_path_, route_s_ + limiter_.options().crawl_lookahead_m);
}

// On the route (or no manoeuvre gets there): the tracker takes over from here.
void Navigator::Impl::HandOverToTracker() {
  stretch_ = maneuver_.size();
  mode_ = Mode::kTracking;
  controller_->Reset();
  controller_->SetCurrentCommand(meas_v_, meas_steer_);  // what the actuators do
  StartTracking();
}

void Navigator::Impl::Safety(vehicle::TrackingCommand* cmd) {
  const double commanded_v = cmd->v_mps;
  // Lost localization: stop where it stands (and wait for the map layer to recover).
  if (localizer_ && localizer_->status() == estimation::LocalizationStatus::kLost) {
    cmd->v_mps = 0.0;
    if (IsTracking(mode_) && mode_ != Mode::kWaiting) {
      HoldHere();
      Emit(EventKind::kWait, "");
    }
  }
  // Protective stop (the safety field of a real robot's scanner): an obstacle close in
  // the direction of travel stops the robot, whatever the planner thinks.
  const Vector2d centre = BodyCentre(vc_.ackermann, pose_);
  const Vector2d travel =
      (cmd->v_mps >= 0.0 ? 1.0 : -1.0) * Vector2d(std::cos(pose_.yaw_rad), std::sin(pose_.yaw_rad));
  bool guard = false;
  for (const Obstacle& o : obstacles_) {
    const Vector2d rel = o.position_m - centre;
    const double gap = rel.norm() - o.radius_m - body_r_;
    guard = guard ||
            (gap < kGuardGap_m + kGuardPerSpeed_s * std::abs(meas_v_) && rel.dot(travel) > 0.0);
  }
  if (guard) {
    cmd->v_mps = 0.0;
    const bool hold = IsTracking(mode_) && mode_ != Mode::kWaiting;
    if (hold) HoldHere();
    if (!guarding_) {
      ++stats_.protective_stops;
      Emit(EventKind::kProtectiveStop, "protective stop: a pedestrian close ahead");
    } else if (hold) {
      Emit(EventKind::kWait, "");
    }
  }
  guarding_ = guard;
  // The controller is told what the actuators were told instead of its command (its
  // increment cost and bounds start from the previous input: left at the speed it
  // wanted, it would set off again at that speed, in a corner at full lock).
  if (IsTracking(mode_) && cmd->v_mps != commanded_v) {
    controller_->Reset();
    controller_->SetCurrentCommand(cmd->v_mps, cmd->steer_rad);
  }
}

// Whether the leg ends: the goal reached (on the estimate), planned again, or given up.
Navigator::Impl::LegState Navigator::Impl::LegEnd() {
  const bool tracking = IsTracking(mode_), waiting = mode_ == Mode::kWaiting;
  const double to_goal = (Vector2d(pose_.x_m, pose_.y_m) - goals_[leg_]).norm();
  auto emit = [&](EventKind kind, std::string text) {
    Emit(kind, std::move(text));
    out_->events.back().distance_m = to_goal;
  };
  if (tracking && to_goal < kArrival_m && t_ >= ref_.end_time_s() - kArrivalEarly_s) {
    emit(EventKind::kArrived, fmt::format("goal {} reached ({:.2f} m from it)", leg_ + 1, to_goal));
    return LegState::kReached;
  }
  if (tracking && !waiting && t_ > ref_.end_time_s() + kRetryAfter_s &&
      std::abs(meas_v_) < kStill_mps && retries_ < kRetries) {
    ++retries_;
    emit(EventKind::kRetry,
         fmt::format(
             "goal {} not reached at the end of its reference ({:.2f} m from it): planning again",
             leg_ + 1, to_goal));
    return LegState::kRetry;
  }
  if ((tracking && !waiting && t_ > ref_.end_time_s() + kGiveUpAfter_s) ||
      t_ - t_leg0_ > kLegTimeout_s) {
    emit(EventKind::kGaveUp,
         fmt::format("goal {} NOT reached ({:.2f} m from it when the time ran out)", leg_ + 1,
                     to_goal));
    return LegState::kFailed;
  }
  return LegState::kDriving;
}

Navigator::Navigator(const NavigatorConfig& config, const NavigationMap& map,
                     const vehicle::Pose2& start)
    : impl_(std::make_unique<Impl>(config, map, start)) {}
Navigator::~Navigator() = default;
void Navigator::SetGoals(std::vector<Eigen::Vector2d> goals) { impl_->SetGoals(std::move(goals)); }
void Navigator::AddOdometry(const msg::Odometry& odometry) { impl_->AddOdometry(odometry); }
void Navigator::AddImu(const msg::Imu& imu) { impl_->AddImu(imu); }
void Navigator::AddScan(const msg::LaserScan& scan) { impl_->AddScan(scan); }
void Navigator::SetObstacles(std::vector<Obstacle> obstacles) {
  impl_->SetObstacles(std::move(obstacles));
}
TickOutput Navigator::Tick(const TickInput& input) { return impl_->Tick(input); }
Mode Navigator::mode() const { return impl_->mode(); }
const NavigatorStats& Navigator::stats() const { return impl_->stats(); }
const vehicle::ReferenceTrajectory& Navigator::reference() const { return impl_->reference(); }
long Navigator::reference_revision() const { return impl_->reference_revision(); }
const vehicle::PathFollower* Navigator::maneuver() const { return impl_->maneuver(); }
const estimation::DualLayerLocalizer* Navigator::localizer() const { return impl_->localizer(); }

}  // namespace strnav::navigation

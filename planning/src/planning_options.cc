// The schemas of the planning options (strnav/common/params.h): each key once, with its
// unit, range and meaning; the structs' initializers are the defaults.
#include "strnav/optimization/nlopt_backend.h"
#include "strnav/planning/avoidance.h"
#include "strnav/planning/grid_planner.h"
#include "strnav/planning/hybrid_astar.h"
#include "strnav/planning/maneuver.h"
#include "strnav/planning/smoothing.h"

namespace strnav::planning {
namespace {

using params::AboveUpTo;
using params::Between;

// A name NloptSolver takes ("" when it is one).
std::string NloptName(const std::string& name) {
  return opt::NloptSolver::IsAlgorithm(name) ? "" : "is not an NLopt algorithm";
}

}  // namespace

const params::Schema<PlannerOptions>& PlannerOptionsSchema() {
  using O = PlannerOptions;
  static const params::Schema<O> s =
      params::Schema<O>("planner",
                        "The grid planner: A* (Eqs. (3)-(5)), baseline or improved, or Jump "
                        "Point Search.")
          .Enum("kind", &O::kind,
                {{PlannerKind::kBaseline, "baseline"},
                 {PlannerKind::kImproved, "improved"},
                 {PlannerKind::kJps, "jps"}},
                "the paper's baseline A*, the improved one (turning cost, line of sight, "
                "simplification), or Jump Point Search (the baseline's optimal lengths, "
                "faster; no corner cutting)")
          .Enum("heuristic", &O::heuristic,
                {{Heuristic::kEuclidean, "euclidean"},
                 {Heuristic::kOctile, "octile"},
                 {Heuristic::kAuto, "auto"}},
                "Euclidean (Eq. (3)) or octile distance, both admissible; auto: octile for "
                "improved, Euclidean for baseline and jps")
          .Bool("allow_corner_cutting", &O::allow_corner_cutting,
                "a diagonal move may pass a blocked side cell")
          .Number("turning_cost_m", &O::turning_cost_m, "m", Between(0.0, 1000.0),
                  "improved: the turning cost C of Eq. (5), in metres of path")
          .Bool("line_of_sight_exit", &O::line_of_sight_exit,
                "improved: stop once the expanded node sees the goal")
          .Bool("simplify", &O::simplify,
                "improved: remove collinear nodes and redundant inflection points")
          .Integer("max_expansions", &O::max_expansions, 0, 1e12,
                   "stop with status limit after this many expansions (0: no limit)")
          .Number("time_limit_s", &O::time_limit_s, "s", Between(0.0, 86400.0),
                  "stop with status limit after this much wall time (0: no limit)")
          .Rule([](const O& o) -> std::string {
            if (o.kind == PlannerKind::kJps && o.allow_corner_cutting) {
              return "allow_corner_cutting: jps moves without corner cutting only";
            }
            return "";
          });
  return s;
}

const params::Schema<SmootherOptions>& SmootherOptionsSchema() {
  using O = SmootherOptions;
  static const params::Schema<O> s =
      params::Schema<O>("smoother",
                        "The path smoother (Eq. (6)): penalty stages with NLopt, then the "
                        "curvature limit as constraints.")
          .Number("spacing_m", &O::spacing_m, "m", AboveUpTo(0.0, 100.0),
                  "the samples' spacing along the path")
          .Number("w_smooth", &O::w_smooth, "", Between(0.0, 1e9), "weight of smoothness")
          .Number("w_length", &O::w_length, "", Between(0.0, 1e9), "weight of length")
          .Number("w_curvature", &O::w_curvature, "", Between(0.0, 1e9),
                  "weight of the curvature penalty, first stage (x10 per stage)")
          .Integer("curvature_stages", &O::curvature_stages, 0, 20,
                   "penalty stages, each with 10 times the curvature weight")
          .Number("curvature_penalty_margin", &O::curvature_penalty_margin, "", Between(0.0, 0.5),
                  "the penalty acts above (1 - this) times the limit")
          .Number("w_clearance", &O::w_clearance, "", Between(0.0, 1e9), "weight of clearance")
          .Number("w_body", &O::w_body, "", Between(0.0, 1e12),
                  "weight of the term that keeps the samples off the inflated obstacles")
          .Number("max_curvature_inv_m", &O::max_curvature_inv_m, "1/m", AboveUpTo(0.0, 1000.0),
                  "1 / R_min: the curvature limit")
          .Number("clearance_m", &O::clearance_m, "m", Between(0.0, 100.0),
                  "wanted distance to the nearest obstacle")
          .Integer("max_iterations", &O::max_iterations, 1, 1e7,
                   "function evaluations per penalty stage")
          .Integer("max_attempts", &O::max_attempts, 1, 100,
                   "attempts, each with more clearance weight, before giving up")
          .String("algorithm", &O::algorithm, "gradient-based NLopt algorithm of the stages",
                  NloptName)
          .Bool("hard_curvature", &O::hard_curvature,
                "impose the curvature limit as constraints after the stages (refuse a "
                "result above it)")
          .Number("curvature_margin", &O::curvature_margin, "", Between(0.0, 0.5),
                  "the constraints ask for (1 - this) times the limit")
          .String("constrained_algorithm", &O::constrained_algorithm,
                  "NLopt algorithm that takes inequality constraints", NloptName)
          .Integer("max_constrained_iterations", &O::max_constrained_iterations, 1, 1e7,
                   "function evaluations per constrained round")
          .Integer("curvature_window", &O::curvature_window, 1, 10000,
                   "samples freed on each side of a vertex above the limit")
          .Integer("max_window_points", &O::max_window_points, 3, 1000,
                   "points of one constrained solve (longer windows are cut)")
          .Integer("max_constrained_evaluations", &O::max_constrained_evaluations, 0, 1e8,
                   "constrained evaluations of one smoothing, all rounds and attempts")
          .Number("max_time_s", &O::max_time_s, "s", AboveUpTo(0.0, 3600.0),
                  "wall-clock bound of one smoothing (a safety net)");
  return s;
}

const params::Schema<ReferenceOptions>& ReferenceOptionsSchema() {
  using O = ReferenceOptions;
  static const params::Schema<O> s =
      params::Schema<O>("reference", "The reference trajectory along a path (Eq. (7)).")
          .Number("max_speed_mps", &O::max_speed_mps, "m/s", AboveUpTo(0.0, 100.0),
                  "cruise speed, at most the vehicle's v_max")
          .Number("max_lateral_accel_mps2", &O::max_lateral_accel_mps2, "m/s^2",
                  AboveUpTo(0.0, 100.0), "v^2 |kappa| at most this")
          .Number("max_accel_mps2", &O::max_accel_mps2, "m/s^2", AboveUpTo(0.0, 100.0),
                  "|dv/dt| at most this, speeding up and slowing down")
          .Number("dt_s", &O::dt_s, "s", AboveUpTo(0.0, 10.0), "the samples' period")
          .Number("start_speed_mps", &O::start_speed_mps, "m/s", Between(0.0, 100.0),
                  "speed at the path's start")
          .Number("end_speed_mps", &O::end_speed_mps, "m/s", Between(0.0, 100.0),
                  "speed at the path's end");
  return s;
}

const params::Schema<AvoidanceOptions>& AvoidanceOptionsSchema() {
  using O = AvoidanceOptions;
  static const params::Schema<O> s =
      params::Schema<O>("avoidance",
                        "Local avoidance of moving obstacles: a lateral detour (the paper's "
                        "Bezier avoidance).")
          .Number("robot_radius_m", &O::robot_radius_m, "m", Between(0.0, 100.0), "D_s")
          .Number("margin_m", &O::margin_m, "m", Between(0.0, 100.0),
                  "clearance kept beyond the two radii")
          .Number("speed_mps", &O::speed_mps, "m/s", AboveUpTo(0.0, 100.0),
                  "the robot's speed for the time prediction")
          .Number("lookahead_m", &O::lookahead_m, "m", AboveUpTo(0.0, 1000.0),
                  "conflicts are searched this far ahead")
          .Number("lead_m", &O::lead_m, "m", Between(0.0, 1000.0),
                  "a detour starts this far before the first conflict")
          .Number("trail_m", &O::trail_m, "m", Between(0.0, 1000.0),
                  "and ends this far after the last one")
          .Number("offset_step_m", &O::offset_step_m, "m", AboveUpTo(0.0, 100.0),
                  "lateral offsets tried in steps of this")
          .Number("max_offset_m", &O::max_offset_m, "m", Between(0.0, 100.0),
                  "the largest lateral offset tried")
          .Number("sample_spacing_m", &O::sample_spacing_m, "m", AboveUpTo(0.0, 10.0),
                  "spacing of the detour's samples")
          .Number("max_curvature_inv_m", &O::max_curvature_inv_m, "1/m", Between(0.0, 1000.0),
                  "the detour may not turn tighter (0: no limit)")
          .Number("curvature_chord_m", &O::curvature_chord_m, "m", AboveUpTo(0.0, 100.0),
                  "curvature measured over chords of +- this");
  return s;
}

const params::Schema<HybridAStarOptions>& HybridAStarOptionsSchema() {
  using O = HybridAStarOptions;
  static const params::Schema<O> s =
      params::Schema<O>("maneuver",
                        "The Hybrid A* search of manoeuvres and of `strnav plan --planner "
                        "hybrid`: a lattice of forward and reverse arcs "
                        "(strnav/planning/hybrid_astar.h).")
          .Number("primitive_m", &O::primitive_m, "m", AboveUpTo(0.0, 100.0),
                  "arc length of one motion primitive")
          .Number("check_step_m", &O::check_step_m, "m", AboveUpTo(0.0, 100.0),
                  "collision checks along a primitive, at most primitive_m")
          .Integer("steer_levels", &O::steer_levels, 3, 101,
                   "odd: -max .. 0 .. +max, equally spaced")
          .Number("reverse_weight", &O::reverse_weight, "", Between(1.0, 1000.0),
                  "cost factor on reverse length")
          .Number("switch_cost_m", &O::switch_cost_m, "m", Between(0.0, 1000.0),
                  "cost of a change of gear")
          .Number("steer_cost_m", &O::steer_cost_m, "m", Between(0.0, 1000.0),
                  "cost per metre driven at full lock, in proportion to |steer| / max_steer")
          .Number("steer_change_cost_m", &O::steer_change_cost_m, "m", Between(0.0, 1000.0),
                  "cost of a change of steering between primitives, per max_steer of change")
          .Number("xy_resolution_m", &O::xy_resolution_m, "m", AboveUpTo(0.0, 100.0),
                  "the lattice's position bins")
          .Number("yaw_resolution_rad", &O::yaw_resolution_rad, "rad", AboveUpTo(0.0, 3.15),
                  "the lattice's heading bins")
          .Number("goal_position_tol_m", &O::goal_position_tol_m, "m", AboveUpTo(0.0, 100.0),
                  "arrived within this of the goal's position")
          .Number("goal_yaw_tol_rad", &O::goal_yaw_tol_rad, "rad", AboveUpTo(0.0, 3.15),
                  "and this of its heading")
          .Enum("heuristic", &O::heuristic,
                {{HybridHeuristic::kEuclidean, "euclidean"},
                 {HybridHeuristic::kReedsShepp, "reeds_shepp"}},
                "the Euclidean distance, or the larger of it and the obstacle-free "
                "Reeds-Shepp length (with the 2-D obstacle distance where the caller gives it)")
          .Number("heuristic_weight", &O::heuristic_weight, "", Between(1.0, 10.0),
                  "f = g + weight h: above 1 the search expands fewer states and its "
                  "cost is within this factor of the lattice's best")
          .Integer("analytic_every", &O::analytic_every, 0, 1e6,
                   "try a collision-checked Reeds-Shepp path to the goal every n-th "
                   "expansion (0: never)")
          .Integer("max_expansions", &O::max_expansions, 1, 1e8, "not found beyond")
          .Number("time_limit_s", &O::time_limit_s, "s", Between(0.0, 86400.0),
                  "not found after this much wall time (0: no limit)")
          .Number("max_length_m", &O::max_length_m, "m", AboveUpTo(0.0, 10000.0),
                  "paths longer than this are not searched")
          .Rule([](const O& o) -> std::string {
            if (o.steer_levels % 2 == 0) return "steer_levels: must be odd";
            if (o.check_step_m > o.primitive_m) return "check_step_m: must not exceed primitive_m";
            return "";
          });
  return s;
}

const params::Schema<ManeuverOptions>& ManeuverOptionsSchema() {
  return HybridAStarOptionsSchema();
}

void ValidateManeuverOptions(const ManeuverOptions& o) { ManeuverOptionsSchema().Validate(o); }

}  // namespace strnav::planning

// Shortest paths of a car with a minimum turning radius that drives forwards and
// backwards: J. A. Reeds, L. A. Shepp, "Optimal paths for a car that goes both forwards
// and backwards", Pacific Journal of Mathematics 145(2), 1990. The shortest path lies in
// one of the paper's words of at most five pieces, arcs of the turning radius (L, R) and
// straight lines (S), with cusps (|) where the gear changes; section 8 gives each
// family's pieces in closed form for a goal (x, y, phi) in the start's frame, scaled to
// a unit radius:
//   (8.1)  C S C, same turns        L+ S+ L+
//   (8.2)  C S C, opposite turns    L+ S+ R+
//   (8.3), (8.4)  C|C|C, C|CC       L+ R- L+-
//   (8.7)  CC|CC                    L+ R+ L- R-
//   (8.8)  C|CC|C                   L+ R- L- R+
//   (8.9), (8.10)  C|C(pi/2)SC      L+ R- S- L-,  L+ R- S- R-
//   (8.11) C|C(pi/2)SC(pi/2)|C      L+ R- S- L- R+
// Every other word follows from these by the paper's symmetries (section 7): time-flip
// (x, y, phi) -> (-x, y, -phi) reverses every gear; reflection (x, y, phi) ->
// (x, -y, -phi) swaps L and R; backwards (x, y, phi) -> (x cos phi + y sin phi,
// x sin phi - y cos phi, phi) reverses the order of the pieces (CC|C from C|CC,
// CSC|C from C|CSC). ReedsSheppCandidates evaluates all 44 formula-symmetry pairs; the
// shortest of them is the optimum.
//
// The forward-only variant (L. E. Dubins, "On curves of minimal length with a
// constraint on average curvature...", American Journal of Mathematics 79(3), 1957)
// shares the pieces: its words are L S L, L S R (formulas 8.1, 8.2 with angles taken in
// [0, 2 pi)) and their reflections, and L R L, R L R.
//
// Poses are rear-axle poses in metres and radians (vehicle::Pose2); a piece's length is
// signed: negative drives it in reverse. Cost: 44 closed-form evaluations, a few
// microseconds; ReedsSheppLength allocates nothing, the others their results. The
// tests check every candidate's end pose against the goal on random queries.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "strnav/vehicle/models.h"

namespace strnav::planning {

enum class PieceType { kLeft, kStraight, kRight };

/// One piece of a path: an arc of the turning radius to the left or right, or a line.
struct PathPiece {
  PieceType type = PieceType::kStraight;
  double length_m = 0.0;  ///< arc length along the rear axle; < 0: driven in reverse
};

/// A path of pieces from a start pose, driven at one turning radius.
struct CurvePath {
  std::vector<PathPiece> pieces;  ///< no piece of zero length
  double radius_m = 1.0;          ///< the turning radius of every arc
  double length_m() const;        ///< sum of |piece length|
  int gear_changes() const;       ///< sign changes between consecutive pieces
  std::string Word() const;       ///< "L+R-S-L-": each piece's type and gear
};

/// A pose on a path, with the gear of the stretch that reaches it.
struct PathSample {
  vehicle::Pose2 pose;
  bool reverse = false;  ///< the first sample takes the first piece's gear
  double s_m = 0.0;      ///< arc length from the start (unsigned)
};

/// Every candidate word of the paper's section 8 (each family with its symmetries) that
/// joins `start` to `goal` at `radius_m`, unsorted. Throws std::invalid_argument for a
/// radius that is not positive and finite, or a pose that is not finite (naming it).
std::vector<CurvePath> ReedsSheppCandidates(const vehicle::Pose2& start, const vehicle::Pose2& goal,
                                            double radius_m);
/// The shortest of ReedsSheppCandidates: the optimal forward-and-reverse path. Start
/// equal to goal gives no pieces. Throws as ReedsSheppCandidates.
CurvePath ShortestReedsShepp(const vehicle::Pose2& start, const vehicle::Pose2& goal,
                             double radius_m);

/// ShortestReedsShepp(start, goal, radius_m).length_m() without building the paths (no
/// allocation): the Hybrid A* heuristic. Throws as ReedsSheppCandidates.
double ReedsSheppLength(const vehicle::Pose2& start, const vehicle::Pose2& goal, double radius_m);

/// The forward-only words (Dubins' six) joining start to goal; throws likewise.
std::vector<CurvePath> DubinsCandidates(const vehicle::Pose2& start, const vehicle::Pose2& goal,
                                        double radius_m);
/// The shortest of DubinsCandidates (one of them always exists).
CurvePath ShortestDubins(const vehicle::Pose2& start, const vehicle::Pose2& goal, double radius_m);

/// The pose reached from `start` after arc length `s_m` (clamped to [0, length]).
vehicle::Pose2 PoseAlong(const vehicle::Pose2& start, const CurvePath& path, double s_m);
/// Poses along the path from `start`: every piece in equal steps of at most step_m, its
/// end included, so the first sample is `start` and the last the path's end (the
/// goal, to rounding). Throws std::invalid_argument for a step that is not positive
/// and finite.
std::vector<PathSample> SamplePath(const vehicle::Pose2& start, const CurvePath& path,
                                   double step_m);
/// The samples of SamplePath, one by one to `visit`, until it returns false (then false;
/// true when every sample was visited): a collision check that stops at the first hit.
bool VisitSamples(const vehicle::Pose2& start, const CurvePath& path, double step_m,
                  const std::function<bool(const PathSample&)>& visit);

}  // namespace strnav::planning

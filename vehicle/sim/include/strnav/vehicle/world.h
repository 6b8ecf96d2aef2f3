// The simulator's 3D world: a ground plane z = 0, static solids (boxes, vertical
// cylinders, extruded polygons), "columns" from an occupancy raster, and a few moving
// obstacles (cylinders or boxes on a constant velocity or along waypoints), with fast
// ray casting for the LiDAR models.
//
// Frames and units: the world frame has z up; metres, radians, seconds. Every object
// is a solid: a ray that starts inside one hits it at range 0. A ray's hit is the
// first surface crossing at range >= 0.
//
// Ray casting cost (Scene::Cast):
//   - static solids: a uniform 2D grid over their footprints (cells list the objects
//     overlapping them, in one flat array), walked with the Amanatides-Woo DDA
//     ("A Fast Voxel Traversal Algorithm for Ray Tracing", 1987) until a hit closer
//     than the current cell's exit is found;
//   - raster columns: the same walk over the raster itself;
//   - both walks skip empty space: each empty cell stores its Chebyshev distance d to
//     the nearest non-empty cell, so the (2d - 1)^2 cells around it are empty and the
//     ray jumps to the exit of that square in one step;
//   - moving obstacles (few) are tested one by one at the ray's time;
//   - the ground is a plane.
// No allocation per ray. Cast() is const and may be called from several threads.
#pragma once

#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace strnav::vehicle {

inline constexpr double kNoHit = std::numeric_limits<double>::infinity();

/// A box of size (x, y, z) about its centre, turned by yaw about the vertical axis.
struct Box {
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d size_m = Eigen::Vector3d::Ones();
  double yaw_rad = 0.0;
  double reflectivity = 0.5;  ///< reported as the LiDAR intensity, in [0, 1]
};

/// A vertical cylinder: axis through (x, y), from z_min_m to z_min_m + height_m.
struct Cylinder {
  double x_m = 0.0, y_m = 0.0;
  double radius_m = 0.5;
  double z_min_m = 0.0;
  double height_m = 1.0;
  double reflectivity = 0.5;
};

/// A simple polygon (not self-intersecting; convex or not; either orientation)
/// extruded from z_min_m to z_min_m + height_m.
struct ExtrudedPolygon {
  std::vector<Eigen::Vector2d> points_m;  ///< >= 3 vertices, not closed
  double z_min_m = 0.0;
  double height_m = 1.0;
  double reflectivity = 0.5;
};

/// An occupancy raster as plain data (vehicle/ does not know planning's grid; see
/// strnav/vehicle/scene_from_grid.h): each occupied cell is a column from z = 0 to
/// height_m. Cell (col, row) covers [col, col + 1) x [row, row + 1) x resolution_m in
/// the raster frame, whose origin is the world pose (origin_x_m, origin_y_m,
/// origin_yaw_rad) of cell (0, 0)'s outer corner (the ROS map_server convention).
struct RasterColumns {
  int width = 0, height = 0;
  double resolution_m = 0.05;
  double origin_x_m = 0.0, origin_y_m = 0.0, origin_yaw_rad = 0.0;
  std::vector<std::uint8_t> occupied;  ///< row-major, width * height, non-zero = column
  double height_m = 2.0;
  double reflectivity = 0.5;
};

/// How a moving obstacle moves. Constant velocity: position = start + velocity t.
/// Waypoints: from the first waypoint at speed_mps along straight segments; with
/// `loop` it returns to the first waypoint and goes round again, otherwise it stops
/// at the last one.
struct AgentMotion {
  enum class Kind { kConstantVelocity, kWaypoints } kind = Kind::kConstantVelocity;
  Eigen::Vector2d start_m = Eigen::Vector2d::Zero();
  Eigen::Vector2d velocity_mps = Eigen::Vector2d::Zero();
  std::vector<Eigen::Vector2d> waypoints_m;  ///< >= 2 for kWaypoints
  double speed_mps = 1.0;
  bool loop = true;
};

/// A moving obstacle: a cylinder or a box (its yaw stays fixed) whose footprint
/// centre follows `motion`; the shape's own x/y are ignored.
struct MovingObstacle {
  enum class Shape { kCylinder, kBox } shape = Shape::kCylinder;
  Cylinder cylinder;
  Box box;
  AgentMotion motion;
};

enum class HitKind : std::uint8_t { kNone, kGround, kObject, kColumn, kAgent };

struct RayHit {
  double range_m = kNoHit;  ///< distance along the unit direction; kNoHit if none
  HitKind kind = HitKind::kNone;
  /// kObject: the static object's id (from Add*); kColumn: the raster cell
  /// (row * width + col); kAgent: the agent's id; otherwise -1.
  int index = -1;
  float reflectivity = 0.0f;
};

/// Where the moving obstacles are at one time (Scene::AgentPositions).
struct AgentSnapshot {
  std::vector<Eigen::Vector2d> positions_m;
};

class Scene {
 public:
  struct Options {
    bool ground = true;  ///< the plane z = 0 (solid below)
    double ground_reflectivity = 0.2;
    double grid_cell_m = 1.0;  ///< cell of the static objects' uniform grid
  };
  Scene() = default;
  explicit Scene(const Options& options) : options_(options) {}

  /// Each Add* validates its argument (throws std::invalid_argument naming the bad
  /// field), returns the object's id (0, 1, ... in order of addition, shared by the
  /// static kinds) and rebuilds the uniform grid (O(objects x cells): meant for the
  /// tens to thousands of objects of a scenario, not for millions).
  int AddBox(const Box& box);
  int AddCylinder(const Cylinder& cylinder);
  int AddPolygon(const ExtrudedPolygon& polygon);
  /// The static objects' uniform grid: columns and rows (at most about 4 million cells,
  /// and 4096 along either side; options.grid_cell_m is widened to fit).
  std::pair<int, int> grid_size() const { return {grid_w_, grid_h_}; }
  /// One raster per scene; a second call replaces the first.
  void SetRaster(const RasterColumns& raster);
  int AddAgent(const MovingObstacle& agent);
  /// Replaces agent `id`'s motion (validated as in AddAgent): for obstacles moved by
  /// someone else, such as reactive pedestrians re-aimed every control tick with a
  /// constant-velocity motion through where they are now. Throws std::out_of_range
  /// for an unknown id.
  void SetAgentMotion(int id, const AgentMotion& motion);

  /// The first hit of the ray origin + s unit_dir, 0 <= s <= max_range_m, with the
  /// moving obstacles where they are at time t_s. `unit_dir` must have norm 1.
  RayHit Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& unit_dir, double max_range_m,
              double t_s) const;
  /// The same, with the moving obstacles at `agents` (from AgentPositions): for many
  /// rays at one time (a LiDAR column), positions computed once.
  RayHit Cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& unit_dir, double max_range_m,
              const AgentSnapshot& agents) const;
  /// Up to kMaxFan rays from one origin that share one horizontal direction (a LiDAR
  /// column of a sensor without roll or pitch): hits[k] is Cast(origin, unit_dirs[k],
  /// max_range_m, agents), but the grids are walked once for all the rays (in the
  /// horizontal distance s, where ray k is at height z + s dz_k / |d_xy,k|). Rays
  /// that are not like that (more than kMaxFan, near vertical, other azimuths) are
  /// cast one by one.
  static constexpr int kMaxFan = 64;
  void CastFan(const Eigen::Vector3d& origin, const Eigen::Vector3d* unit_dirs, int n,
               double max_range_m, const AgentSnapshot& agents, RayHit* hits) const;
  /// The same answer from a loop over every object and every occupied raster cell
  /// (a reference for tests; slow).
  RayHit CastBruteForce(const Eigen::Vector3d& origin, const Eigen::Vector3d& unit_dir,
                        double max_range_m, double t_s) const;

  /// The footprint centre of agent `id` at time t_s.
  Eigen::Vector2d AgentPosition(int id, double t_s) const;
  /// Every agent's footprint centre at t_s (no allocation once sized).
  void AgentPositions(double t_s, AgentSnapshot* out) const;

  int num_objects() const { return static_cast<int>(kinds_.size()); }
  int num_agents() const { return static_cast<int>(agents_.size()); }
  bool has_raster() const { return raster_.width > 0; }
  const RasterColumns& raster() const { return raster_; }
  const Options& options() const { return options_; }

 private:
  enum class Kind : std::uint8_t { kBox, kCylinder, kPolygon };
  struct BoxData {  // precomputed for the slab test
    Eigen::Vector3d center, half;
    double c, s;  // cos, sin yaw
    float reflectivity;
  };
  struct PolygonData {
    std::vector<Eigen::Vector2d> points;
    double z_min, z_max;
    float reflectivity;
  };
  struct AgentData {
    MovingObstacle agent;
    std::vector<double> cumulative_m;  // path length at each waypoint (closed if loop)
    double c = 1.0, s = 0.0;           // cos, sin of a box's yaw
    double reach_m = 0.0;              // footprint radius about its centre
  };
  int Register(Kind kind, int slot, double z_max);  // a new static object's id
  void RebuildGrid();
  void FootprintBounds(int id, double* x0, double* y0, double* x1, double* y1) const;
  float ObjectReflectivity(int id) const;
  double HitObject(int id, const Eigen::Vector3d& o, const Eigen::Vector3d& d) const;
  double HitAgent(int id, const Eigen::Vector3d& o, const Eigen::Vector3d& d,
                  const Eigen::Vector2d& position) const;
  void CastObjects(const Eigen::Vector3d& o, const Eigen::Vector3d& d, RayHit* best) const;
  struct Fan;
  void FanRaster(const Fan& fan, RayHit* hits) const;
  void FanObjects(const Fan& fan, RayHit* hits) const;
  // The ray in raster cell units: (u, v) + s (du, dv), s in metres of range.
  void RasterRay(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double* u, double* v,
                 double* du, double* dv) const;
  void CastRaster(const Eigen::Vector3d& o, const Eigen::Vector3d& d, RayHit* best) const;
  template <typename Position>
  RayHit CastWith(const Eigen::Vector3d& o, const Eigen::Vector3d& d, double max_range_m,
                  Position&& position) const;
  void CastGround(const Eigen::Vector3d& o, const Eigen::Vector3d& d, RayHit* best) const;
  template <typename Position>
  void CastAgents(const Eigen::Vector3d& o, const Eigen::Vector3d& d, Position&& position,
                  RayHit* best) const;

  Options options_;
  std::vector<Kind> kinds_;
  std::vector<int> slot_;  // index into the array of its kind
  std::vector<BoxData> boxes_;
  std::vector<Cylinder> cylinders_;
  std::vector<PolygonData> polygons_;
  std::vector<AgentData> agents_;
  double objects_z_max_ = -kNoHit;

  // Uniform grid over the static objects (CSR: cell c lists
  // cell_items_[cell_start_[c] .. cell_start_[c + 1])).
  double grid_x0_ = 0, grid_y0_ = 0, grid_cell_ = 1.0;
  int grid_w_ = 0, grid_h_ = 0;
  std::vector<int> cell_start_, cell_items_;
  std::vector<std::uint16_t> grid_distance_;  // Chebyshev cells to the nearest non-empty cell

  RasterColumns raster_;
  std::vector<std::uint16_t> raster_distance_;  // Chebyshev cells to the nearest column
  double raster_c_ = 1.0, raster_s_ = 0.0;
};

}  // namespace strnav::vehicle

#pragma once
/// @file obstacles.hpp
/// Static obstacles as the searchers see them (issue 16): boxes and upright cylinders, and
/// the queries a trial asks of them. Core holds only the description and an interface; the
/// physics layer answers the queries from one Bullet collision world
/// (physics/obstacles.hpp) and registers itself with register_obstacle_query(). A build
/// without the physics layer refuses worlds with obstacles (validate(), key `obstacles`).
///
/// Geometry, in metres, world axes:
/// - a box: centre c, full sizes (sx, sy, sz), turned by yaw (rad, counter-clockwise about
///   +z); inside when |R(-yaw)(p - c)| <= s/2 on every axis;
/// - a cylinder: axis along +z through (cx, cy), radius r, from z = base to base + height;
///   inside when (x - cx)^2 + (y - cy)^2 <= r^2 and base <= z <= base + height.
/// A 2D world's obstacles are their footprints: rectangles and discs, heights ignored
/// (obstacle_solids() extrudes them through the plane z = 0).
///
/// Blocking. A segment is blocked by an obstacle when it runs through the obstacle's
/// closed set for more than kGrazeLength: touching a surface at one point (a searcher
/// standing on a wall it hit, a tangent to a cylinder, a box's corner) blocks nothing.
/// The hit is where that run begins (0 when the segment starts inside or on the surface
/// and goes in).

#include <array>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "levysim/core/types.hpp"

namespace levysim {

struct World;

struct Obstacle {
  /// Prism: one triangle of terrain (Terrain, below), a convex solid with vertical sides.
  enum class Kind { Box, Cylinder, Prism } kind = Kind::Box;
  /// Box: its centre. Cylinder: x and y of its axis; z is unused (see base).
  Vec3 center = Vec3::Zero();  ///< m
  Vec3 size = Vec3::Ones();    ///< box: full extents along its own axes, m
  double yaw = 0;              ///< box: rad, about +z
  double radius = 1;           ///< cylinder, m
  double base = 0;             ///< cylinder: z of its bottom, m
  double height = 1;           ///< cylinder, m
  /// Prism: its top triangle's corners (m), counter-clockwise seen from above; the solid is
  /// the column under that triangle from z = base up to its plane.
  std::array<Vec3, 3> corners{};
  std::string name;  ///< how errors and failures name it ("obstacles[3]")
};

/// A plane of a prism's surface: inside when n . x <= c (n a unit vector, outward).
struct Plane {
  Vec3 n;
  double c;
};
/// A prism's five planes: its top, its three sides, its bottom.
std::array<Plane, 5> prism_planes(const Obstacle& prism);

/// Terrain (3D worlds only): heights on a regular grid, cell m apart from `origin`
/// (x, y): height(i, j) is the ground's z (m) at x = origin.x + i cell,
/// y = origin.y + j cell. Each cell is two triangles, split along the diagonal from (i, j)
/// to (i + 1, j + 1); the ground between grid points is those triangles' planes (piecewise
/// linear), and the solid is everything under it over the grid's footprint. It becomes
/// 2 (nx - 1) (ny - 1) prisms (terrain_prisms), so every obstacle query holds for it.
struct Terrain {
  Vec3 origin = Vec3::Zero();   ///< m; x and y used
  double cell = 1;              ///< m
  int nx = 0, ny = 0;           ///< grid points along x and y (at least 2 each)
  std::vector<double> heights;  ///< m, row by row: heights[j * nx + i]
  double height(int i, int j) const {
    return heights[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx) +
                   static_cast<std::size_t>(i)];
  }
};
/// The terrain's prisms, down to z = base, named "terrain cell (i, j) a|b".
std::vector<Obstacle> terrain_prisms(const Terrain& terrain, double base);

/// Where a segment is first blocked.
struct ObstacleHit {
  double fraction;  ///< along the segment, in [0, 1]
  Vec3 point;       ///< m
  Vec3 normal;      ///< unit, out of the obstacle, at the face the segment goes in through
  int obstacle;     ///< its index
};

/// m: how far a reported hit may lie from the true surface crossing (tested against brute
/// force in tests/obstacles_test.cpp).
inline constexpr double kHitTolerance = 1e-6;
/// m: a segment must run this far through an obstacle to be blocked by it.
inline constexpr double kGrazeLength = 1e-9;

/// The queries, answered by the physics layer's Bullet collision world. Not thread-safe
/// (Bullet's traversal keeps scratch state): one per trial.
class ObstacleQuery {
 public:
  virtual ~ObstacleQuery() = default;
  /// The first obstacle blocking the segment from a to b, or none; ties by lower index.
  virtual std::optional<ObstacleHit> first_hit(const Vec3& a, const Vec3& b) const = 0;
  /// first_hit among obstacle k and the obstacles whose bounding boxes lie within 1e-6 m of
  /// its own: the same answer as first_hit for a segment shorter than 1e-6 m that starts
  /// on k's surface (no other obstacle can reach it), without walking the tree.
  virtual std::optional<ObstacleHit> first_hit_near(int k, const Vec3& a, const Vec3& b) const = 0;
  /// Whether obstacle k alone blocks the segment from a to b.
  virtual bool blocks(int k, const Vec3& a, const Vec3& b) const = 0;
  /// The obstacles whose bounding boxes meet the box [lo, hi], in index order.
  virtual void overlapping(const Vec3& lo, const Vec3& hi, std::vector<int>& out) const = 0;
  /// The lowest-index obstacle p lies inside (or on), or -1.
  virtual int inside(const Vec3& p) const = 0;
  virtual std::size_t size() const = 0;
  virtual const Obstacle& operator[](std::size_t i) const = 0;

  /// True when nothing blocks the straight line from a to b (line of sight).
  bool visible(const Vec3& a, const Vec3& b) const { return !first_hit(a, b); }
};

/// Makes the query object for a list of solids; throws std::invalid_argument naming an
/// obstacle whose sizes are not positive finite numbers.
using ObstacleFactory = std::unique_ptr<ObstacleQuery> (*)(const std::vector<Obstacle>& solids);
/// Called by the physics layer (register_obstacle_world()); safe from several threads.
void register_obstacle_query(ObstacleFactory make);
/// True when this build can answer obstacle queries.
bool obstacles_available();
/// The query object for a world's obstacles (obstacle_solids), or null when it has none.
/// Throws std::invalid_argument when the build has no physics layer.
std::unique_ptr<ObstacleQuery> make_obstacle_query(const World& world);

/// The world's obstacles as solids: as written in 3D; in 2D extruded through z = 0 (a
/// box's z size and a cylinder's base and height replaced so that |z| <= 1 is inside).
/// The terrain's prisms follow the written obstacles, down to 1 m below the lower of the
/// arena's floor and the lowest height.
std::vector<Obstacle> obstacle_solids(const World& world);

/// The first moment along the straight flight p0 + u d, u in [lo, hi] (d a unit vector),
/// at which the line from the searcher to `target` is free: `lo` itself when it is, +inf
/// when it never is on [lo, hi]. Exact to `tolerance` m along the flight: the moment
/// returned is visible, and no moment more than `tolerance` before it is. Each convex
/// obstacle hides the target over one interval of u (the set of points whose line to the
/// target meets a convex set is convex); each interval's end is found by bisection.
double first_visible(const ObstacleQuery& obstacles, const Vec3& p0, const Vec3& d, double lo,
                     double hi, const Vec3& target, double tolerance, std::vector<int>& scratch);

/// The point of obstacle o (closed) nearest to p, m; p itself when p is inside.
Vec3 closest_point(const Obstacle& o, const Vec3& p);

/// m: a vehicle that stopped at its clearance stands within this of it (a flown stop
/// misses its reference by centimetres): see clearance_cut.
inline constexpr double kClearanceSlack = 0.1;

/// Where a leg must stop to keep clearance (the quadrotor's range sensing, agent.
/// obstacle_margin): along p + t d, t in [0, length] (d a unit vector), the first t at which
/// the point comes closer than `clearance` m to an obstacle, or none when it keeps clear.
/// - An obstacle the leg starts within clearance + kClearanceSlack of stops it at t = 0 when
///   the leg heads closer to it (the distance decreases at the start), and never otherwise:
///   the distance to a convex set along a line is convex, so if it does not decrease at the
///   start it never does.
/// - The terrain's prisms are judged together, on the distance to the ground (the least
///   over them; they touch and form no convex set): the start rule applies to its nearest
///   prisms (within 1e-9 m), and the leg keeps the ground distance at least at
///   min(clearance, its start value), less 1e-9 m.
/// - Otherwise the crossing is found by golden-section search for the distance's minimum
///   and bisection to `tolerance` m before it: the t returned keeps the clearance (rounded
///   down), and no point more than `tolerance` before it breaks it.
/// `normal` is the unit vector from the obstacle's nearest point to the stop point; ties go
/// to the lower index.
struct ClearanceHit {
  double t;     ///< m along the leg
  Vec3 normal;  ///< unit, away from the obstacle
  int obstacle;
};
std::optional<ClearanceHit> clearance_cut(const ObstacleQuery& obstacles, const Vec3& p,
                                          const Vec3& d, double length, double clearance,
                                          double tolerance, std::vector<int>& scratch);

}  // namespace levysim

#pragma once
/// @file search.hpp
/// Search policies: what the searcher does in Mode A (forage). Each returns the next
/// straight flight; the trial (trial.hpp) flies it and runs Mode B (collect) on a
/// detection. Policy parameters live in the World; the policy object holds only state.

#include <functional>
#include <optional>
#include <vector>

#include "levysim/core/levy.hpp"
#include "levysim/core/world.hpp"

namespace levysim {

struct FlightPlan {
  Vec3 direction;  ///< unit vector
  double length;   ///< commanded length, m (may be +inf)
};

class SearchPolicy {
 public:
  explicit SearchPolicy(const World& world);
  /// A team member's: a lawnmower sweeps lanes `part` of `parts` (lawnmower_part) from
  /// `start`; the other policies do not depend on either.
  SearchPolicy(const World& world, const Vec3& start, int part, int parts);

  /// The next Mode A flight from p:
  /// - levy: length from the truncated power law, uniform direction;
  /// - brownian: exponential length with mean step_length, or a displacement with
  ///   independent N(0, step_length^2) components;
  /// - ballistic: an unbounded flight in a uniform direction;
  /// - lawnmower: the next leg of a boustrophedon pattern (needs the pose: unlike the
  ///   others it knows where it is and where it was interrupted).
  /// On truncate walls a direction that leaves the arena at once is drawn again.
  FlightPlan next_flight(const Vec3& p, Rng& rng);

  /// A detection interrupted the current flight at p: the lawnmower resumes from there.
  void interrupted(const Vec3& p);

  /// Among obstacles: blocked(k, p, d) tells whether a flight from p along d would end at
  /// once at obstacle k (Agent::blocked_at_once); under truncate such a direction is drawn
  /// again.
  void set_blocked(std::function<bool(int, const Vec3&, const Vec3&)> blocked) {
    blocked_ = std::move(blocked);
  }
  /// The obstacle the last flight ended on (MoveResult::obstacle; -1: none): only then
  /// can a direction run into one at once, so only then is it checked. (A flight ending on
  /// a surface otherwise, by a detection exactly there, is measure zero; its next flight
  /// would end at once, `obstacle`, and the one after it is checked.)
  void set_at_obstacle(int obstacle) { at_obstacle_ = obstacle; }

 private:
  Vec3 draw_direction(const Vec3& p, Rng& rng) const;
  // A flight from p along d would end at once (within 1e-9 m) at a truncate wall or an
  // obstacle.
  bool stuck(const Vec3& p, const Vec3& d) const;
  std::function<bool(int, const Vec3&, const Vec3&)> blocked_;
  int at_obstacle_ = -1;

  const World& world_;
  std::optional<PowerLaw> levy_;
  std::vector<Vec3> waypoints_;
  std::size_t next_waypoint_ = 0;
  int waypoint_step_ = 1;
  std::optional<Vec3> resume_;
};

/// Boustrophedon waypoints covering the arena from the corner nearest `start`: lanes
/// along x, spaced at most 2 r_d in 2D and sqrt(2) r_d in 3D (a square lane grid whose
/// cells' diagonals fit in the detection ball), so every point is within r_d of a lane.
std::vector<Vec3> lawnmower_waypoints(const World& world, const Vec3& start);

/// How many lanes lawnmower_waypoints lays (half its waypoints), without laying them.
long lawnmower_lanes(const World& world);

/// A team's share of the pattern: the lanes of lawnmower_waypoints(world, world.start)
/// cut into `parts` runs of consecutive lanes, as equal as they can be (part k holds lanes
/// floor(k n / parts) to floor((k + 1) n / parts) - 1 of n), part k for the k-th member
/// that sweeps. Flown from the end of its run nearer `start`. Empty when parts exceeds the
/// lanes (validate() refuses such a team).
std::vector<Vec3> lawnmower_part(const World& world, const Vec3& start, int part, int parts);

}  // namespace levysim

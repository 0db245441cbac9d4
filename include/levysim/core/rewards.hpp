#pragma once
/// @file rewards.hpp
/// Rewards of one trial and the geometric queries the searcher needs: the first reward
/// whose detection ball a straight segment enters, and every reward within a radius of a
/// point. A uniform grid (cell lists in one array) keeps both fast for millions of
/// rewards; periodic arenas are searched through image offsets, so a reward near one
/// edge is found by a searcher near the opposite edge.

#include <cstdint>
#include <span>
#include <vector>

#include "levysim/core/rng.hpp"
#include "levysim/core/types.hpp"
#include "levysim/core/world.hpp"

namespace levysim {

struct Reward {
  Vec3 position;         ///< m, inside the arena
  std::int32_t cluster;  ///< index into World::rewards.clusters, or -1 (Poisson field, points)
};

/// Places the world's rewards: uniform in each cluster's disc/ball, or Gaussian with
/// sigma = radius, restricted to the arena (periodic arenas wrap the points instead);
/// then the Poisson field (a fixed count round(density * measure), uniform); then the
/// explicit points. A draw inside an obstacle is drawn again (the points may not lie in
/// one: validate() refuses them). Draws from the Rewards stream only, so the layout depends on the
/// seed and not on search settings.
///
/// A cluster whose disc reaches less than its radius into the arena on some axis (far
/// larger than the arena, or cut by a thin strip) is drawn within the arena directly:
/// uniform points from the box where disc and arena overlap, kept inside the disc, or
/// Gaussian coordinates drawn axis by axis within the arena's bounds. Throws
/// std::runtime_error if a cluster still needs more than 10 000 draws per reward
/// (validate() refuses such worlds first, with cluster_acceptance()).
std::vector<Reward> place_rewards(const World& world, std::uint64_t seed);

/// The share of cluster c's draws (within the arena) that fall outside every obstacle,
/// estimated from `samples` draws of a fixed stream (the same for every seed).
double cluster_free_fraction(const World& world, const ClusterDef& c,
                             const ObstacleQuery& obstacles, int samples = 8192);

/// The share of the arena outside every obstacle, from `samples` uniform draws of the same
/// fixed stream.
double arena_free_fraction(const World& world, const ObstacleQuery& obstacles, int samples = 8192);

/// The share of a cluster's disc (2D) or ball (3D) of `radius` that lies inside the arena,
/// on a lattice of 64 cells per axis.
double disc_arena_share(const World& world, const ClusterDef& c);

/// The expected fraction of draws that place_rewards keeps for cluster `c` (1 on a
/// periodic arena); for Gaussian clusters drawn axis by axis, the smallest axis's.
double cluster_acceptance(const World& world, const ClusterDef& c);

/// A reward the searcher can see: its index and the displacement from the query point to
/// its nearest image (metres).
struct Sighting {
  RewardId id;
  Vec3 offset;
  double distance2;
};

/// A reward the segment query must not report before a given distance along it (the
/// non-destructive restart rule).
struct Hidden {
  RewardId id;
  double until;  ///< m along the segment
};

/// First entry of a segment into a reward's ball.
struct Hit {
  RewardId id = kNone;
  double t = kInf;                  ///< distance along the segment to the entry point (>= 0), m
  Vec3 image_shift = Vec3::Zero();  ///< periodic image of the reward that was hit, m
  explicit operator bool() const { return id != kNone; }
};

class RewardField {
 public:
  /// `cell_size` <= 0 chooses one from the detection radius and the mean density.
  RewardField(const World& world, std::vector<Reward> rewards, double cell_size = 0);

  std::size_t size() const { return rewards_.size(); }
  const Reward& reward(RewardId id) const { return rewards_[static_cast<std::size_t>(id)]; }
  bool alive(RewardId id) const { return alive_[slot_[static_cast<std::size_t>(id)]] != 0; }
  /// Destructive foraging: the reward disappears from every later query.
  void remove(RewardId id) { alive_[slot_[static_cast<std::size_t>(id)]] = 0; }

  /// The first alive reward whose ball of radius r the segment p0 + t d, t in [0, length]
  /// (d a unit vector), enters, ahead of p0: the smallest t = max(0, along - half_chord)
  /// with along + half_chord >= 0, where along = (q - p0).d and
  /// half_chord = sqrt(r^2 - |q - p0|^2 + along^2). A reward behind the start whose ball
  /// the segment only leaves is not a hit. Ties go to the lower id. A reward in `hidden`
  /// is skipped for hits with t < its `until`.
  Hit first_entry(const Vec3& p0, const Vec3& d, double length, double r,
                  std::span<const Hidden> hidden = {}) const;

  /// Every alive reward whose nearest image lies within r of the segment (ids, sorted).
  /// With first_entry_among, a caller that knows its path stays near one segment tests
  /// only these (the quadrotor: one query per leg instead of one per physics step).
  void near_segment(const Vec3& p0, const Vec3& d, double length, double r,
                    std::vector<RewardId>& out) const;

  /// Every alive reward whose ball of radius r the segment enters (the first_entry rule),
  /// as (entry distance along the segment, id), sorted by distance then id; `except` is
  /// left out. For pick-ups along a path (`search.collect: path`).
  void entries_along(const Vec3& p0, const Vec3& d, double length, double r,
                     std::vector<std::pair<double, RewardId>>& out, RewardId except = kNone) const;

  /// first_entry restricted to `ids` (same geometry, same tie rule); removed ones are
  /// skipped.
  Hit first_entry_among(std::span<const RewardId> ids, const Vec3& p0, const Vec3& d, double length,
                        double r, std::span<const Hidden> hidden = {}) const;

  /// Every alive reward within r of p (nearest images), each once, in no set order (grid
  /// order): sort, or select by id, where the order matters.
  void within(const Vec3& p, double r, std::vector<Sighting>& out) const;

  /// Displacement from p to reward id's nearest periodic image (plain difference otherwise).
  Vec3 offset_to(const Vec3& p, RewardId id) const;

 private:
  template <class Visit>
  void for_cells_near_segment(const Vec3& a, const Vec3& d, double length, double r,
                              Visit&& visit) const;
  template <class Visit>
  void for_cells_near_point(const Vec3& p, double r, Visit&& visit) const;

  int dims_;
  bool periodic_;
  Vec3 min_, size_;
  int n_[3];
  double cell_[3], inv_cell_[3];
  std::vector<Reward> rewards_;
  // Cell lists: rewards sorted by cell, start offsets per cell, positions copied in that
  // order so a query reads contiguous memory.
  std::vector<std::uint32_t> cell_start_;
  std::vector<double> xs_, ys_, zs_;
  std::vector<RewardId> ids_;
  std::vector<std::uint8_t> alive_;  // by slot
  std::vector<std::uint32_t> slot_;  // id -> slot
};

}  // namespace levysim

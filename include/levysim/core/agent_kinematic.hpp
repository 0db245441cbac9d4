#pragma once
/// @file agent_kinematic.hpp
/// The idealized searcher: a point that moves on exact straight segments at constant
/// speed (time = distance / speed), with no time step. Walls follow the arena's boundary
/// rule; sensing is continuous along every segment.

#include <cstdint>
#include <vector>

#include "levysim/core/agent.hpp"
#include "levysim/core/rng.hpp"

namespace levysim {

class KinematicAgent final : public Agent {
 public:
  /// `seed` is the trial's: the drift (search.drift_velocity, search.drift_noise) draws
  /// from its Wind stream.
  explicit KinematicAgent(const World& world, std::uint64_t seed = 0);

  /// The ground speed of the next moves (m/s): search.speed unless a drift changes it.
  void set_ground_speed(double v) { speed_ = v; }

  /// What a move changes in the agent itself (the drift stream, the ground speed): a team
  /// keeps it from before a member's pending move, to fly that move again exactly.
  struct Rewind {
    Rng drift_rng;
    double speed;
  };
  Rewind rewind_point() const { return {drift_rng_, speed_}; }
  void rewind(const Rewind& r) {
    drift_rng_ = r.drift_rng;
    speed_ = r.speed;
  }

  /// A flight with the idealized searcher's drift: ground velocity speed * d + u, with
  /// u = drift_velocity + N(0, drift_noise^2) per axis drawn once per flight, for the
  /// flight's commanded duration length / speed. Still a straight line, still exact.
  /// `believed` is speed * d * (time flown): what the searcher thinks it flew.
  MoveResult forage(AgentState& s, const Vec3& d, double length, const RewardField& field,
                    Sensing& sense, double t_limit,
                    std::vector<TrajectoryPoint>* trajectory) override;

  MoveResult move(AgentState& s, Vec3 d, double length, const RewardField& field, Sensing& sense,
                  double t_limit, Mode mode, std::vector<TrajectoryPoint>* trajectory) override;

  /// Straight to `radius` short of the point: exact, no sensing on the way.
  MoveResult approach(AgentState& s, const Vec3& offset, double radius, const RewardField& field,
                      Sensing& sense, double t_limit,
                      std::vector<TrajectoryPoint>* trajectory) override;

 private:
  const World& world_;
  double speed_;
  bool drift_;
  Rng drift_rng_;
  std::vector<Hidden> hidden_;  // scratch, reused across moves
  bool approaching_ = false;    // in approach(): its line is known free of obstacles
};

}  // namespace levysim

#pragma once
/// @file run_io.hpp
/// A finished run as data: what the renderer consumes, read back from a run folder or
/// taken from a TrialResult in memory. The renderer never sees the live simulator.

#include <stdexcept>
#include <string>
#include <vector>

#include "levysim/core/metrics.hpp"
#include "levysim/core/world.hpp"

namespace levysim {

struct RunData {
  World world;
  std::uint64_t seed = 0;
  std::string status;
  double time = 0, distance = 0;
  std::int64_t rewards_collected = 0, rewards_total = 0;
  std::vector<ClusterStats> clusters;
  std::vector<std::int32_t> arrival_order;
  std::vector<TrajectoryPoint> trajectory;
  std::vector<Reward> rewards;
  std::vector<double> collected_time;  ///< per reward, s; NaN: never
  /// Per reward, the team member that first collected (visited) it; -1: none. From
  /// events.csv; all 0 or -1 for a single searcher, or when events.csv is missing.
  std::vector<std::int32_t> collected_by;
  /// A team's trajectory is grouped by member (each member's rows in time order, member 0
  /// first); a single searcher's is as written.
  std::vector<double> tracking_error;  ///< quadrotor runs: per trajectory row, m
  /// Quadrotor runs: per trajectory row, the body-to-world rotation q_WB (the 3D view
  /// and the animation draw the vehicle at it); empty otherwise.
  std::vector<Eigen::Quaterniond> attitude;
};

/// The in-memory equivalent of a run folder (needs full logs).
RunData run_data(const World& world, const TrialResult& result);

/// A run folder that cannot be read back: bad input (exit 2), like a bad world file.
class RunError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// Reads summary.json, trajectory.csv and rewards.csv of a run folder, validated like user
/// input: every field present with the right type and range, cluster indices that exist,
/// rows that agree with the summary. Throws RunError naming the file (and line) and what
/// is wrong; never reads out of bounds on a hostile folder.
RunData load_run(const std::string& dir);

}  // namespace levysim

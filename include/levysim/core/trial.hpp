#pragma once
/// @file trial.hpp
/// One trial: place the rewards, then alternate Mode A (forage: fly the policy's flights,
/// sensing continuously) and Mode B (collect: while rewards lie within r_d, go to one
/// picked uniformly, collect it, look again) until the stop rule.

#include <atomic>
#include <functional>
#include <span>

#include "levysim/core/metrics.hpp"
#include "levysim/core/rng.hpp"
#include "levysim/core/search.hpp"
#include "levysim/core/world.hpp"

namespace levysim {

/// Default row limit of a trial's full logs (trajectory rows, events), 20 million.
inline constexpr std::size_t kMaxLogRows = 20'000'000;

/// Takes a trial's full logs while it runs (TrialOptions::log_sink), in chunks of about
/// kLogChunk rows: rows handed over are removed from the TrialResult, so a long run's
/// memory stays bounded. What is left at the end (always fewer than a chunk, and the
/// rewards) stays in the result. Throwing from a sink ends the trial with that exception.
class LogSink {
 public:
  virtual ~LogSink() = default;
  /// Trajectory rows; `vehicle` is empty or holds one sample per row (the quadrotor).
  virtual void trajectory(std::span<const TrajectoryPoint> rows,
                          std::span<const VehicleSample> vehicle) = 0;
  virtual void flights(std::span<const FlightRecord> rows) = 0;
  virtual void events(std::span<const Event> rows) = 0;
};
inline constexpr std::size_t kLogChunk = 16384;

struct TrialOptions {
  bool full_logs = true;  ///< keep trajectory, flights, events and reward outcomes
  /// When set (by a signal handler, say), the trial ends at its next flight with status
  /// `interrupted`.
  const std::atomic<bool>* cancel = nullptr;
  /// With full logs, the trial ends `log_limit` once the trajectory or the events reach
  /// this many rows: about 40 bytes each in memory, so the default holds 0.8 GB per log.
  /// (A ballistic flight in an empty periodic arena writes two rows per wrap for ever.)
  std::size_t max_log_rows = kMaxLogRows;
  /// With full logs: where the logs go as the trial runs (null: all kept in the result).
  LogSink* log_sink = nullptr;
  /// Mode A's flights from outside levysim (a Python policy, say), in place of the
  /// world's search.policy: called with the searcher's position (m) and the trial's own
  /// Search stream (the one Mode B's picks also draw from), so it is as reproducible as a
  /// built-in policy. It must return a unit direction (|d| within 1e-9 of 1, z = 0 in 2D)
  /// and a length > 0 (m, may be +inf); anything else ends the trial with
  /// std::invalid_argument. Detection, Mode B, walls and metrics stay levysim's.
  std::function<FlightPlan(const Vec3& position, Rng& rng)> policy = nullptr;
  /// With `policy`: its name in summary.json's `custom_policy` ("custom" when empty), so a
  /// run folder says that the world's search.policy did not draw its flights.
  std::string policy_name = {};
  /// Keep the time of every first collection (a visit, in NDF) in
  /// TrialResult::collection_times, without full logs: what a sweep's `--curves` samples.
  bool collection_times = false;
  /// For tests: run a single searcher through the team's machinery (each move kept
  /// pending, its rows held until it is committed). The outputs must not change.
  bool team_engine = false;
};

/// Runs one trial of a validated world: a single searcher, or a team (World::team) whose
/// members share the reward field, advanced in one exact event queue ordered by time (ties
/// by member index). Deterministic: the same world and seed give the
/// same result (wall_time aside). Rewards use the seed's Rewards stream, the policy its
/// Search stream.
TrialResult run_trial(const World& world, std::uint64_t seed, const TrialOptions& options = {});

}  // namespace levysim

#pragma once
/// @file trial.hpp
/// One trial: place the rewards, then alternate Mode A (forage: fly the policy's flights,
/// sensing continuously) and Mode B (collect: while rewards lie within r_d, go to one
/// picked uniformly, collect it, look again) until the stop rule.

#include <atomic>

#include "levysim/metrics.hpp"
#include "levysim/world.hpp"

namespace levysim {

/// Default row limit of a trial's full logs (trajectory rows, events), 20 million.
inline constexpr std::size_t kMaxLogRows = 20'000'000;

struct TrialOptions {
  bool full_logs = true;  ///< keep trajectory, flights, events and reward outcomes
  /// When set (by a signal handler, say), the trial ends at its next flight with status
  /// `interrupted`.
  const std::atomic<bool>* cancel = nullptr;
  /// With full logs, the trial ends `log_limit` once the trajectory or the events reach
  /// this many rows: about 40 bytes each in memory, so the default holds 0.8 GB per log.
  /// (A ballistic flight in an empty periodic arena writes two rows per wrap for ever.)
  std::size_t max_log_rows = kMaxLogRows;
};

/// Runs one trial of a validated world. Deterministic: the same world and seed give the
/// same result (wall_time aside). Rewards use the seed's Rewards stream, the policy its
/// Search stream.
TrialResult run_trial(const World& world, std::uint64_t seed, const TrialOptions& options = {});

}  // namespace levysim

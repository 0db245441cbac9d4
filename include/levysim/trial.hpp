#pragma once
/// @file trial.hpp
/// One trial: place the rewards, then alternate Mode A (forage: fly the policy's flights,
/// sensing continuously) and Mode B (collect: while rewards lie within r_d, go to one
/// picked uniformly, collect it, look again) until the stop rule.

#include <atomic>

#include "levysim/metrics.hpp"
#include "levysim/world.hpp"

namespace levysim {

struct TrialOptions {
  bool full_logs = true;  ///< keep trajectory, flights, events and reward outcomes
  /// When set (by a signal handler, say), the trial ends at its next flight with status
  /// `interrupted`.
  const std::atomic<bool>* cancel = nullptr;
};

/// Runs one trial of a validated world. Deterministic: the same world and seed give the
/// same result (wall_time aside). Rewards use the seed's Rewards stream, the policy its
/// Search stream.
TrialResult run_trial(const World& world, std::uint64_t seed, const TrialOptions& options = {});

}  // namespace levysim

#pragma once
/// @file output.hpp
/// Run folders: summary.json, trajectory.csv, flights.csv, events.csv, rewards.csv.
/// Every file is written to a temporary name and renamed into place, so a reader never
/// sees half a file.

#include <nlohmann/json.hpp>
#include <string>

#include "levysim/metrics.hpp"
#include "levysim/world.hpp"

namespace levysim {

/// Writes `content` to `path` atomically (temporary file in the same folder, then
/// rename). Throws std::runtime_error naming the path on failure.
void write_file_atomic(const std::string& path, const std::string& content);

/// summary.json's content.
nlohmann::ordered_json summary_json(const World& world, const TrialResult& result);

/// Writes the run folder (created if needed): summary.json always; the CSV logs when
/// `full_logs`.
void write_run(const std::string& dir, const World& world, const TrialResult& result,
               bool full_logs);

/// A short human summary: per cluster, arrival time and distance; totals.
std::string format_summary(const World& world, const TrialResult& result);

}  // namespace levysim

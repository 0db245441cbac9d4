#pragma once
/// @file output.hpp
/// Run folders: summary.json, trajectory.csv, flights.csv, events.csv, rewards.csv.
/// Every file is written to a temporary name and renamed into place, so a reader never
/// sees half a file.

#include <cstdio>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <string_view>

#include "levysim/core/metrics.hpp"
#include "levysim/core/trial.hpp"
#include "levysim/core/world.hpp"

namespace levysim {

/// A file that appears complete or not at all: written, buffered, to `path.tmp.<pid>` in
/// the same folder, then flushed, fsync'ed, renamed over `path` by commit() and the folder
/// fsync'ed (durable.hpp). Destroyed
/// without commit (an exception on the way), it removes the temporary file. Errors
/// (cannot open, disk full, cannot rename) throw std::runtime_error naming the path.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;
  void write(std::string_view text);
  void commit();

 private:
  std::string path_, tmp_;
  std::FILE* file_ = nullptr;
  bool fault_signal_ = false;
};

/// Writes `content` to `path` atomically (an AtomicFile).
void write_file_atomic(const std::string& path, const std::string& content);

/// summary.json's content.
nlohmann::ordered_json summary_json(const World& world, const TrialResult& result);

/// Writes a run folder as the trial runs (TrialOptions::log_sink): trajectory.csv,
/// flights.csv and events.csv stream to their temporary files chunk by chunk, so memory
/// stays bounded however long the run. finish() writes the rest, rewards.csv and, last,
/// summary.json, and publishes every file. Destroyed without finish() (the run threw), it
/// publishes nothing and leaves no temporary file.
class RunWriter final : public LogSink {
 public:
  RunWriter(const std::string& dir, const World& world);
  void trajectory(std::span<const TrajectoryPoint> rows,
                  std::span<const VehicleSample> vehicle) override;
  void flights(std::span<const FlightRecord> rows) override;
  void events(std::span<const Event> rows) override;
  void finish(const World& world, const TrialResult& result);

 private:
  std::string dir_;
  bool vehicle_;
  bool attitude_;
  AtomicFile trajectory_, flights_, events_;
};

/// Writes the run folder (created if needed): summary.json always; the CSV logs when
/// `full_logs` (from the result in memory, through a RunWriter).
void write_run(const std::string& dir, const World& world, const TrialResult& result,
               bool full_logs);

/// The text of one of a run's CSV logs ("trajectory", "flights", "events" or "rewards"),
/// exactly as write_run writes that file (the result must hold full logs, all in memory:
/// no LogSink). Throws std::invalid_argument for another name.
std::string log_csv(const World& world, const TrialResult& result, std::string_view log);

/// A short human summary: per cluster, arrival time and distance; totals.
std::string format_summary(const World& world, const TrialResult& result);

}  // namespace levysim

#pragma once
// Internal to the sweep: the database, the plan of a sweep and the pool of trial
// threads, shared by the threaded sweep (sweep.cpp) and the MPI one (sweep_mpi.cpp).

#include <fmt/format.h>
#include <sqlite3.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <deque>
#include <map>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "levysim/core/metrics.hpp"
#include "levysim/core/types.hpp"
#include "levysim/core/world.hpp"
#include "levysim/sweep/sweep.hpp"

namespace levysim::detail {

// The metrics a sweep stores for every trial, in column order.
const std::vector<std::string> kMetrics = {
    "time", "distance", "rewards_collected", "rewards_total", "visits", "flights", "efficiency",
    // With agent.battery (empty otherwise): electrical Wh, and rewards per Wh.
    "energy_wh", "rewards_per_wh"};
const std::vector<std::string> kStatuses = {
    "completed", "max_time", "max_flights", "lost_control", "crashed", "battery_depleted", "error"};

struct Row {
  std::int64_t point, trial;
  std::uint64_t seed;
  std::string status, failure;
  std::vector<double> metrics;
  double wall_time;
  /// Per cluster, in file order: first_detection_time, first_collection_time (s; NaN:
  /// never), flattened.
  std::vector<double> clusters = {};
  /// With --curves: rewards collected by each of the sweep's curve times (empty: none).
  std::vector<double> curve = {};
};

// Row::clusters as stored in sweep.db: numbers separated by spaces, "nan" for none.
inline std::string encode_clusters(const std::vector<double>& v) {
  std::string s;
  for (double x : v) {
    if (!s.empty()) s += ' ';
    s += std::isfinite(x) ? fmt::format("{}", x) : std::string("nan");
  }
  return s;
}
inline std::vector<double> decode_clusters(const std::string& s) {
  std::vector<double> v;
  std::size_t i = 0;
  while (i < s.size()) {
    std::size_t j = s.find(' ', i);
    if (j == std::string::npos) j = s.size();
    const std::string tok = s.substr(i, j - i);
    char* end = nullptr;
    const double x = tok == "nan" ? kNaN : std::strtod(tok.c_str(), &end);
    if (tok != "nan" && (tok.empty() || end != tok.c_str() + tok.size()))
      throw std::invalid_argument(
          fmt::format("sweep.db: a per-cluster time '{}' is not a number", tok.substr(0, 40)));
    v.push_back(x);
    i = j + 1;
  }
  return v;
}

// A prepared statement, finalized whatever happens (an exception mid-read included: a
// statement left open makes sqlite3_close fail and leak the connection).
struct StmtDeleter {
  void operator()(sqlite3_stmt* st) const { sqlite3_finalize(st); }
};
using Stmt = std::unique_ptr<sqlite3_stmt, StmtDeleter>;

class Db {
 public:
  /// Opens (creating) a sweep's database for writing.
  explicit Db(const std::string& path) : path_(path) {
    try {
      open_for_writing();
    } catch (...) {
      sqlite3_close(db_);  // the destructor does not run for a constructor that throws
      throw;
    }
  }

 private:
  void open_for_writing() {
    const std::string& path = path_;
    if (sqlite3_open(path.c_str(), &db_) != SQLITE_OK)
      throw std::runtime_error(fmt::format("{}: cannot open: {}", path, sqlite3_errmsg(db_)));
    exec("PRAGMA journal_mode=WAL");
    // FULL: a commit is on disk (WAL and its sync) before the trial counts as stored, so a
    // power cut cannot take back committed trials. It costs one fsync per batch.
    exec("PRAGMA synchronous=FULL");
    std::string cols;
    for (const auto& m : kMetrics) cols += ", " + m + " REAL";
    exec("CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT)");
    exec(
        "CREATE TABLE IF NOT EXISTS trials (point INTEGER, trial INTEGER, seed INTEGER, status "
        "TEXT" +
        cols + ", failure TEXT, wall_time REAL, clusters TEXT, PRIMARY KEY (point, trial))");
    // --curves: each trial's samples, beside its row (a table of its own, so a sweep.db
    // from before it still opens).
    exec(
        "CREATE TABLE IF NOT EXISTS curves (point INTEGER, trial INTEGER, rewards TEXT, PRIMARY "
        "KEY (point, trial))");
    // A sweep.db from before per-cluster times cannot take new rows.
    bool has_clusters = false;
    const Stmt st = prepare("SELECT name FROM pragma_table_info('trials')");
    while (sqlite3_step(st.get()) == SQLITE_ROW) has_clusters |= text(st.get(), 0) == "clusters";
    if (!has_clusters)
      throw std::runtime_error(fmt::format(
          "{}: written by an older levysim (no per-cluster times); run the sweep again into a "
          "new folder",
          path));
  }

 public:
  struct ReadOnly {};
  /// Opens an existing database without writing anything, not even WAL files (a merge's
  /// inputs stay as they were).
  Db(const std::string& path, ReadOnly) : path_(path) {
    std::string uri = "file:";
    for (char c : path) {
      if (c == '%' || c == '?' || c == '#')
        uri += fmt::format("%{:02X}", static_cast<unsigned char>(c));
      else
        uri += c;
    }
    uri += "?immutable=1";
    if (sqlite3_open_v2(uri.c_str(), &db_, SQLITE_OPEN_READONLY | SQLITE_OPEN_URI, nullptr) !=
        SQLITE_OK) {
      const std::string why = sqlite3_errmsg(db_);
      sqlite3_close(db_);  // a handle comes back even when opening fails
      throw std::invalid_argument(
          fmt::format("{}: cannot open as a sweep database: {}", path, why));
    }
    try {
      prepare_check("SELECT point, trial, seed, status, failure, wall_time, clusters FROM trials");
      prepare_check("SELECT value FROM meta");
    } catch (const std::exception&) {
      sqlite3_close(db_);
      throw std::invalid_argument(fmt::format(
          "{}: not a levysim sweep database of this version (no trials table with per-cluster "
          "times)",
          path));
    }
  }
  ~Db() { sqlite3_close(db_); }
  const std::string& path() const { return path_; }
  Db(const Db&) = delete;
  Db& operator=(const Db&) = delete;

  void exec(const std::string& sql) {
    char* err = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &err) != SQLITE_OK) {
      const std::string msg = err ? err : "?";
      sqlite3_free(err);
      throw std::runtime_error(fmt::format("sweep.db: {} ({})", msg, sql.substr(0, 60)));
    }
  }

  std::string meta(const std::string& key) {
    const Stmt st = prepare("SELECT value FROM meta WHERE key = ?");
    sqlite3_bind_text(st.get(), 1, key.c_str(), -1, SQLITE_TRANSIENT);
    return sqlite3_step(st.get()) == SQLITE_ROW ? text(st.get(), 0) : std::string();
  }
  void set_meta(const std::string& key, const std::string& value) {
    const Stmt st = prepare("INSERT OR REPLACE INTO meta (key, value) VALUES (?, ?)");
    sqlite3_bind_text(st.get(), 1, key.c_str(), -1, SQLITE_TRANSIENT);
    sqlite3_bind_text(st.get(), 2, value.c_str(), -1, SQLITE_TRANSIENT);
    if (sqlite3_step(st.get()) != SQLITE_DONE)
      throw std::runtime_error(fmt::format("{}: {}", path_, sqlite3_errmsg(db_)));
  }

  std::set<std::pair<std::int64_t, std::int64_t>> done() {
    std::set<std::pair<std::int64_t, std::int64_t>> out;
    const Stmt st = prepare("SELECT point, trial FROM trials");
    while (sqlite3_step(st.get()) == SQLITE_ROW)
      out.emplace(sqlite3_column_int64(st.get(), 0), sqlite3_column_int64(st.get(), 1));
    return out;
  }

  // One transaction for the batch: a crash leaves whole rows or none.
  void insert(const std::vector<Row>& rows) {
    // Test hook: storage fails once this process has stored N rows (a full disk).
    const char* fault = std::getenv("LEVYSIM_FAULT_STORAGE_AFTER");
    if (fault && stored_ + static_cast<std::int64_t>(rows.size()) > std::atol(fault))
      throw std::runtime_error(
          fmt::format("{}: storing trials failed: disk I/O error (test fault); the sweep stops "
                      "(finished trials are kept; --resume continues)",
                      path_));
    stored_ += static_cast<std::int64_t>(rows.size());
    exec("BEGIN");
    std::string q = "INSERT INTO trials VALUES (?, ?, ?, ?";
    for (std::size_t i = 0; i < kMetrics.size(); ++i) q += ", ?";
    q += ", ?, ?, ?)";
    const Stmt stmt = prepare(q);
    sqlite3_stmt* st = stmt.get();
    Stmt curve_st;
    for (const auto& r : rows) {
      int k = 1;
      sqlite3_bind_int64(st, k++, r.point);
      sqlite3_bind_int64(st, k++, r.trial);
      sqlite3_bind_int64(st, k++, static_cast<sqlite3_int64>(r.seed));
      sqlite3_bind_text(st, k++, r.status.c_str(), -1, SQLITE_TRANSIENT);
      for (double m : r.metrics)
        std::isfinite(m) ? sqlite3_bind_double(st, k++, m) : sqlite3_bind_null(st, k++);
      sqlite3_bind_text(st, k++, r.failure.c_str(), -1, SQLITE_TRANSIENT);
      sqlite3_bind_double(st, k++, r.wall_time);
      sqlite3_bind_text(st, k++, encode_clusters(r.clusters).c_str(), -1, SQLITE_TRANSIENT);
      if (sqlite3_step(st) != SQLITE_DONE) {
        // The message before the rollback: after it SQLite says "not an error".
        const std::string why = sqlite3_errmsg(db_);
        exec("ROLLBACK");
        throw std::runtime_error(
            fmt::format("{}: storing trials failed: {}; the sweep stops (finished trials are "
                        "kept; --resume continues)",
                        path_, why));
      }
      sqlite3_reset(st);
      if (!r.curve.empty()) {
        if (!curve_st) curve_st = prepare("INSERT INTO curves VALUES (?, ?, ?)");
        sqlite3_bind_int64(curve_st.get(), 1, r.point);
        sqlite3_bind_int64(curve_st.get(), 2, r.trial);
        sqlite3_bind_text(curve_st.get(), 3, encode_clusters(r.curve).c_str(), -1,
                          SQLITE_TRANSIENT);
        if (sqlite3_step(curve_st.get()) != SQLITE_DONE) {
          const std::string why = sqlite3_errmsg(db_);
          exec("ROLLBACK");
          throw std::runtime_error(fmt::format(
              "{}: storing trials failed: {}; the sweep stops (finished trials are kept; "
              "--resume continues)",
              path_, why));
        }
        sqlite3_reset(curve_st.get());
      }
    }
    exec("COMMIT");
  }

  std::vector<Row> all() {
    std::vector<Row> out;
    std::string q = "SELECT point, trial, seed, status";
    for (const auto& m : kMetrics) q += ", " + m;
    q += ", failure, wall_time, clusters FROM trials ORDER BY point, trial";
    const Stmt stmt = prepare(q);
    sqlite3_stmt* st = stmt.get();
    while (sqlite3_step(st) == SQLITE_ROW) {
      Row r;
      r.point = sqlite3_column_int64(st, 0);
      r.trial = sqlite3_column_int64(st, 1);
      r.seed = static_cast<std::uint64_t>(sqlite3_column_int64(st, 2));
      // Read back as input: a NULL where text belongs is kept empty for the checks.
      const unsigned char* status = sqlite3_column_text(st, 3);
      r.status = status ? reinterpret_cast<const char*>(status) : "";
      for (std::size_t i = 0; i < kMetrics.size(); ++i) {
        const int c = static_cast<int>(4 + i);
        r.metrics.push_back(
            sqlite3_column_type(st, c) == SQLITE_NULL ? kNaN : sqlite3_column_double(st, c));
      }
      const unsigned char* f = sqlite3_column_text(st, static_cast<int>(4 + kMetrics.size()));
      r.failure = f ? reinterpret_cast<const char*>(f) : "";
      const unsigned char* cl = sqlite3_column_text(st, static_cast<int>(6 + kMetrics.size()));
      r.clusters = decode_clusters(cl ? reinterpret_cast<const char*>(cl) : "");
      out.push_back(std::move(r));
    }
    // The curves, where the database has them (a sweep.db from before --curves has none).
    bool has_curves = false;
    {
      const Stmt t = prepare("SELECT name FROM sqlite_master WHERE type = 'table'");
      while (sqlite3_step(t.get()) == SQLITE_ROW) has_curves |= text(t.get(), 0) == "curves";
    }
    if (has_curves && !out.empty()) {
      std::map<std::pair<std::int64_t, std::int64_t>, std::size_t> at;
      for (std::size_t i = 0; i < out.size(); ++i) at[{out[i].point, out[i].trial}] = i;
      const Stmt c = prepare("SELECT point, trial, rewards FROM curves");
      while (sqlite3_step(c.get()) == SQLITE_ROW) {
        const auto it =
            at.find({sqlite3_column_int64(c.get(), 0), sqlite3_column_int64(c.get(), 1)});
        if (it == at.end())
          throw std::invalid_argument(
              fmt::format("{}: a curve for point {} trial {}, which has no row", path_,
                          sqlite3_column_int64(c.get(), 0), sqlite3_column_int64(c.get(), 1)));
        out[it->second].curve = decode_clusters(text(c.get(), 2));
      }
    }
    return out;
  }

 private:
  static std::string text(sqlite3_stmt* st, int column) {
    const unsigned char* t = sqlite3_column_text(st, column);
    return t ? reinterpret_cast<const char*>(t) : "";  // NULL reads as empty
  }
  Stmt prepare(const std::string& q) {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db_, q.c_str(), -1, &st, nullptr) != SQLITE_OK) {
      sqlite3_finalize(st);
      throw std::runtime_error(fmt::format("{}: {}", path_, sqlite3_errmsg(db_)));
    }
    return Stmt(st);
  }
  void prepare_check(const std::string& q) { prepare(q); }
  sqlite3* db_ = nullptr;
  std::string path_;
  std::int64_t stored_ = 0;
};

/// What a sweep.db says its sweep is: read back as input, every field checked.
struct StoredSweep {
  nlohmann::ordered_json spec, world;
  std::vector<GridAxis> axes;
  std::size_t points = 1;
  int trials = 0;
};

/// Parses the spec and the resolved world stored in a sweep.db. Throws
/// std::invalid_argument naming `where` when either is malformed.
inline StoredSweep parse_stored_sweep(const std::string& spec_text, const std::string& world_text,
                                      const std::string& where) {
  StoredSweep s;
  try {
    s.spec = nlohmann::ordered_json::parse(spec_text);
    s.world = nlohmann::ordered_json::parse(world_text);
    if (!s.spec.is_object() || !s.world.is_object())
      throw std::invalid_argument("the spec and the world must be JSON objects");
    const auto& t = s.spec.at("trials");
    if (!t.is_number_integer() || t.get<std::int64_t>() < 1 || t.get<std::int64_t>() > 1000000000)
      throw std::invalid_argument("trials must be a whole number from 1 to 1e9");
    s.trials = t.get<int>();
    const auto& grid = s.spec.at("grid");
    if (!grid.is_array()) throw std::invalid_argument("grid must be a list of axes");
    double points = 1;
    for (const auto& a : grid) {
      GridAxis axis{a.at("key").get<std::string>(), a.at("values").get<std::vector<std::string>>()};
      if (axis.values.empty()) throw std::invalid_argument("a grid axis has no values");
      points *= static_cast<double>(axis.values.size());
      if (points > static_cast<double>(kMaxGridPoints))
        throw std::invalid_argument("more grid points than a sweep may have");
      s.axes.push_back(std::move(axis));
    }
    s.points = static_cast<std::size_t>(points);
    if (s.world.contains("rewards") && !s.world["rewards"].is_object())
      throw std::invalid_argument("the world's rewards are not an object");
    if (s.world.contains("rewards") && s.world["rewards"].contains("clusters") &&
        !s.world["rewards"]["clusters"].is_array())
      throw std::invalid_argument("the world's clusters are not a list");
  } catch (const nlohmann::json::exception& e) {
    throw std::invalid_argument(
        fmt::format("{}: the stored sweep is unreadable: {}", where, e.what()));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(
        fmt::format("{}: the stored sweep is unreadable: {}", where, e.what()));
  }
  return s;
}

/// Trials this process has started (for tests of how soon a failing sweep stops).
std::int64_t trials_started();

/// Rows read back from a sweep.db are input: each must name a grid point and trial of
/// this sweep, a known status and the right number of metrics. Throws
/// std::invalid_argument naming the file and the row.
inline void check_rows(const std::vector<Row>& rows, std::size_t points, int trials,
                       const std::string& path) {
  for (const auto& r : rows) {
    const std::string where =
        fmt::format("{}: trials row (point {}, trial {})", path, r.point, r.trial);
    if (r.point < 0 || static_cast<std::size_t>(r.point) >= points)
      throw std::invalid_argument(
          fmt::format("{}: the point is outside this sweep's grid (0 to {})", where, points - 1));
    if (r.trial < 0 || r.trial >= trials)
      throw std::invalid_argument(
          fmt::format("{}: the trial is outside 0 to {}", where, trials - 1));
    if (std::find(kStatuses.begin(), kStatuses.end(), r.status) == kStatuses.end())
      throw std::invalid_argument(
          fmt::format("{}: status '{}' is not one levysim writes", where, r.status.substr(0, 40)));
    if (r.metrics.size() != kMetrics.size())
      throw std::invalid_argument(
          fmt::format("{}: {} metrics, expected {}", where, r.metrics.size(), kMetrics.size()));
  }
}

struct TrialId {
  std::int64_t point, trial;
};

/// Everything a sweep needs before it touches a file: the worlds of every grid point
/// (loaded and validated), the spec stored in sweep.db, and the output folder.
struct SweepPlan {
  World base;
  std::vector<std::vector<std::string>> points;
  std::vector<World> worlds;
  std::string out;
  nlohmann::ordered_json spec;
  std::vector<double> curve_times;  ///< s; empty: no --curves
};
SweepPlan plan_sweep(const SweepOptions& o);

/// Creates the folder and opens sweep.db, refusing a foreign or unresumable one; returns
/// the trials still to run (this shard's, in point-then-trial order) and fills the
/// summary's total and skipped counts.
std::vector<TrialId> open_sweep(const SweepOptions& o, const SweepPlan& plan, Db& db,
                                SweepSummary& sum);

/// The output folder and its sweep.db (after --force deleted an old one), refusing an
/// existing sweep unless resuming.
std::unique_ptr<Db> create_sweep_db(const SweepOptions& o, const SweepPlan& plan);

/// Throws std::runtime_error when any trial of this shard is not in sweep.db: a sweep never
/// reports success over missing trials (a worker that died, a lost message).
void check_complete(const SweepOptions& o, const SweepPlan& plan, Db& db);

/// Runs one trial to its row. Returns false when it was interrupted (not to be stored).
bool run_one(const SweepPlan& plan, TrialId id, const std::atomic<bool>* cancel, Row& row);

/// trials.csv, summary.csv and sweep.json from the database.
void write_outputs(Db& db, nlohmann::ordered_json spec,
                   const std::vector<std::vector<std::string>>& points,
                   const std::vector<GridAxis>& axes, const std::string& out,
                   const nlohmann::ordered_json& world);

/// Worker threads taking trials from a queue the owner fills, handing back rows.
/// After cancel is set no new trial starts; running ones end interrupted, unstored.
class TrialPool {
 public:
  TrialPool(const SweepPlan& plan, int threads, const std::atomic<bool>* cancel);
  ~TrialPool();
  TrialPool(const TrialPool&) = delete;
  TrialPool& operator=(const TrialPool&) = delete;

  void add(const std::vector<TrialId>& ids);
  void close();  ///< no more trials will be added; threads exit when the queue is empty
  std::size_t queued() const;
  int threads() const { return static_cast<int>(threads_.size()); }
  /// Waits up to `timeout` for a finished row, the end of every thread, or the queue
  /// falling below `refill_below` (when open); returns up to `max` rows.
  std::vector<Row> take(std::chrono::milliseconds timeout, std::size_t max,
                        std::size_t refill_below = 0);
  bool finished() const;  ///< every thread has exited and every row has been taken

 private:
  const SweepPlan& plan_;
  const std::atomic<bool>* cancel_;
  mutable std::mutex mu_;
  std::condition_variable work_cv_, row_cv_;
  std::deque<TrialId> queue_;
  std::deque<Row> rows_;
  bool closed_ = false;
  int live_ = 0;
  std::vector<std::thread> threads_;
};

/// Counts failures, commits a batch and reports progress.
void commit(Db& db, const std::vector<Row>& rows, SweepSummary& sum, const SweepOptions& o,
            std::int64_t& written);

/// The default thread count: every CPU this process may run on.
int default_threads();
/// True when that is fewer than the machine has (bound by a launcher or taskset).
bool bound_to_subset();

}  // namespace levysim::detail

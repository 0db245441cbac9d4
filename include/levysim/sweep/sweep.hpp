#pragma once
/// @file sweep.hpp
/// Batches of trials over a grid of world parameters, stored as they finish.
///
/// Seeds: trial t of grid point g of a world with seed s runs with
/// trial_seed(s, g, t) = splitmix64 applied to s, then g, then t (see sweep.cpp), so a
/// sweep's results do not depend on thread count or order, and any one trial can be run
/// alone with `levysim run WORLD --set <its grid values> --seed <its seed>`.

#include <atomic>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include "levysim/core/types.hpp"

namespace levysim {

/// One grid axis: a world key and its values as YAML scalars ("1.5", "levy").
struct GridAxis {
  std::string key;
  std::vector<std::string> values;
};

/// Parses `key=a:b:step` (inclusive range) or `key=v1,v2,...`. Throws
/// std::invalid_argument with a message naming the axis.
GridAxis parse_grid_axis(const std::string& text);

/// The product of the axes, first axis slowest; each point a list of `key=value`.
std::vector<std::vector<std::string>> grid_points(const std::vector<GridAxis>& axes);

std::uint64_t trial_seed(std::uint64_t world_seed, std::uint64_t point, std::uint64_t trial);

/// Mean, sample standard deviation and the half-width of the 95% confidence interval of
/// the mean (Student's t with n - 1 degrees of freedom); NaN where undefined.
struct Stats {
  double mean, sd, ci95;
  std::size_t n;
};
Stats describe(const std::vector<double>& x);

/// Most grid points a sweep may have (each point's world is loaded and kept), and most
/// trials in all.
inline constexpr std::size_t kMaxGridPoints = 100'000;
inline constexpr std::int64_t kMaxSweepTrials = 1'000'000'000;

struct SweepOptions {
  std::string world;
  std::vector<std::string> sets;  ///< fixed overrides for every trial
  std::vector<GridAxis> axes;
  int trials = 10;
  int threads = 0;  ///< 0: all cores
  std::string out;
  bool resume = false;
  /// Called once before the first trial, then after every commit; may be empty.
  std::function<void(std::int64_t done, std::int64_t total)> progress;
  /// Set from outside (Ctrl-C): no new trials start, running ones end `interrupted` and
  /// are not stored; every finished trial is kept and the outputs are written.
  const std::atomic<bool>* cancel = nullptr;
  int shard_index = 0, shard_count = 1;  ///< run only trials whose index % count == index
  bool force = false;  ///< start over: delete an existing sweep.db in the output folder
  /// Ensemble curves (opt-in, README "Ensemble figures"): each trial's rewards collected
  /// at `curve_samples` evenly spaced times from 0 to `curve_until` s (0: the grid's
  /// largest stop.max_time, which must then be finite), kept in sweep.db and summarised
  /// per grid point in curves.csv. 0 samples: none.
  int curve_samples = 0;
  double curve_until = 0;
};

struct SweepSummary {
  std::int64_t total = 0, ran = 0, skipped = 0, failed = 0;
  double wall_time = 0;  ///< all of it (s): loading, MPI start-up, trials, outputs
  double run_time = 0;   ///< from the first trial handed out to the last row committed (s)
  bool interrupted = false;
  int workers = 0;        ///< trial threads, summed over every MPI rank
  double trial_time = 0;  ///< wall time of the trials run now, summed (s)
  int rank = 0;           ///< this process's MPI rank: only rank 0 writes and reports
  int ranks = 1;
  std::int64_t missing = 0;  ///< merge: trials of the sweep that no shard holds
  /// Fraction of the workers' time spent in trials while the sweep ran them,
  /// trial_time / (run_time * workers): 1 minus the cost of scheduling, committing and
  /// the idle tail.
  double busy() const {
    return run_time > 0 && workers > 0 ? trial_time / (run_time * workers) : 0;
  }
};

/// Merges shard folders (each a `--shard i/n` sweep of the same spec) into `out` and
/// writes its outputs, equal to those of the unsharded sweep. The shards are opened read
/// only and never modified. Throws std::invalid_argument on mismatched shards, and on an
/// incomplete set (a missing shard, or one stopped half-way) unless `partial`; the
/// summary's `missing` says how many trials are absent either way.
SweepSummary merge_sweeps(const std::vector<std::string>& shards, const std::string& out,
                          bool partial = false);

/// One gated comparison: a grid point's metric, new against baseline.
struct GateCheck {
  std::string point;   ///< the grid values, "search.mu=1.5 search.detection_radius=5"
  std::string metric;  ///< efficiency, rewards_collected or time
  double baseline_mean, baseline_ci, new_mean, new_ci;
  bool regressed;
};

/// Compares two summary.csv files point by point (matched by their grid values). A
/// metric regresses when it moved in the worse direction (efficiency and
/// rewards_collected down, time up) by more than sqrt(ci_new^2 + ci_old^2) +
/// tolerance |old mean|: beyond both confidence intervals and the allowed slack.
/// Points missing from either side are reported as regressions. Writes a JUnit XML
/// report to `junit` when it is not empty. Throws std::runtime_error on unreadable files.
/// The gate's inputs, checked before a sweep runs: the baseline is a readable levysim
/// summary.csv whose gated columns hold numbers, and the JUnit file's folder exists and is
/// writable. Throws std::invalid_argument naming the option.
void check_gate_inputs(const std::string& baseline_csv, const std::string& junit);

std::vector<GateCheck> compare_with_baseline(const std::string& summary_csv,
                                             const std::string& baseline_csv, double tolerance,
                                             const std::string& junit = "");

/// mu_opt located by a fitted peak: a quadratic in mu fitted to lambda*eta, weighted by
/// 1/ci95^2, over the nine grid points around the best one; its standard error from
/// 2000 refits with each mean drawn within its interval (seeded). That error ignores the
/// choice of fit window; bootstrap_mu_opt gives the honest one.
struct PeakFit {
  double mu_opt, standard_error, peak;
  double lo95 = kNaN, hi95 = kNaN;              ///< bootstrap percentile interval
  double window_min = kNaN, window_max = kNaN;  ///< mu_opt over 7-, 9- and 11-point windows
};
PeakFit fit_peak(const std::vector<double>& mu, const std::vector<double>& value,
                 const std::vector<double>& ci95);

/// mu_opt from per-trial values (`samples[i]` at grid point mu[i]): the 9-point fit of the
/// means (weights 1/se^2), with the uncertainty of a bootstrap over trials that also
/// varies the fit window: each of `replicates` resamples every point's trials with
/// replacement and fits over 7, 9 or 11 points (drawn uniformly) around its best point.
/// standard_error is the replicates' standard deviation, lo95/hi95 their 2.5% and 97.5%
/// quantiles; window_min/max the spread of the point estimate over the three windows.
/// NaN mu_opt: no interior maximum; NaN error: under half the replicates had one.
PeakFit bootstrap_mu_opt(const std::vector<double>& mu,
                         const std::vector<std::vector<double>>& samples, int replicates = 1000,
                         std::uint64_t seed = 1);

struct MuOptRow {
  double lambda_over_rd;
  PeakFit fit;
  double predicted_ln, predicted_ln2;  ///< 2 - 1/ln(L) and 2 - 1/ln(L)^2
};

/// The mu_opt study (docs/model.md, section 12): for each lambda/r_d, a non-destructive
/// uniform field (r_d = 1, density 1/(2 lambda), about 5000 rewards, periodic), a path of
/// path_per_lambda * lambda metres per trial, a sweep over mu, and the fitted peak.
/// Sweeps go to out/L<lambda>/; study.csv tabulates the result.
std::vector<MuOptRow> study_mu_opt(const std::string& world, const std::vector<double>& lambdas,
                                   const GridAxis& mu_axis, int trials, int threads,
                                   double path_per_lambda, const std::string& out, bool quiet);

/// True when this build has MPI (CMake option LEVYSIM_MPI, on when MPI is found).
bool mpi_built();

/// Whether this process was started by an MPI launcher (mpirun, mpiexec, srun), read from
/// the launcher's environment (OMPI_COMM_WORLD_SIZE, PMI_SIZE, PMI_RANK, PMIX_RANK);
/// `size` gets the rank count when the launcher tells it, else -1.
bool mpi_launched(int* size = nullptr);

/// Thrown on every rank but 0 when the sweep could not start (rank 0 reports why).
struct SweepAborted : std::runtime_error {
  int exit_code;
  explicit SweepAborted(int code) : std::runtime_error("sweep aborted"), exit_code(code) {}
};

/// The sweep across the ranks of MPI_COMM_WORLD (collective: every rank calls it with the
/// same options; it initialises and finalises MPI). Rank 0 opens the database, hands out
/// trials in chunks as ranks ask for them (guided: about remaining / (2 x workers), at
/// least 1, at most what the rank asked for), runs trials on its own threads too, and
/// commits every row as it arrives; the outputs are those of run_sweep. Each rank runs
/// `threads` trial threads (0: the cores of its host divided among the ranks there).
/// Throws std::logic_error when built without MPI.
SweepSummary run_sweep_mpi(const SweepOptions& options);

/// Runs the sweep into `out`: sweep.db (SQLite, WAL, a transaction per finished batch),
/// then trials.csv, summary.csv and sweep.json from the database. Throws on bad input
/// (WorldError, std::invalid_argument) and on I/O failure (std::runtime_error).
SweepSummary run_sweep(const SweepOptions& options);

}  // namespace levysim

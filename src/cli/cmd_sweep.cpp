// levysim sweep, study and merge.
#include <fmt/format.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

#include "cli.hpp"
#include "levysim/io/log.hpp"
#include "levysim/io/world_io.hpp"
#include "levysim/sweep/sweep.hpp"
#include "levysim/version.hpp"

namespace fs = std::filesystem;

namespace levysim::cli {

namespace {

struct SweepArgs {
  std::string world;
  std::vector<std::string> grid, sets;
  int trials = 10, threads = 0;
  std::string out;
  bool resume = false, force = false, quiet = false;
  std::string baseline, junit, shard;
  bool no_charts = false;
  double tolerance = 0.0;
  FigureArgs figure;
  int curves = 0;
  double curves_until = 0;
};

int cmd_sweep(const SweepArgs& a) {
  // The charts' options are checked before any trial runs, not after the sweep.
  const auto chart = figure_options(a.figure);
  SweepOptions o;
  o.world = a.world;
  o.sets = a.sets;
  o.trials = a.trials;
  o.threads = a.threads;
  o.out = a.out;
  o.resume = a.resume;
  o.cancel = &g_interrupted;
  if (a.curves_until > 0 && a.curves == 0)
    throw std::invalid_argument("--curves-until is the curves' end: it needs --curves N");
  o.curve_samples = a.curves;
  o.curve_until = a.curves_until;
  if (!a.shard.empty()) {
    int i = -1, n = -1;
    char slash = 0;
    std::istringstream in(a.shard);
    if (!(in >> i >> slash >> n) || slash != '/' || !in.eof())
      throw std::invalid_argument(fmt::format("--shard {}: expected i/n, e.g. 0/4", a.shard));
    o.shard_index = i, o.shard_count = n;
  }
  // The gate's files are checked before any trial runs, not after the whole sweep.
  check_gate_inputs(a.baseline, a.junit);
  if (!a.junit.empty() && a.baseline.empty())
    throw std::invalid_argument("--junit writes the gate's report: it needs --baseline");
  catch_interrupts();
  for (const auto& g : a.grid) o.axes.push_back(parse_grid_axis(g));
  o.force = a.force;
  // Started by mpirun or srun: one sweep across every rank, or a clear refusal (N copies
  // of a threaded sweep into one folder would fight over it).
  int ranks = -1;
  const bool mpi = mpi_launched(&ranks);
  if (mpi && !mpi_built() && ranks != 1)
    throw std::invalid_argument(
        "started by an MPI launcher, but this levysim was built without MPI; install "
        "libopenmpi-dev and rebuild (cmake -DLEVYSIM_MPI=ON), or run without mpirun");
  const std::string out_dir =
      a.out.empty() ? fmt::format("sweeps/{}", load_world(a.world, a.sets).name) : a.out;
  const bool tty = ::isatty(STDERR_FILENO) == 1;
  const auto t0 = std::chrono::steady_clock::now();
  auto last = t0;
  std::int64_t first_done = -1;
  o.progress = [&](std::int64_t done, std::int64_t total) {
    const auto now = std::chrono::steady_clock::now();
    if (first_done < 0) {  // the first call, before any trial runs: the folder is ready
      first_done = done;
      // sweep.log: what every invocation into this folder said (--resume appends).
      open_log_file((fs::path(out_dir) / "sweep.log").string(), a.resume);
      log_debug("levysim {}: {}", version_string(), command_line());
      log_info(
          "sweep: {} trials to run ({} already done) into {}/ (Ctrl-C stops it; --resume "
          "continues)",
          total - done, done, out_dir);
      return;
    }
    const double el = std::chrono::duration<double>(now - t0).count();
    const double rate = el > 0 ? static_cast<double>(done - first_done) / el : 0;
    const double eta = rate > 0 ? static_cast<double>(total - done) / rate : 0;
    if (tty && !a.quiet && log_console_level() <= LogLevel::Info) {
      // A terminal gets a bar redrawn in place (not a log line).
      const int w = 30, fill = static_cast<int>(w * done / std::max<std::int64_t>(1, total));
      fmt::print(stderr, "\r[{}{}] {}/{} trials, {:.1f}/s, ETA {:.0f} s   ", std::string(fill, '#'),
                 std::string(w - fill, '.'), done, total, rate, eta);
      if (done == total) fmt::print(stderr, "\n");
    } else if (std::chrono::duration<double>(now - last).count() >= 5 || done == total) {
      // Otherwise a line every 5 s.
      log_info("sweep: {}/{} trials, {:.1f}/s, ETA {:.0f} s", done, total, rate, eta);
      last = now;
    }
  };
  SweepSummary s;
  try {
    s = mpi && mpi_built() ? run_sweep_mpi(o) : run_sweep(o);
  } catch (const SweepAborted& e) {
    return e.exit_code;  // rank 0 says why
  }
  if (s.rank != 0) return s.interrupted ? 130 : 0;  // rank 0 reports and writes
  if (s.interrupted) {
    if (tty) fmt::print(stderr, "\n");  // past the progress bar
    log_warn("sweep: interrupted; {} finished trials are kept; run again with --resume to continue",
             s.skipped + s.ran);
    return 130;
  }
  const std::string done = fmt::format(
      "sweep: {} trials ({} run now, {} already done, {} failed) in {:.1f} s on {} "
      "thread{}{}; threads busy {:.1f}% of the run",
      s.total, s.ran, s.skipped, s.failed, s.wall_time, s.workers, s.workers == 1 ? "" : "s",
      s.ranks > 1 ? fmt::format(" over {} MPI ranks", s.ranks) : "", 100 * s.busy());
  if (!a.quiet) fmt::print("{}\n", done);  // the result, on stdout
  log_debug("{}", done);
  if (s.failed > 0)
    log_warn("sweep: {} trials failed (status error, crashed or lost_control: see trials.csv)",
             s.failed);
  // Charts of efficiency over the numeric axes, through the renderer.
  auto numeric = [](const GridAxis& g) {
    for (const auto& v : g.values) {
      std::size_t used = 0;
      try {
        std::stod(v, &used);
      } catch (const std::exception&) {
        return false;
      }
      if (used != v.size()) return false;
    }
    return true;
  };
  const bool line_chart = !o.axes.empty() && numeric(o.axes[0]);
  if (!a.no_charts && (line_chart || a.curves > 0)) {
    try {
      auto slurp = [&](const char* name) {
        std::ifstream in(fs::path(out_dir) / name);
        std::stringstream ss;
        ss << in.rdbuf();
        return ss.str();
      };
      SweepChartRequest q;
      q.summary_csv = slurp("summary.csv");
      q.line_chart = line_chart;
      if (a.curves > 0) q.curves_csv = slurp("curves.csv");
      q.out_dir = out_dir;
      q.x_axis = o.axes.empty() ? "" : o.axes[0].key;
      q.series_axis = o.axes.size() == 2 ? o.axes[1].key : "";
      q.heatmap = o.axes.size() == 2 && numeric(o.axes[1]);
      std::tie(q.formats, q.figure) = chart;
      render_plugin().sweep_charts(q);
      if (!a.quiet) fmt::print("  charts in {}/\n", out_dir);
    } catch (const std::exception& e) {
      log_warn("levysim: charts skipped: {}", e.what());  // the sweep itself is complete
    }
  }
  if (a.baseline.empty()) return 0;
  // The regression gate: exit 1 when any gated metric got significantly worse.
  const std::string& out = out_dir;
  const auto checks = compare_with_baseline((fs::path(out) / "summary.csv").string(), a.baseline,
                                            a.tolerance, a.junit);
  int bad = 0;
  for (const auto& g : checks)
    if (g.regressed) {
      ++bad;
      log_error("REGRESSION {} {}: {} -> {} (95% CI {} and {})", g.point, g.metric, g.baseline_mean,
                g.new_mean, g.baseline_ci, g.new_ci);
    }
  fmt::print("gate: {} checks, {} regressions against {}\n", checks.size(), bad, a.baseline);
  return bad ? 1 : 0;
}

class SweepCommand final : public Command {
 public:
  explicit SweepCommand(CLI::App& app)
      : Command(app.add_subcommand(
            "sweep",
            "Run many trials over a grid of world keys into a SQLite database.\nUnder mpirun or "
            "srun the sweep spans every rank: rank 0 hands out trials and writes;\nthe outputs "
            "equal those of a single-process sweep.")) {
    auto* sweep_cmd = app_;
    auto& sweep = a_;
    sweep_cmd->add_option("world", sweep.world, "World file")->required();
    sweep_cmd->add_option(
        "--grid", sweep.grid,
        "An axis: key=a:b:step (inclusive) or key=v1,v2,...; the grid is the product (repeatable)");
    sweep_cmd->add_option("--set", sweep.sets, "Fixed override for every trial (repeatable)");
    sweep_cmd->add_option("--trials", sweep.trials, "Trials per grid point")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    sweep_cmd
        ->add_option("--threads", sweep.threads,
                     "Trial threads (default: all cores; under MPI, the host's cores shared among "
                     "its ranks)")
        ->check(CLI::NonNegativeNumber);
    sweep_cmd->add_option("--out", sweep.out, "Output folder (default: sweeps/<name>)");
    sweep_cmd->add_flag("--resume", sweep.resume,
                        "Continue a sweep: skip the trials already in sweep.db");
    sweep_cmd->add_flag("--force", sweep.force, "Start over in a folder that holds a sweep");
    sweep_cmd->add_flag("--quiet,-q", sweep.quiet,
                        "No progress or summary: only warnings and errors");
    sweep_cmd->add_option(
        "--baseline", sweep.baseline,
        "A previous summary.csv: exit 1 if efficiency, rewards or time got significantly worse");
    sweep_cmd
        ->add_option("--tolerance", sweep.tolerance,
                     "Relative slack beyond the confidence intervals (0.05 = 5%)")
        ->check(CLI::NonNegativeNumber);
    sweep_cmd->add_option("--junit", sweep.junit,
                          "Write the gate's checks as JUnit XML to this file");
    sweep_cmd->add_flag("--no-charts", sweep.no_charts,
                        "Do not draw efficiency.png (and the heatmap for two axes)");
    add_figure_options(sweep_cmd, sweep.figure);
    sweep_cmd
        ->add_option("--curves", sweep.curves,
                     "Keep each trial's rewards collected at N evenly spaced times (2 to 1000), "
                     "for curves.csv and the ensemble figures")
        ->check(CLI::Range(2, 1000));
    sweep_cmd
        ->add_option("--curves-until", sweep.curves_until,
                     "The curves' last time, s (default: the grid's largest stop.max_time)")
        ->check(CLI::PositiveNumber);
    sweep_cmd->add_option(
        "--shard", sweep.shard,
        "Run only shard i of n (i/n, from 0), for job arrays; then levysim merge");
  }
  int run() override { return cmd_sweep(a_); }

 private:
  SweepArgs a_;
};

class StudyCommand final : public Command {
 public:
  explicit StudyCommand(CLI::App& app)
      : Command(app.add_subcommand("study", "Run a packaged study")) {
    mu_opt_ = app_->add_subcommand("mu-opt",
                                   "mu_opt against lambda/r_d in the non-destructive Viswanathan "
                                   "setup, fitted, beside theory");
    mu_opt_->add_option("--lambdas", lambdas_, "lambda/r_d values")
        ->delimiter(',')
        ->capture_default_str();
    mu_opt_->add_option("--grid", mu_, "The mu axis")->capture_default_str();
    mu_opt_->add_option("--trials", trials_, "Trials per mu")
        ->check(CLI::PositiveNumber)
        ->capture_default_str();
    mu_opt_->add_option(
        "--threads", threads_,
        "Trial threads (default: all cores; under MPI, the host's cores shared among its ranks)");
    mu_opt_->add_option("--path", path_, "Path per trial, in units of lambda")
        ->capture_default_str();
    mu_opt_->add_option("--out", out_, "Output folder (sweeps resume if already there)")
        ->capture_default_str();
    app_->require_subcommand(1);
  }
  int run() override {
    study_mu_opt(default_world_named("viswanathan_nondestructive"), lambdas_, parse_grid_axis(mu_),
                 trials_, threads_, path_, out_, false);
    fmt::print("  wrote {}/study.csv\n", out_);
    // Its figure; a drawing failure is a warning, never a lost study.
    try {
      for (const auto& p : render_plugin().study_chart(out_, out_, {"png"}, FigureOptions{}))
        fmt::print("  wrote {}\n", p);
    } catch (const std::exception& e) {
      log_warn("levysim: the study's figure was skipped: {}", e.what());
    }
    return 0;
  }

 private:
  CLI::App* mu_opt_;
  std::vector<double> lambdas_{100, 1000};
  std::string mu_ = "search.mu=1.1:3.0:0.1", out_ = "studies/mu-opt";
  int trials_ = 10, threads_ = 0;
  double path_ = 20000;
};

class MergeCommand final : public Command {
 public:
  explicit MergeCommand(CLI::App& app)
      : Command(
            app.add_subcommand("merge", "Merge the shard folders of one sweep into one folder")) {
    app_->add_option("out", out_, "Output folder")->required();
    app_->add_option("shards", dirs_, "Shard folders")->required();
    app_->add_flag("--partial", partial_,
                   "Merge even when trials are missing (the count is printed); without it an "
                   "incomplete set of shards is refused");
  }
  int run() override {
    const SweepSummary s = merge_sweeps(dirs_, out_, partial_);
    fmt::print("merge: {} trials from {} shards into {}/{}\n", s.total, dirs_.size(), out_,
               s.missing > 0
                   ? fmt::format("; {} trials of the sweep are missing (--partial)", s.missing)
                   : std::string());
    return 0;
  }

 private:
  std::string out_;
  std::vector<std::string> dirs_;
  bool partial_ = false;
};

}  // namespace

std::unique_ptr<Command> add_sweep(CLI::App& app) {
  return std::make_unique<SweepCommand>(app);
}
std::unique_ptr<Command> add_study(CLI::App& app) {
  return std::make_unique<StudyCommand>(app);
}
std::unique_ptr<Command> add_merge(CLI::App& app) {
  return std::make_unique<MergeCommand>(app);
}

}  // namespace levysim::cli

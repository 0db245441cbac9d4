// levysim: the command line. Argument parsing and dispatch only; the work is in the
// library. Exit codes: 0 success, 1 a run failed (I/O), 2 bad input.
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <fmt/ranges.h>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>

#include "levysim/bench.hpp"
#include "levysim/durable.hpp"
#include "levysim/levy.hpp"
#include "levysim/output.hpp"
#include "levysim/render.hpp"
#include "levysim/run_io.hpp"
#include "levysim/sweep.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstring>
#include <optional>

#include <atomic>
#include <chrono>
#include <csignal>
#include "levysim/trial.hpp"
#include "levysim/version.hpp"
#include "levysim/world_io.hpp"

namespace fs = std::filesystem;
using namespace levysim;

namespace {

constexpr int kBadInput = 2;

// A shipped world, found from the working folder or the source tree it was built from.
std::string default_world_named(const std::string& name) {
  const std::string rel = "worlds/" + name + ".yaml";
  if (fs::exists(rel)) return rel;
  return std::string(LEVYSIM_SOURCE_DIR) + "/" + rel;
}
std::string default_world() {
  return default_world_named("paper_two_clusters");
}

struct RenderArgs {
  std::string out;
  std::string size = "1600x1200";
  std::string theme = "light";
  std::string color_by = "mode";
  std::vector<double> camera;
  bool view3d = false;
  std::string antialias = "msaa";
};

RenderOptions render_options(const RenderArgs& a) {
  RenderOptions o;
  int w = 0, h = 0;
  char x = 0;
  std::istringstream in(a.size);
  if (!(in >> w >> x >> h) || x != 'x' || !in.eof())
    throw CLI::ValidationError("--size", "expected WIDTHxHEIGHT, e.g. 1600x1200");
  o.width = w, o.height = h;
  o.theme = a.theme == "dark" ? Theme::Dark : Theme::Light;
  o.color_by = a.color_by == "time" ? ColorBy::Time : ColorBy::Mode;
  if (!a.camera.empty()) {
    if (a.camera.size() < 2 || a.camera.size() > 3)
      throw CLI::ValidationError("--camera", "expected AZIMUTH,ELEVATION[,DISTANCE]");
    o.camera.azimuth_deg = a.camera[0];
    o.camera.elevation_deg = a.camera[1];
    if (a.camera.size() == 3) o.camera.distance = a.camera[2];
  }
  o.view3d_for_2d = a.view3d;
  o.antialias = a.antialias == "msaa";
  return o;
}

void render_to(const RunData& run, const RenderArgs& a, bool quiet) {
  const std::string out =
      a.out.empty() ? fmt::format("renders/{}/seed-{}", run.world.name, run.seed) : a.out;
  Renderer renderer(render_options(a));
  for (const auto& p : renderer.render_all(run, out))
    if (!quiet) fmt::print("  rendered {}\n", p);
}

void add_render_options(CLI::App* cmd, RenderArgs& a, const std::string& out_help) {
  cmd->add_option("--size", a.size, "Image size WIDTHxHEIGHT in pixels")->capture_default_str();
  cmd->add_option("--theme", a.theme, "light or dark")
      ->check(CLI::IsMember({"light", "dark"}))
      ->capture_default_str();
  cmd->add_option("--color-by", a.color_by, "Colour the path by mode (A/B) or time")
      ->check(CLI::IsMember({"mode", "time"}))
      ->capture_default_str();
  cmd->add_option("--camera", a.camera,
                  "3D view camera: AZIMUTH,ELEVATION[,DISTANCE] in degrees and m")
      ->delimiter(',');
  cmd->add_flag("--view3d", a.view3d, "Also draw the 3D perspective view for 2D worlds");
  cmd->add_option("--antialias", a.antialias, "msaa: 4x multisampling; none: aliased, faster")
      ->check(CLI::IsMember({"msaa", "none"}))
      ->capture_default_str();
  cmd->add_option(out_help == "render" ? "--out" : "--render-out", a.out,
                  "Folder for the PNGs (default: renders/<name>/seed-<N>)");
}

// Ctrl-C and SIGTERM: the first asks the run or sweep to stop and keep what it has;
// a second one ends the process at once.
std::atomic<bool> g_interrupted{false};
extern "C" void on_signal(int sig) {
  if (g_interrupted.exchange(true)) {
    // The second one ends the process now, but leaves no half-written temporary file.
    remove_temporaries_now();
    std::signal(sig, SIG_DFL);
    std::raise(sig);
  }
}
void catch_interrupts() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

// A seed as the user wrote it: every whole number from 0 to 2^64 - 1, nothing clamped.
std::uint64_t parse_seed(const std::string& s) {
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size())
    throw std::invalid_argument(
        fmt::format("--seed {}: must be a whole number from 0 to 18446744073709551615",
                    s.size() > 40 ? s.substr(0, 40) + "..." : s));
  return v;
}

// Holds an exclusive lock on a run folder for the life of the run: a second run into the
// same folder at the same time is refused instead of mixing two runs' files.
class FolderLock {
 public:
  explicit FolderLock(const std::string& dir) {
    fd_ = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd_ < 0)
      throw std::runtime_error(
          fmt::format("{}: cannot open the output folder: {}", dir, std::strerror(errno)));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw std::invalid_argument(fmt::format(
          "{}: another levysim run is writing into this folder right now; wait for it or "
          "choose another --out",
          dir));
    }
  }
  ~FolderLock() { ::close(fd_); }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_ = -1;
};

struct RunArgs {
  std::string world;
  std::string seed;
  std::vector<std::string> sets;
  std::string out;
  std::string logs = "full";
  bool quiet = false;
  bool force = false;
  bool render = false;
  RenderArgs render_args;
};

int cmd_run(const RunArgs& a) {
  // Every option is checked before any work.
  const std::optional<std::uint64_t> seed_opt =
      a.seed.empty() ? std::nullopt : std::optional(parse_seed(a.seed));
  const bool full = a.logs == "full";
  if (a.render && !full)
    throw std::invalid_argument("--render needs --logs full (it draws the logs)");
  if (a.render) render_options(a.render_args);  // --size, --camera
  World w = load_world(a.world.empty() ? default_world() : a.world, a.sets);
  const std::uint64_t seed = seed_opt.value_or(w.seed);
  const std::string out = a.out.empty() ? fmt::format("runs/{}/seed-{}", w.name, seed) : a.out;
  if (fs::exists(out) && !fs::is_directory(out))
    throw std::invalid_argument(fmt::format("--out {}: is a file, not a folder", out));
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec)
    throw std::runtime_error(fmt::format("{}: cannot create output folder: {}", out, ec.message()));
  const FolderLock lock(out);
  if (fs::exists(fs::path(out) / "summary.json") && !a.force) {
    fmt::print(stderr, "levysim: {} already holds a run; pass --force to overwrite it\n", out);
    return kBadInput;
  }
  if (a.force) {
    // The old run goes first, summary.json before its logs, so that nothing of it can be
    // read beside the new one (a --logs summary run would leave the old CSVs otherwise).
    for (const char* f :
         {"summary.json", "trajectory.csv", "flights.csv", "events.csv", "rewards.csv"})
      fs::remove(fs::path(out) / f, ec);
  }
  catch_interrupts();
  if (!a.quiet)
    fmt::print(stderr, "run: {}, seed {}, into {}/ (Ctrl-C stops it and keeps the outputs)\n",
               w.name, seed, out);
  // Full logs stream to their files while the trial runs: memory stays bounded.
  std::optional<RunWriter> writer;
  if (full) writer.emplace(out, w);
  const TrialResult r = run_trial(
      w, seed,
      TrialOptions{
          .full_logs = full, .cancel = &g_interrupted, .log_sink = writer ? &*writer : nullptr});
  if (writer)
    writer->finish(w, r);
  else
    write_run(out, w, r, false);
  if (r.status == Status::LogLimit) {
    fmt::print(stderr,
               "run: the full logs reached {} rows at t = {:.1f} s and the run stopped there "
               "(status log_limit, outputs in {}/); use --logs summary for a run this long\n",
               kMaxLogRows, r.time, out);
    return 1;
  }
  if (r.status == Status::Interrupted) {
    fmt::print(stderr, "run: interrupted at t = {:.1f} s; the outputs so far are in {}/\n", r.time,
               out);
    return 130;
  }
  if (!a.quiet) fmt::print("{}  wrote {}/\n", format_summary(w, r), out);
  if (a.render) {
    render_to(load_run(out), a.render_args, a.quiet);  // the logs are on disk, not in memory
  }
  return 0;
}

int cmd_validate(const std::string& path, const std::vector<std::string>& sets) {
  const World w = load_world(path, sets);
  const double measure = w.arena_measure();
  const double density = static_cast<double>(w.total_rewards()) / measure;
  const double lambda = mean_free_path(density, w.search.detection_radius, w.dimensions);
  fmt::print("{}: valid\n", path);
  fmt::print("  name {}, {}D, arena {} {}, boundary {}\n", w.name, w.dimensions, measure,
             w.dimensions == 2 ? "m^2" : "m^3", to_string(w.arena.boundary));
  fmt::print("  rewards: {} in {} clusters, {} Poisson, {} points\n", w.total_rewards(),
             w.rewards.clusters.size(), w.poisson_count(), w.rewards.points.size());
  for (std::size_t k = 0; k < w.rewards.clusters.size(); ++k) {
    const auto& c = w.rewards.clusters[k];
    const double v =
        w.dimensions == 2 ? M_PI * c.radius * c.radius : 4.0 / 3.0 * M_PI * std::pow(c.radius, 3);
    fmt::print("    cluster {}: {} rewards, density {:.4g} per {}\n", k, c.count,
               static_cast<double>(c.count) / v, w.dimensions == 2 ? "m^2" : "m^3");
  }
  fmt::print("  mean density {:.4g}, mean free path lambda {:.4g} m, lambda/r_d {:.4g}\n", density,
             lambda, lambda / w.search.detection_radius);
  if (w.search.policy == Policy::Levy) {
    const PowerLaw law(w.search.mu, w.search.min_flight, w.search.max_flight);
    fmt::print("  levy: mu {}, flights on [{}, {}] m, mean commanded flight {:.4g} m\n",
               w.search.mu, w.search.min_flight, w.search.max_flight, law.mean());
  } else {
    fmt::print("  policy {}\n", to_string(w.search.policy));
  }
  fmt::print("  r_d {} m, collect {} m, r_o {} m, {} foraging, {} m/s, stop {} within {} s\n",
             w.search.detection_radius, w.search.collect_radius, w.search.restart_distance,
             to_string(w.search.foraging), w.search.speed, to_string(w.stop.when), w.stop.max_time);
  return 0;
}

// One line per run folder, from its summary.json.
int cmd_table(const std::vector<std::string>& dirs) {
  fmt::print("{:<26} {:<11} {:>9} {:>9} {:>11} {:>7}  {}\n", "world", "status", "time s", "dist m",
             "rewards", "rew/m", "per cluster: detected/first collected, s (order)");
  int missing = 0;
  for (const auto& d : dirs) {
    std::ifstream in(fs::path(d) / "summary.json");
    if (!in) {
      fmt::print(stderr, "levysim: {}: no summary.json\n", d);
      ++missing;
      continue;
    }
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(in);
    } catch (const std::exception& e) {
      fmt::print(stderr, "levysim: {}/summary.json: {}\n", d, e.what());
      ++missing;
      continue;
    }
    try {
      // Per cluster "detected/first collected", in seconds ("-": not yet).
      auto time_of = [](const nlohmann::json& c, const char* key) {
        return !c.contains(key) || c[key].is_null() ? std::string("-")
                                                    : fmt::format("{:.0f}", c[key].get<double>());
      };
      std::vector<std::string> arrivals;
      for (const auto& c : j["clusters"])
        arrivals.push_back(time_of(c, "first_detection_time") + "/" +
                           time_of(c, "first_collection_time"));
      std::vector<int> order = j["arrival_order"].get<std::vector<int>>();
      fmt::print("{:<26} {:<11} {:>9.0f} {:>9.0f} {:>5}/{:<5} {:>7.4f}  {} ({})\n",
                 j["world"]["name"].get<std::string>(), j["status"].get<std::string>(),
                 j["time"].get<double>(), j["distance"].get<double>(),
                 j["rewards_collected"].get<long>(), j["rewards_total"].get<long>(),
                 j["efficiency"].get<double>(), fmt::join(arrivals, ", "), fmt::join(order, " "));
    } catch (const nlohmann::json::exception& e) {
      // Read back as input: a malformed summary is named, never a crash.
      fmt::print(stderr, "levysim: {}/summary.json: a field is missing or of the wrong type: {}\n",
                 d, e.what());
      ++missing;
    }
  }
  return missing ? kBadInput : 0;
}

struct SweepArgs {
  std::string world;
  std::vector<std::string> grid, sets;
  int trials = 10, threads = 0;
  std::string out;
  bool resume = false, force = false, quiet = false;
  std::string baseline, junit, shard;
  bool no_charts = false;
  double tolerance = 0.0;
};

int cmd_sweep(const SweepArgs& a) {
  SweepOptions o;
  o.world = a.world;
  o.sets = a.sets;
  o.trials = a.trials;
  o.threads = a.threads;
  o.out = a.out;
  o.resume = a.resume;
  o.cancel = &g_interrupted;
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
  if (!a.quiet)
    o.progress = [&](std::int64_t done, std::int64_t total) {
      const auto now = std::chrono::steady_clock::now();
      if (first_done < 0) {  // the first call, before any trial runs
        first_done = done;
        fmt::print(stderr,
                   "sweep: {} trials to run ({} already done) into {}/ (Ctrl-C stops it; "
                   "--resume continues)\n",
                   total - done, done, out_dir);
        return;
      }
      const double el = std::chrono::duration<double>(now - t0).count();
      const double rate = el > 0 ? static_cast<double>(done - first_done) / el : 0;
      const double eta = rate > 0 ? static_cast<double>(total - done) / rate : 0;
      if (tty) {
        const int w = 30, fill = static_cast<int>(w * done / std::max<std::int64_t>(1, total));
        fmt::print(stderr, "\r[{}{}] {}/{} trials, {:.1f}/s, ETA {:.0f} s   ",
                   std::string(fill, '#'), std::string(w - fill, '.'), done, total, rate, eta);
        if (done == total) fmt::print(stderr, "\n");
      } else if (std::chrono::duration<double>(now - last).count() >= 5 || done == total) {
        // Not a terminal: a plain line every 5 s.
        fmt::print(stderr, "sweep: {}/{} trials, {:.1f}/s, ETA {:.0f} s\n", done, total, rate, eta);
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
    fmt::print(
        stderr,
        "\nsweep: interrupted; {} finished trials are kept; run again with --resume to continue\n",
        s.skipped + s.ran);
    return 130;
  }
  if (!a.quiet)
    fmt::print(
        "sweep: {} trials ({} run now, {} already done, {} failed) in {:.1f} s on {} "
        "thread{}{}; threads busy {:.1f}% of the run\n",
        s.total, s.ran, s.skipped, s.failed, s.wall_time, s.workers, s.workers == 1 ? "" : "s",
        s.ranks > 1 ? fmt::format(" over {} MPI ranks", s.ranks) : "", 100 * s.busy());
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
  if (!a.no_charts && !o.axes.empty() && numeric(o.axes[0])) {
    try {
      std::ifstream in(fs::path(out_dir) / "summary.csv");
      std::stringstream ss;
      ss << in.rdbuf();
      RenderOptions ro;
      ro.width = 1200, ro.height = 900;
      Renderer r(ro);
      const bool two = o.axes.size() == 2;
      write_png((fs::path(out_dir) / "efficiency.png").string(),
                r.sweep_chart(ss.str(), "efficiency", o.axes[0].key, two ? o.axes[1].key : ""));
      if (two && numeric(o.axes[1]))
        write_png((fs::path(out_dir) / "efficiency_heatmap.png").string(),
                  r.sweep_heatmap(ss.str(), "efficiency", o.axes[0].key, o.axes[1].key));
      if (!a.quiet) fmt::print("  charts in {}/\n", out_dir);
    } catch (const std::exception& e) {
      fmt::print(stderr, "levysim: charts skipped: {}\n",
                 e.what());  // the sweep itself is complete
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
      fmt::print(stderr, "REGRESSION {} {}: {} -> {} (95% CI {} and {})\n", g.point, g.metric,
                 g.baseline_mean, g.new_mean, g.baseline_ci, g.new_ci);
    }
  fmt::print("gate: {} checks, {} regressions against {}\n", checks.size(), bad, a.baseline);
  return bad ? 1 : 0;
}

int cmd_quadrotor_bench(int repeats) {
  fmt::print("levysim bench --quadrotor: 1000 s of flight at 1 kHz, best of {}, one thread\n",
             repeats);
  const QuadrotorBenchResult r = run_quadrotor_bench(300, std::max(repeats, 1));
  fmt::print("  (a) bare Bullet world, one free rigid body: {:.3f} us/step\n", r.bare_step_us);
  fmt::print("  (b) full quadrotor trial step:              {:.3f} us/step\n", r.full_step_us);
  fmt::print("  ratio (b)/(a):                              {:.2f}\n",
             r.full_step_us / r.bare_step_us);
  fmt::print("  real-time factor of (b) at 1 kHz:           {:.0f}\n", r.real_time_factor);
  return 0;
}

int cmd_render_bench(int repeats, bool antialias) {
  const std::string png = (fs::temp_directory_path() / "levysim_render_bench.png").string();
  fmt::print(
      "levysim bench --render: 1600x1200 top view, 1,000,000 trajectory points, 5000 rewards\n");
  const RenderBenchResult r = run_render_bench(1000000, 5000, repeats, png, antialias);
  fmt::print("  backend: {}\n", r.backend);
  fmt::print("  context creation (once): {:.3f} s\n", r.context_s);
  fmt::print("  render (best of {}):      {:.3f} s\n", repeats, r.render_s);
  fmt::print("  PNG encode + write:      {:.3f} s\n", r.png_s);
  fmt::print("  render + write:          {:.3f} s  ({})\n", r.render_s + r.png_s, png);
  return 0;
}

// Peak resident memory (MB) of a full-log quadrotor run of `hours` of flight, measured in a
// child process (fork, wait4), with the logs streamed (the CLI's way) or kept in memory.
double run_peak_rss_mb(double hours, bool streamed) {
  const World w = load_world(default_world_named("quadrotor_two_clusters"),
                             {"search.foraging=non_destructive", "stop.when=max_time",
                              fmt::format("stop.max_time={}", hours * 3600)});
  const fs::path dir = fs::temp_directory_path() /
                       fmt::format("levysim_bench_memory.{}.{}", ::getpid(), streamed ? 1 : 0);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("bench --memory: fork failed");
  if (pid == 0) {
    int code = 0;
    try {
      std::optional<RunWriter> writer;
      if (streamed) writer.emplace(dir.string(), w);
      const TrialResult r =
          run_trial(w, 1, TrialOptions{.full_logs = true, .log_sink = writer ? &*writer : nullptr});
      if (writer)
        writer->finish(w, r);
      else
        write_run(dir.string(), w, r, true);
    } catch (const std::exception& e) {
      fmt::print(stderr, "bench --memory: {}\n", e.what());
      code = 1;
    }
    std::_Exit(code);
  }
  int status = 0;
  struct rusage ru {};
  ::wait4(pid, &status, 0, &ru);
  std::error_code ec;
  fs::remove_all(dir, ec);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error("bench --memory: the measured run failed");
  return static_cast<double>(ru.ru_maxrss) / 1024.0;  // KiB on Linux
}

int cmd_memory_bench() {
  fmt::print(
      "levysim bench --memory: peak RSS of quadrotor runs with full logs (50 Hz rows,\n"
      "quadrotor_two_clusters, non-destructive so it flies the whole time), one child each\n");
  const double h1 = run_peak_rss_mb(1, true);
  fmt::print("  1 h of flight, logs streamed:      {:.1f} MB\n", h1);
  const double h10 = run_peak_rss_mb(10, true);
  fmt::print("  10 h of flight, logs streamed:     {:.1f} MB\n", h10);
  const double m1 = run_peak_rss_mb(1, false);
  fmt::print("  1 h of flight, logs kept in memory: {:.1f} MB (the baseline: no sink)\n", m1);
  return 0;
}

int cmd_bench(const BenchOptions& o) {
  fmt::print(
      "levysim bench: Lévy search (mu 2, r_d 1, l_max 1000) in a periodic Poisson field,\n"
      "{} flights, best of {}, one thread\n",
      o.flights, o.repeats);
  const BenchResult r = run_bench(o);
  fmt::print("  baseline (draw length + direction only): {:.3g} flights/s\n",
             r.baseline_flights_per_s);
  fmt::print("  full search:                            {:.3g} flights/s, {:.3g} m/s searched\n",
             r.flights_per_s, r.metres_per_s);
  fmt::print("  ratio full / baseline time per flight:  {:.2f}\n",
             r.baseline_flights_per_s / r.flights_per_s);
  fmt::print("  {} rewards, {:.4f} detections per flight\n", r.rewards, r.detections_per_flight);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "levysim: memoryless Lévy-walk search for sparse clustered rewards.\n"
      "Worlds are YAML files (see worlds/); outputs go to runs/<name>/seed-<N>/."};
  app.set_version_flag("--version", "levysim " + version_string());
  app.require_subcommand(1);

  RunArgs run;
  auto* run_cmd = app.add_subcommand("run", "Run one trial of a world and write its outputs");
  run_cmd->add_option("world", run.world, "World file (default: worlds/paper_two_clusters.yaml)");
  run_cmd->add_option("--seed", run.seed,
                      "Trial seed, 0 to 18446744073709551615 (default: the world's seed)");
  run_cmd->add_option("--set", run.sets,
                      "Override a world key, e.g. --set search.mu=1.5 (repeatable)");
  run_cmd->add_option("--out", run.out, "Output folder (default: runs/<name>/seed-<N>)");
  run_cmd
      ->add_option("--logs", run.logs,
                   "full: summary.json and CSV logs; summary: summary.json only")
      ->check(CLI::IsMember({"full", "summary"}));
  run_cmd->add_flag("--quiet,-q", run.quiet, "Print nothing on success");
  run_cmd->add_flag("--force", run.force, "Overwrite an existing run in the output folder");

  run_cmd->add_flag("--render", run.render,
                    "Render the run to PNG at the end (see levysim render)");
  add_render_options(run_cmd, run.render_args, "run");

  std::string render_dir;
  RenderArgs render_args;
  auto* render_cmd = app.add_subcommand(
      "render", "Render a finished run folder off-screen: top.png, view3d.png (3D), charts.png");
  render_cmd->add_option("run", render_dir, "Run folder (written with --logs full)")->required();
  add_render_options(render_cmd, render_args, "render");

  std::string validate_path;
  std::vector<std::string> validate_sets;
  auto* val_cmd = app.add_subcommand("validate", "Check a world and print its derived quantities");
  val_cmd->add_option("world", validate_path, "World file")->required();
  val_cmd->add_option("--set", validate_sets, "Override a world key (repeatable)");

  BenchOptions bench;
  auto* bench_cmd =
      app.add_subcommand("bench", "Measure search speed against an in-process baseline");
  bench_cmd->add_option("--flights", bench.flights, "Flights per timed run")
      ->check(CLI::PositiveNumber);
  bench_cmd->add_option("--repeats", bench.repeats, "Timed runs; the best counts")
      ->check(CLI::PositiveNumber);

  SweepArgs sweep;
  auto* sweep_cmd = app.add_subcommand(
      "sweep",
      "Run many trials over a grid of world keys into a SQLite database.\nUnder mpirun or srun "
      "the sweep spans every rank: rank 0 hands out trials and writes;\nthe outputs equal those "
      "of a single-process sweep.");
  sweep_cmd->add_option("world", sweep.world, "World file")->required();
  sweep_cmd->add_option(
      "--grid", sweep.grid,
      "An axis: key=a:b:step (inclusive) or key=v1,v2,...; the grid is the product (repeatable)");
  sweep_cmd->add_option("--set", sweep.sets, "Fixed override for every trial (repeatable)");
  sweep_cmd->add_option("--trials", sweep.trials, "Trials per grid point")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  sweep_cmd
      ->add_option(
          "--threads", sweep.threads,
          "Trial threads (default: all cores; under MPI, the host's cores shared among its ranks)")
      ->check(CLI::NonNegativeNumber);
  sweep_cmd->add_option("--out", sweep.out, "Output folder (default: sweeps/<name>)");
  sweep_cmd->add_flag("--resume", sweep.resume,
                      "Continue a sweep: skip the trials already in sweep.db");
  sweep_cmd->add_flag("--force", sweep.force, "Start over in a folder that holds a sweep");
  sweep_cmd->add_flag("--quiet,-q", sweep.quiet, "No progress or summary");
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
  sweep_cmd->add_option("--shard", sweep.shard,
                        "Run only shard i of n (i/n, from 0), for job arrays; then levysim merge");

  auto* study_cmd = app.add_subcommand("study", "Run a packaged study");
  auto* mu_opt_cmd = study_cmd->add_subcommand(
      "mu-opt",
      "mu_opt against lambda/r_d in the non-destructive Viswanathan setup, fitted, beside theory");
  std::vector<double> study_lambdas{100, 1000};
  std::string study_mu = "search.mu=1.1:3.0:0.1", study_out = "studies/mu-opt";
  int study_trials = 10, study_threads = 0;
  double study_path = 20000;
  mu_opt_cmd->add_option("--lambdas", study_lambdas, "lambda/r_d values")
      ->delimiter(',')
      ->capture_default_str();
  mu_opt_cmd->add_option("--grid", study_mu, "The mu axis")->capture_default_str();
  mu_opt_cmd->add_option("--trials", study_trials, "Trials per mu")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  mu_opt_cmd->add_option(
      "--threads", study_threads,
      "Trial threads (default: all cores; under MPI, the host's cores shared among its ranks)");
  mu_opt_cmd->add_option("--path", study_path, "Path per trial, in units of lambda")
      ->capture_default_str();
  mu_opt_cmd->add_option("--out", study_out, "Output folder (sweeps resume if already there)")
      ->capture_default_str();
  study_cmd->require_subcommand(1);

  std::string merge_out;
  std::vector<std::string> merge_dirs;
  auto* merge_cmd =
      app.add_subcommand("merge", "Merge the shard folders of one sweep into one folder");
  merge_cmd->add_option("out", merge_out, "Output folder")->required();
  merge_cmd->add_option("shards", merge_dirs, "Shard folders")->required();
  bool merge_partial = false;
  merge_cmd->add_flag("--partial", merge_partial,
                      "Merge even when trials are missing (the count is printed); without it an "
                      "incomplete set of shards is refused");

  std::vector<std::string> table_dirs;
  auto* table_cmd = app.add_subcommand("table", "Print one summary line per run folder");
  table_cmd->add_option("runs", table_dirs, "Run folders (each holding summary.json)")->required();

  bool bench_render = false, bench_quad = false, bench_memory = false;
  bench_cmd->add_flag("--memory", bench_memory,
                      "Measure the peak memory of 1 h and 10 h quadrotor runs with full logs");
  bench_cmd->add_flag("--quadrotor", bench_quad,
                      "Time the quadrotor step against a bare Bullet rigid body instead");
  std::string bench_aa = "msaa";
  bench_cmd->add_option("--antialias", bench_aa, "With --render: msaa or none")
      ->check(CLI::IsMember({"msaa", "none"}));
  bench_cmd->add_flag("--render", bench_render,
                      "Time rendering a 1M-point, 5000-reward top view instead");

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kBadInput;
  }
  try {
    if (*run_cmd) return cmd_run(run);
    if (*val_cmd) return cmd_validate(validate_path, validate_sets);
    if (*bench_cmd) {
      if (bench_quad) return cmd_quadrotor_bench(bench.repeats);
      if (bench_memory) return cmd_memory_bench();
      if (bench_render) return cmd_render_bench(bench.repeats, bench_aa == "msaa");
      return cmd_bench(bench);
    }
    if (*table_cmd) return cmd_table(table_dirs);
    if (*sweep_cmd) return cmd_sweep(sweep);
    if (*mu_opt_cmd) {
      const std::string w =
          fs::exists("worlds/viswanathan_nondestructive.yaml")
              ? "worlds/viswanathan_nondestructive.yaml"
              : std::string(LEVYSIM_SOURCE_DIR) + "/worlds/viswanathan_nondestructive.yaml";
      study_mu_opt(w, study_lambdas, parse_grid_axis(study_mu), study_trials, study_threads,
                   study_path, study_out, false);
      fmt::print("  wrote {}/study.csv\n", study_out);
      return 0;
    }
    if (*merge_cmd) {
      const SweepSummary s = merge_sweeps(merge_dirs, merge_out, merge_partial);
      fmt::print(
          "merge: {} trials from {} shards into {}/{}\n", s.total, merge_dirs.size(), merge_out,
          s.missing > 0 ? fmt::format("; {} trials of the sweep are missing (--partial)", s.missing)
                        : std::string());
      return 0;
    }
    if (*render_cmd) {
      render_to(load_run(render_dir), render_args, false);
      return 0;
    }
  } catch (const std::invalid_argument& e) {
    std::cerr << "levysim: " << e.what() << '\n';
    return kBadInput;
  } catch (const CLI::ValidationError& e) {
    std::cerr << "levysim: " << e.what() << '\n';
    return kBadInput;
  } catch (const WorldError& e) {
    std::cerr << e.what() << '\n';
    return kBadInput;
  } catch (const std::exception& e) {
    std::cerr << "levysim: " << e.what() << '\n';
    return 1;
  }
  return 0;
}

// levysim bench: the searcher, the quadrotor, rendering, memory and start-up, each
// against a baseline measured in the same process.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <optional>

#include <fcntl.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include "bench.hpp"
#include "cli.hpp"
#include "levysim/core/trial.hpp"
#include "levysim/io/output.hpp"
#include "levysim/io/run_io.hpp"
#include "levysim/io/world_io.hpp"

namespace fs = std::filesystem;

namespace levysim::cli {

namespace {

int cmd_quadrotor_bench(int repeats) {
#ifndef LEVYSIM_HAVE_PHYSICS
  (void)repeats;
  throw std::invalid_argument(
      "bench --quadrotor: this levysim was built without the physics layer (LEVYSIM_PHYSICS=OFF)");
#else
  constexpr double kSeconds = 300;
  fmt::print("levysim bench --quadrotor: {:.0f} s of flight at 1 kHz, best of {}, one thread\n",
             kSeconds, repeats);
  const QuadrotorBenchResult r = run_quadrotor_bench(kSeconds, std::max(repeats, 1));
  fmt::print("  (a) bare Bullet world, one free rigid body: {:.3f} us/step\n", r.bare_step_us);
  fmt::print("  (b) full quadrotor trial step:              {:.3f} us/step\n", r.full_step_us);
  fmt::print("  ratio (b)/(a):                              {:.2f}\n",
             r.full_step_us / r.bare_step_us);
  fmt::print("  real-time factor of (b) at 1 kHz:           {:.0f}\n", r.real_time_factor);
  fmt::print("  (c) (b) with every fidelity model on:       {:.3f} us/step\n", r.fidelity_step_us);
  fmt::print("  ratio (c)/(a):                              {:.2f}\n",
             r.fidelity_step_us / r.bare_step_us);
  fmt::print("  ratio (c)/(b):                              {:.2f}  (issue 19's budget: 1.5)\n",
             r.fidelity_step_us / r.full_step_us);
  return 0;
#endif
}

int cmd_render_bench(int repeats, bool antialias) {
  const std::string png = (fs::temp_directory_path() / "levysim_render_bench.png").string();
  fmt::print(
      "levysim bench --render: 1600x1200 top view, 1,000,000 trajectory points, 5000 rewards\n");
  RenderPlugin& plugin = render_plugin();
  const RenderBenchResult r =
      plugin.bench(render_bench_run(1000000, 5000), repeats, png, antialias);
  fmt::print("  backend: {}\n", r.backend);
  fmt::print("  context creation (once): {:.3f} s\n", r.context_s);
  fmt::print("  render (best of {}):      {:.3f} s\n", repeats, r.render_s);
  fmt::print("  PNG encode + write:      {:.3f} s\n", r.png_s);
  fmt::print("  render + write:          {:.3f} s  ({})\n", r.render_s + r.png_s, png);
  return 0;
}

int cmd_figure_bench(int repeats) {
  const fs::path dir =
      fs::temp_directory_path() / fmt::format("levysim_figure_bench.{}", ::getpid());
  fs::create_directories(dir);
  constexpr double kSeconds = 20;
  fmt::print(
      "levysim bench --figures: the 1,000,000-point, 5000-reward top view (7 x 5.25 in) as PNG "
      "(300 dpi), SVG and PDF, best of {};\n  then paper_two_clusters (seed 1): its top.png "
      "against a {:.0f} s 1080p animation at 30 fps\n",
      repeats, kSeconds);
  RenderPlugin& plugin = render_plugin();
  const World w = load_world(default_world_named("paper_two_clusters"));
  const RunData paper = run_data(w, run_trial(w, 1, TrialOptions{.full_logs = true}));
  const FigureBenchResult r =
      plugin.figure_bench(render_bench_run(1000000, 5000), paper, repeats, kSeconds, dir.string());
  fmt::print("  (a) PNG:  {:.3f} s  {:>6.1f} MB\n", r.png_s, r.png_bytes / 1e6);
  fmt::print("  (b) SVG:  {:.3f} s  {:>6.1f} MB   (b)/(a) = {:.2f}\n", r.svg_s, r.svg_bytes / 1e6,
             r.svg_s / r.png_s);
  fmt::print("  (c) PDF:  {:.3f} s  {:>6.1f} MB   (c)/(a) = {:.2f}\n", r.pdf_s, r.pdf_bytes / 1e6,
             r.pdf_s / r.png_s);
  fmt::print("  paper_two_clusters: {} trajectory points\n", paper.trajectory.size());
  fmt::print("  (d) its top.png:                  {:.3f} s\n", r.run_png_s);
  fmt::print(
      "  (e) its animation, {} frames ({}): {:.1f} s   (e)/(d) = {:.0f}, {:.1f} ms a frame\n",
      r.frames, r.encoder, r.animation_s, r.animation_s / r.run_png_s,
      1e3 * r.animation_s / static_cast<double>(r.frames));
  std::error_code ec;
  fs::remove_all(dir, ec);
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

// Wall time of one child process running argv (stdout and stderr to /dev/null), in s;
// throws if it does not exit 0.
double time_process(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  const auto t0 = std::chrono::steady_clock::now();
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("bench --startup: fork failed");
  if (pid == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    ::execv(args[0], args.data());
    std::_Exit(127);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw std::runtime_error(fmt::format("bench --startup: `{}` failed", fmt::join(argv, " ")));
  return s;
}

int cmd_startup_bench(int repeats) {
  const std::string self = executable_dir() + "/levysim";
  const std::string world = default_world();
  const fs::path out =
      fs::temp_directory_path() / fmt::format("levysim_bench_startup.{}", ::getpid());
  struct Case {
    std::string name;
    std::vector<std::string> argv;
    std::vector<double> times;
  };
  std::vector<Case> cases{
      {"/bin/true", {"/bin/true"}, {}},
      {"levysim --help", {self, "--help"}, {}},
      {"levysim validate (paper world)", {self, "validate", world}, {}},
      {"levysim run, 200 flights",
       {self, "run", world, "--logs", "summary", "--set", "stop.max_flights=200", "--out",
        out.string(), "--force", "-q"},
       {}},
  };
  const int n = std::max(repeats, 5) * 5;
  fmt::print(
      "levysim bench --startup: wall time of a whole process, median of {} runs each,\n"
      "interleaved; the world is {}\n",
      n, world);
  for (int i = 0; i < n; ++i)
    for (auto& c : cases) c.times.push_back(time_process(c.argv));
  std::error_code ec;
  fs::remove_all(out, ec);
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  const double t_true = median(cases[0].times), t_help = median(cases[1].times);
  for (const auto& c : cases) {
    const double t = median(c.times);
    fmt::print("  {:<32} {:7.2f} ms   x{:<6.1f} /bin/true   x{:.2f} --help\n", c.name, t * 1e3,
               t / t_true, t / t_help);
  }
  // What every start paid when the renderer was linked in: mapping the module now.
  const auto t0 = std::chrono::steady_clock::now();
  try {
    render_plugin();
    fmt::print("  loading the render module (only when drawing): {:.2f} ms in this process\n",
               std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() * 1e3);
  } catch (const std::invalid_argument& e) {
    fmt::print("  the render module: {}\n", e.what());
  }
  return 0;
}

// Flights per second among obstacles (line of sight on) against the same world with its
// obstacles removed, in this process: the shipped town and forest, and a larger town of
// 484 buildings (11 x 11 blocks). As the main benchmark: non-destructive foraging in a
// sparse Poisson field (5e-4 per m^2, lambda = 100 m; the clusters removed), so every run
// flies its whole flight budget; summary logs.
int cmd_obstacle_bench(std::int64_t flights, int repeats) {
  struct Case {
    std::string name;
    World world;
  };
  std::vector<Case> cases;
  const std::vector<std::string> sets = {"search.foraging=non_destructive",
                                         "rewards.clusters=[]",
                                         "rewards.poisson.density=5e-4",
                                         "stop.when=max_time",
                                         "stop.max_time=1e12",
                                         fmt::format("stop.max_flights={}", flights)};
  for (const char* n : {"urban_blocks", "forest"})
    cases.push_back({n, load_world(default_world_named(n), sets)});
  {
    World big = load_world(default_world_named("urban_blocks"), sets);
    big.name = "town_484";
    big.arena.min = Vec3(-264, -264, 0), big.arena.max = Vec3(264, 264, 0);
    big.obstacles.clear();
    for (int bx = 0; bx < 11; ++bx)
      for (int by = 0; by < 11; ++by)
        for (double dx : {-10.5, 10.5})
          for (double dy : {-10.5, 10.5}) {
            Obstacle o;
            o.center = Vec3(-240 + 48 * bx + dx, -240 + 48 * by + dy, 0);
            o.size = Vec3(15, 15, 1);
            o.name = fmt::format("obstacles[{}]", big.obstacles.size());
            big.obstacles.push_back(o);
          }
    if (const auto p = validate(big); !p.empty())
      throw std::runtime_error(fmt::format("bench town_484: {}: {}", p[0].key, p[0].message));
    cases.push_back({"town_484", big});
  }
  fmt::print(
      "levysim bench --obstacles: flights per second with obstacles (line of sight) against\n"
      "the same world without them, {} flights per run, best of {}, NDF\n",
      flights, repeats);
  // The best wall time of `repeats` runs of w's trial, in s; r gets the last result.
  auto best_seconds = [&](const World& w, TrialResult& r) {
    double best = 1e300;
    for (int rep = 0; rep < repeats; ++rep) {
      const auto t0 = std::chrono::steady_clock::now();
      r = run_trial(w, w.seed, TrialOptions{.full_logs = false});
      best = std::min(best,
                      std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
    }
    return best;
  };
  auto time_world = [&](const World& w, TrialResult& r) {
    const double t = best_seconds(w, r);
    return static_cast<double>(r.flights) / t;
  };
  for (auto& c : cases) {
    World open = c.world;
    open.obstacles.clear();
    TrialResult ro, rc;
    const double f_open = time_world(open, ro), f_clut = time_world(c.world, rc);
    fmt::print(
        "  {:<13} {:>4} obstacles: {:>9.0f} flights/s, without: {:>9.0f}; x{:.2f} slower "
        "({:.3g} and {:.3g} visits per flight)\n",
        c.name, c.world.obstacles.size(), f_clut, f_open, f_open / f_clut,
        static_cast<double>(rc.visits) / static_cast<double>(rc.flights),
        static_cast<double>(ro.visits) / static_cast<double>(ro.flights));
  }
  // The quadrotor in the town and over the hills (terrain): 600 s of flight (the same
  // sets, the vehicle flying every leg at 1 kHz), against the same flight without them.
  for (const char* name : {"urban_blocks", "hills"}) {
    World quad = load_world(
        default_world_named(name),
        {"search.foraging=non_destructive", "rewards.clusters=[]", "rewards.poisson.density=5e-4",
         "stop.when=max_time", "stop.max_time=600", "agent.type=quadrotor"});
    World open = quad;
    open.obstacles.clear();
    open.terrain.reset();
    auto rtf = [&](const World& w, TrialResult& r) {
      const double t = best_seconds(w, r);
      return r.time / t;
    };
    TrialResult ro, rc;
    const double q_open = rtf(open, ro), q_clut = rtf(quad, rc);
    fmt::print(
        "  quadrotor in {}, {:.0f} s of flight at 1 kHz: real-time factor {:.0f}, "
        "without obstacles {:.0f}; x{:.2f} slower (status {}, {} flights)\n",
        name, rc.time, q_clut, q_open, q_open / q_clut, to_string(rc.status), rc.flights);
  }
  return 0;
}

// Cost per member-flight of a team of 16 against a single searcher, in this process: the
// main benchmark's sparse Poisson field in NDF (members never interact: the engine's own
// cost) and in DF (collections remove rewards under the others), with the same total
// flights; and the paper's two clusters in DF, each run to completion (members meet in the
// clusters, so approaches are cut and flights flown on).
int cmd_team_bench(std::int64_t flights, int repeats) {
  fmt::print(
      "levysim bench --team: time per member-flight of a team of 16 against one searcher\n"
      "(and per member physics step of 4 quadrotors against one), best of {}, one thread,\n"
      "summary logs\n",
      repeats);
  struct Timed {
    double seconds;
    TrialResult r;
  };
  auto best = [&](const World& w) {
    Timed out{1e300, {}};
    for (int rep = 0; rep < repeats; ++rep) {
      const auto t0 = std::chrono::steady_clock::now();
      TrialResult r = run_trial(w, w.seed, TrialOptions{.full_logs = false});
      const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      if (t < out.seconds) out = {t, std::move(r)};
    }
    return out;
  };
  auto row = [&](const std::string& name, const World& one, const World& team) {
    const Timed a = best(one), b = best(team);
    const double pa = a.seconds / static_cast<double>(a.r.flights),
                 pb = b.seconds / static_cast<double>(b.r.flights);
    fmt::print(
        "  {:<34} 1: {:>8} flights {:>7.3f} s, 16: {:>8} flights {:>7.3f} s; per member-flight "
        "x{:.2f} ({} and {} visits)\n",
        name, a.r.flights, a.seconds, b.r.flights, b.seconds, pb / pa, a.r.visits, b.r.visits);
  };
  for (const char* foraging : {"non_destructive", "destructive"}) {
    // The team stops when its first member reaches its own flight budget: 1/16 each.
    const World one = load_world_text(
        bench_world_yaml(), "bench",
        {fmt::format("stop.max_flights={}", flights), fmt::format("search.foraging={}", foraging)});
    const World team = load_world_text(
        bench_world_yaml(), "bench",
        {fmt::format("stop.max_flights={}", flights / 16),
         fmt::format("search.foraging={}", foraging), "team.size=16", "team.spread=1000"});
    row(fmt::format("sparse Poisson field, {}",
                    foraging == std::string("destructive") ? "DF" : "NDF"),
        one, team);
  }
  const World one = load_world(default_world_named("paper_two_clusters"), {"stop.max_time=1e6"});
  const World team =
      load_world(default_world_named("paper_two_clusters"), {"stop.max_time=1e6", "team.size=16"});
  row("paper_two_clusters, DF, to the end", one, team);
  {
    // A team of quadrotors (one Bullet world, in lockstep) against one vehicle: time per
    // member physics step over 120 s of flight, four vehicles from the corners.
    const std::vector<std::string> q = {"stop.max_time=120"};
    std::vector<std::string> q4 = q;
    q4.push_back("team.size=4");
    q4.push_back("team.starts=[[-100, 100], [100, 100], [-100, -100], [100, -100]]");
    const Timed a = best(load_world(default_world_named("quadrotor_two_clusters"), q));
    const Timed b = best(load_world(default_world_named("quadrotor_two_clusters"), q4));
    const double pa = a.seconds / static_cast<double>(a.r.vehicle.physics_steps),
                 pb = b.seconds / static_cast<double>(b.r.vehicle.physics_steps);
    fmt::print(
        "  {:<34} 1: {:>8} steps {:>7.3f} s, 4: {:>8} steps {:>7.3f} s; per member-step x{:.2f} "
        "({})\n",
        "quadrotor_two_clusters, 120 s", a.r.vehicle.physics_steps, a.seconds,
        b.r.vehicle.physics_steps, b.seconds, pb / pa, to_string(b.r.status));
  }
  return 0;
}

class BenchCommand final : public Command {
 public:
  explicit BenchCommand(CLI::App& app)
      : Command(app.add_subcommand(
            "bench", "Measure speed against a baseline run in the same process (README, Speed)")) {
    app_->add_option("--flights", o_.flights, "Flights per timed run")->check(CLI::PositiveNumber);
    app_->add_option("--repeats", o_.repeats, "Timed runs; the best counts")
        ->check(CLI::PositiveNumber);
    app_->add_flag("--memory", memory_,
                   "Measure the peak memory of 1 h and 10 h quadrotor runs with full logs");
    app_->add_flag("--quadrotor", quad_,
                   "Time the quadrotor step against a bare Bullet rigid body instead");
    app_->add_option("--antialias", aa_, "With --render: msaa or none")
        ->check(CLI::IsMember({"msaa", "none"}));
    app_->add_flag("--render", render_, "Time rendering a 1M-point, 5000-reward top view instead");
    app_->add_flag("--figures", figures_,
                   "Time the 1M-point top view as PNG, SVG and PDF, and a 20 s 1080p animation "
                   "against a PNG");
    app_->add_flag("--obstacles", obstacles_,
                   "Time the searcher among obstacles (line of sight) against the same worlds "
                   "without them (--flights: per run; default 200000 here)");
    app_->add_flag(
        "--team", team_,
        "Time a team of 16 per member-flight against a single searcher, and 4 quadrotors "
        "per member physics step against one "
        "(--flights: the total per run; default 1600000 here)");
    app_->add_flag("--startup", startup_,
                   "Time whole processes: validate and a short run against --help and /bin/true");
  }
  int run() override {
    if (quad_) return cmd_quadrotor_bench(o_.repeats);
    if (memory_) return cmd_memory_bench();
    if (render_) return cmd_render_bench(o_.repeats, aa_ == "msaa");
    if (startup_) return cmd_startup_bench(o_.repeats);
    if (figures_) return cmd_figure_bench(o_.repeats);
    if (obstacles_)
      return cmd_obstacle_bench(app_->count("--flights") ? o_.flights : 200000, o_.repeats);
    if (team_) return cmd_team_bench(app_->count("--flights") ? o_.flights : 1600000, o_.repeats);
    return cmd_bench(o_);
  }

 private:
  BenchOptions o_;
  bool render_ = false, quad_ = false, memory_ = false, startup_ = false, figures_ = false,
       obstacles_ = false, team_ = false;
  std::string aa_ = "msaa";
};

}  // namespace

std::unique_ptr<Command> add_bench(CLI::App& app) {
  return std::make_unique<BenchCommand>(app);
}

}  // namespace levysim::cli

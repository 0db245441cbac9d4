// levysim run, validate and table.
#include <fmt/format.h>
#include <fmt/ranges.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <nlohmann/json.hpp>

#include "cli.hpp"
#include "levysim/core/levy.hpp"
#include "levysim/core/rewards.hpp"
#include "levysim/core/trial.hpp"
#include "levysim/io/log.hpp"
#include "levysim/io/output.hpp"
#include "levysim/io/run_io.hpp"
#include "levysim/io/world_io.hpp"
#include "levysim/version.hpp"

namespace fs = std::filesystem;

namespace levysim::cli {

namespace {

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
  if (a.render) {
    render_options(a.render_args);  // --size, --camera
    render_plugin();                // the render module is there, before the run
  }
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
         {"summary.json", "trajectory.csv", "flights.csv", "events.csv", "rewards.csv", "run.log"})
      fs::remove(fs::path(out) / f, ec);
  }
  catch_interrupts();
  // run.log: every diagnostic of this run, debug included, as it happens.
  open_log_file((fs::path(out) / "run.log").string());
  log_debug("levysim {}: {}", version_string(), command_line());
  log_info("run: {}, seed {}, into {}/ (Ctrl-C stops it and keeps the outputs)", w.name, seed, out);
  log_debug("run: world {}, {} rewards, agent {}, logs {}",
            a.world.empty() ? default_world() : a.world, w.total_rewards(), to_string(w.agent.type),
            a.logs);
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
  log_debug("run: status {}{} at t = {:.6g} s after {} flights, {:.3f} s of wall time",
            to_string(r.status), r.failure.empty() ? "" : " (" + r.failure + ")", r.time, r.flights,
            r.wall_time);
  if (r.status == Status::LogLimit) {
    log_error(
        "run: the full logs reached {} rows at t = {:.1f} s and the run stopped there "
        "(status log_limit, outputs in {}/); use --logs summary for a run this long",
        kMaxLogRows, r.time, out);
    return 1;
  }
  if (r.status == Status::Interrupted) {
    log_warn("run: interrupted at t = {:.1f} s; the outputs so far are in {}/", r.time, out);
    return 130;
  }
  if (r.status == Status::Crashed || r.status == Status::LostControl)
    log_warn("run: the vehicle failed at t = {:.1f} s: {}", r.time, r.failure);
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
  const char* unit = w.dimensions == 2 ? "m^2" : "m^3";
  // Among obstacles: the free shares by Monte Carlo (65536 draws of a fixed stream, with
  // their standard errors), and the densities over the free space.
  const auto obstacles = make_obstacle_query(w);
  constexpr int kDraws = 65536;
  auto share = [&](double f) {
    return fmt::format("{:.4g} +- {:.2g}", f, std::sqrt(f * (1 - f) / kDraws));
  };
  for (std::size_t k = 0; k < w.rewards.clusters.size(); ++k) {
    const auto& c = w.rewards.clusters[k];
    const double v =
        w.dimensions == 2 ? M_PI * c.radius * c.radius : 4.0 / 3.0 * M_PI * std::pow(c.radius, 3);
    fmt::print("    cluster {}: {} rewards, density {:.4g} per {}", k, c.count,
               static_cast<double>(c.count) / v, unit);
    if (obstacles) {
      const double f = cluster_free_fraction(w, c, *obstacles, kDraws);
      fmt::print("; free share of its draws {}", share(f));
      if (c.distribution == ClusterShape::Uniform) {
        // Over the free part of the disc (ball) within the arena.
        const double free_measure = f * v * disc_arena_share(w, c);
        fmt::print(", effective density {:.4g} per {} free",
                   static_cast<double>(c.count) / free_measure, unit);
      }
    }
    fmt::print("\n");
  }
  if (obstacles) {
    const double f = arena_free_fraction(w, *obstacles, kDraws);
    std::size_t boxes = 0;
    for (const auto& o : w.obstacles) boxes += o.kind == Obstacle::Kind::Box;
    fmt::print(
        "  obstacles: {} ({} boxes, {} cylinders{}), line of sight {}; free {} {:.6g} {} "
        "(share {}), mean density over it {:.4g}\n",
        w.obstacles.size(), boxes, w.obstacles.size() - boxes,
        w.terrain ? fmt::format(", terrain {} x {} heights every {} m", w.terrain->nx,
                                w.terrain->ny, w.terrain->cell)
                  : std::string(),
        w.search.line_of_sight ? "on" : "off", w.dimensions == 2 ? "area" : "volume", f * measure,
        unit, share(f), static_cast<double>(w.total_rewards()) / (f * measure));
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

class RunCommand final : public Command {
 public:
  explicit RunCommand(CLI::App& app)
      : Command(app.add_subcommand("run", "Run one trial of a world and write its outputs")) {
    auto* run_cmd = app_;
    auto& run = a_;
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
    run_cmd->add_flag("--quiet,-q", run.quiet,
                      "Print only warnings and errors (a vehicle failure is a warning)");
    run_cmd->add_flag("--force", run.force, "Overwrite an existing run in the output folder");
    run_cmd->add_flag("--render", run.render,
                      "Render the run to PNG at the end (see levysim render)");
    add_render_options(run_cmd, run.render_args, "run");
  }
  int run() override { return cmd_run(a_); }

 private:
  RunArgs a_;
};

class ValidateCommand final : public Command {
 public:
  explicit ValidateCommand(CLI::App& app)
      : Command(app.add_subcommand("validate", "Check a world and print its derived quantities")) {
    app_->add_option("world", path_, "World file")->required();
    app_->add_option("--set", sets_, "Override a world key (repeatable)");
  }
  int run() override { return cmd_validate(path_, sets_); }

 private:
  std::string path_;
  std::vector<std::string> sets_;
};

class TableCommand final : public Command {
 public:
  explicit TableCommand(CLI::App& app)
      : Command(app.add_subcommand("table", "Print one summary line per run folder")) {
    app_->add_option("runs", dirs_, "Run folders (each holding summary.json)")->required();
  }
  int run() override { return cmd_table(dirs_); }

 private:
  std::vector<std::string> dirs_;
};

}  // namespace

std::unique_ptr<Command> add_run(CLI::App& app) {
  return std::make_unique<RunCommand>(app);
}
std::unique_ptr<Command> add_validate(CLI::App& app) {
  return std::make_unique<ValidateCommand>(app);
}
std::unique_ptr<Command> add_table(CLI::App& app) {
  return std::make_unique<TableCommand>(app);
}

}  // namespace levysim::cli

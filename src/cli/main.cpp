// levysim: the command line. Parsing and dispatch only: each subcommand is in its own
// cmd_*.cpp, and the work is in the library. Exit codes: 0 success, 1 a run failed (I/O, a
// failed gate), 2 bad input, 130 interrupted.
#include <fmt/format.h>

#include <iostream>

#include "cli.hpp"
#include "levysim/io/log.hpp"
#include "levysim/io/world_io.hpp"
#include "levysim/version.hpp"
#ifdef LEVYSIM_HAVE_PHYSICS
#include "levysim/physics/agent_quadrotor.hpp"
#include "levysim/physics/obstacles.hpp"
#endif

using namespace levysim;
using namespace levysim::cli;

int main(int argc, char** argv) {
#ifdef LEVYSIM_HAVE_PHYSICS
  register_quadrotor_agent();
  register_obstacle_world();
#endif
  // Vehicle presets and shipped worlds: <prefix>/share/levysim beside the installed binary.
  if (data_dir().empty()) set_data_dir_from_executable(executable_dir());
  CLI::App app{
      "levysim: memoryless Lévy-walk search for sparse clustered rewards.\n"
      "Worlds are YAML files (see worlds/); outputs go to runs/<name>/seed-<N>/."};
  app.set_version_flag("--version", "levysim " + version_string());
  app.require_subcommand(1);
  // Diagnostics (levysim/io/log.hpp): on every subcommand, before or after its name.
  std::string level;
  bool verbose = false;
  app.add_option("--log-level", level,
                 "Diagnostics shown on stderr: debug, info (default), warn, error, off. run.log "
                 "and sweep.log in the output folder take every level")
      ->check(CLI::IsMember({"debug", "info", "warn", "error", "off"}));
  app.add_flag("-v,--verbose", verbose, "Show debug diagnostics (--log-level debug)");
  app.fallthrough();
  // In the order --help lists them.
  std::vector<std::unique_ptr<Command>> commands;
  for (auto add : {add_run, add_render, add_chart, add_validate, add_bench, add_sweep, add_study,
                   add_merge, add_table})
    commands.push_back(add(app));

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
  // -q on a subcommand keeps stderr to warnings unless --log-level says otherwise.
  bool quiet = false;
  for (auto* sub : app.get_subcommands())
    for (auto* q : {"--quiet", "-q"}) try {
        quiet = quiet || sub->get_option(q)->count() > 0;
      } catch (const CLI::OptionNotFound&) {
      }
  set_log_level(!level.empty() ? parse_log_level(level)
                : verbose      ? LogLevel::Debug
                : quiet        ? LogLevel::Warn
                               : LogLevel::Info);
  set_command_line(argc, argv);
  try {
    for (auto& c : commands)
      if (c->chosen()) return c->run();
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
    log_error("levysim: {}", e.what());  // and into run.log or sweep.log if one is open
    return 1;
  }
  return 0;
}

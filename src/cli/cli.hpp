#pragma once
// What the subcommands of the levysim CLI share: each lives in its own cmd_*.cpp and is
// added to the app by its add_* function; main.cpp parses and dispatches.
#include <CLI/CLI.hpp>

#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "levysim/io/run_io.hpp"
#include "levysim/render/plugin.hpp"

namespace levysim::cli {

/// Exit codes: 0 success, 1 a run failed (I/O, a failed gate), 2 bad input, 130 interrupted.
inline constexpr int kBadInput = 2;

/// One subcommand: added to the app at start, run when the user chose it.
class Command {
 public:
  explicit Command(CLI::App* app) : app_(app) {}
  virtual ~Command() = default;
  bool chosen() const { return app_->parsed(); }
  virtual int run() = 0;

 protected:
  CLI::App* app_;
};

std::unique_ptr<Command> add_run(CLI::App& app);
std::unique_ptr<Command> add_render(CLI::App& app);
std::unique_ptr<Command> add_validate(CLI::App& app);
std::unique_ptr<Command> add_bench(CLI::App& app);
std::unique_ptr<Command> add_sweep(CLI::App& app);
std::unique_ptr<Command> add_study(CLI::App& app);
std::unique_ptr<Command> add_merge(CLI::App& app);
std::unique_ptr<Command> add_table(CLI::App& app);
std::unique_ptr<Command> add_chart(CLI::App& app);

/// The folder of the running executable (from /proc/self/exe).
std::string executable_dir();

/// A shipped world by name: worlds/<name>.yaml in the working folder, else in the data
/// folder (data_dir(), world_io.hpp) installed beside the binary.
std::string default_world_named(const std::string& name);
std::string default_world();

/// The rendering module, loaded on first use (plugin.hpp). Throws std::invalid_argument
/// when it is missing or from another build (so a render is refused before any work).
RenderPlugin& render_plugin();

/// Figures for papers: formats, physical size, resolution, title (levysim chart, sweep).
struct FigureArgs {
  std::string formats = "png";
  std::string figsize = "3.5x2.6in";
  double dpi = 300;
  double tick_pt = 8, label_pt = 9;
  bool no_title = false;
  std::string theme = "light";
};
struct RenderArgs {
  std::string out;
  std::string size = "1600x1200";
  std::string theme = "light";
  std::string color_by = "mode";
  std::vector<double> camera;
  bool view3d = false;
  std::string antialias = "msaa";
  /// charts.*: formats, size (default 7x5.25in), resolution, title.
  FigureArgs figure = [] {
    FigureArgs f;
    f.figsize = "7x5.25in";
    return f;
  }();
};
/// Checks and converts the render options (CLI::ValidationError names the option).
RenderOptions render_options(const RenderArgs& a);
/// "WIDTHxHEIGHT" in pixels, for `option` (CLI::ValidationError naming it, with `example`).
std::pair<int, int> parse_pixels(const std::string& option, const std::string& text,
                                 const std::string& example);
void add_render_options(CLI::App* cmd, RenderArgs& a, const std::string& out_help);
void render_to(const RunData& run, const RenderArgs& a, bool quiet);

/// `theme`: also --chart-theme (commands whose pictures have no --theme of their own).
void add_figure_options(CLI::App* cmd, FigureArgs& a, bool theme = true);
/// Checks and converts them (CLI::ValidationError names the option): the formats asked
/// and the FigureOptions.
std::pair<std::vector<std::string>, FigureOptions> figure_options(const FigureArgs& a);

/// Ctrl-C and SIGTERM: the first raises g_interrupted (the run or sweep stops and keeps
/// what it has); a second one ends the process at once.
extern std::atomic<bool> g_interrupted;
void catch_interrupts();

/// The command line as typed (for the logs).
std::string command_line();
void set_command_line(int argc, char** argv);

/// A seed as the user wrote it: every whole number from 0 to 2^64 - 1, nothing clamped.
std::uint64_t parse_seed(const std::string& s);

}  // namespace levysim::cli

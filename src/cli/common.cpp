// What the subcommands share (cli.hpp): default worlds, render options, interrupts, seeds.
#include <fmt/format.h>

#include <charconv>
#include <csignal>
#include <filesystem>
#include <sstream>

#include "cli.hpp"
#include "levysim/io/durable.hpp"
#include "levysim/io/world_io.hpp"

namespace fs = std::filesystem;

namespace levysim::cli {

std::string executable_dir() {
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  return ec ? std::string(".") : exe.parent_path().string();
}

std::string default_world_named(const std::string& name) {
  const std::string rel = "worlds/" + name + ".yaml";
  if (fs::exists(rel) || data_dir().empty()) return rel;
  return data_dir() + "/" + rel;
}
std::string default_world() {
  return default_world_named("paper_two_clusters");
}

std::pair<int, int> parse_pixels(const std::string& option, const std::string& text,
                                 const std::string& example) {
  int w = 0, h = 0;
  char x = 0;
  std::istringstream in(text);
  if (!(in >> w >> x >> h) || x != 'x' || !in.eof())
    throw CLI::ValidationError(option, "expected WIDTHxHEIGHT, e.g. " + example);
  return {w, h};
}

RenderOptions render_options(const RenderArgs& a) {
  RenderOptions o;
  std::tie(o.width, o.height) = parse_pixels("--size", a.size, "1600x1200");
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
  std::tie(o.formats, o.figure) = figure_options(a.figure);
  o.figure.theme = o.theme;
  return o;
}

void render_to(const RunData& run, const RenderArgs& a, bool quiet) {
  const std::string out =
      a.out.empty() ? fmt::format("renders/{}/seed-{}", run.world.name, run.seed) : a.out;
  for (const auto& p : render_plugin().render_run(run, render_options(a), out))
    if (!quiet) fmt::print("  rendered {}\n", p);
}

void add_render_options(CLI::App* cmd, RenderArgs& a, const std::string& out_help) {
  cmd->add_option(
         "--size", a.size,
         "The 3D view's size WIDTHxHEIGHT in pixels (the top view and charts take --figsize)")
      ->capture_default_str();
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
                  "Folder for the pictures (default: renders/<name>/seed-<N>)");
  // The charts are a figure: its format, size and type sizes (top.png and view3d.png
  // stay raster at --size).
  add_figure_options(cmd, a.figure, false);  // --theme governs every picture here
}

void add_figure_options(CLI::App* cmd, FigureArgs& a, bool theme) {
  cmd->add_option("--format", a.formats, "Figure files: any of png, svg, pdf, comma-separated")
      ->capture_default_str();
  cmd->add_option("--figsize", a.figsize,
                  "Figure size with a unit: 3.5x2.6in (one column), 7x4in, 89x66mm, 252x187pt")
      ->capture_default_str();
  cmd->add_option("--dpi", a.dpi, "Resolution of the PNG, dots per inch (72 to 1200)")
      ->capture_default_str();
  cmd->add_option("--tick-pt", a.tick_pt, "Tick and legend text, points")->capture_default_str();
  cmd->add_option("--label-pt", a.label_pt, "Axis labels, points")->capture_default_str();
  cmd->add_flag("--no-title", a.no_title, "No title line (for a figure whose caption says it)");
  if (theme)
    cmd->add_option("--chart-theme", a.theme, "light or dark")
        ->check(CLI::IsMember({"light", "dark"}))
        ->capture_default_str();
}

std::pair<std::vector<std::string>, FigureOptions> figure_options(const FigureArgs& a) {
  std::vector<std::string> formats;
  std::stringstream in(a.formats);
  for (std::string f; std::getline(in, f, ',');) {
    if (f != "png" && f != "svg" && f != "pdf")
      throw CLI::ValidationError("--format", fmt::format("'{}' is not png, svg or pdf", f));
    if (std::find(formats.begin(), formats.end(), f) == formats.end()) formats.push_back(f);
  }
  if (formats.empty()) throw CLI::ValidationError("--format", "name at least one of png, svg, pdf");
  FigureOptions o;
  try {
    const FigureSize s = parse_figsize(a.figsize);
    o.width_pt = s.width_pt, o.height_pt = s.height_pt;
  } catch (const std::invalid_argument& e) {
    throw CLI::ValidationError("--figsize", e.what());
  }
  if (!(a.dpi >= 72 && a.dpi <= 1200))
    throw CLI::ValidationError("--dpi", "must be from 72 to 1200");
  if (!(a.tick_pt >= 4 && a.tick_pt <= 30))
    throw CLI::ValidationError("--tick-pt", "must be from 4 to 30 points");
  if (!(a.label_pt >= 4 && a.label_pt <= 30))
    throw CLI::ValidationError("--label-pt", "must be from 4 to 30 points");
  o.dpi = a.dpi;
  o.tick_pt = a.tick_pt, o.label_pt = a.label_pt, o.title_pt = a.label_pt;
  o.title = !a.no_title;
  o.theme = a.theme == "dark" ? Theme::Dark : Theme::Light;
  // Pixels at most 16384 a side.
  if (o.width_pt / 72 * o.dpi > 16384 || o.height_pt / 72 * o.dpi > 16384)
    throw CLI::ValidationError("--dpi", "the figure would be wider or taller than 16384 pixels");
  return {formats, o};
}

std::atomic<bool> g_interrupted{false};
namespace {
extern "C" void on_signal(int sig) {
  if (g_interrupted.exchange(true)) {
    // The second one ends the process now, but leaves no half-written temporary file.
    remove_temporaries_now();
    std::signal(sig, SIG_DFL);
    std::raise(sig);
  }
}
}  // namespace

void catch_interrupts() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
}

namespace {
std::string g_command_line;
}  // namespace

std::string command_line() {
  return g_command_line;
}

void set_command_line(int argc, char** argv) {
  g_command_line.clear();
  for (int i = 0; i < argc; ++i) g_command_line += (i ? " " : "") + std::string(argv[i]);
}

std::uint64_t parse_seed(const std::string& s) {
  std::uint64_t v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size())
    throw std::invalid_argument(
        fmt::format("--seed {}: must be a whole number from 0 to 18446744073709551615",
                    s.size() > 40 ? s.substr(0, 40) + "..." : s));
  return v;
}

}  // namespace levysim::cli

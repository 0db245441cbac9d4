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
  for (const auto& p : render_plugin().render_run(run, render_options(a), out))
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

#pragma once
/// @file plugin.hpp
/// The rendering layer behind one C entry point, so that a program maps OSMesa, LLVM and
/// FreeType only when it draws. levysim's CLI loads the module `levysim_render.so` with
/// dlopen() the first time it renders (about 0.1 s a process otherwise); a program that
/// always renders links levysim::render and uses Renderer (render.hpp) directly.
///
/// The module and its loader come from one build: the entry point hands over the version
/// it was built as, and the loader refuses a module of another version.

#include <cstdint>
#include <string>
#include <vector>

#include "levysim/io/run_io.hpp"
#include "levysim/render/render.hpp"

namespace levysim {

/// What `levysim bench --render` measures (seconds, best of the repeats).
struct RenderBenchResult {
  double context_s;  ///< one-time: OSMesa context and font
  double render_s;   ///< drawing the top view (GL, resolve, text)
  double png_s;      ///< encoding and writing the PNG atomically
  std::size_t points, rewards;
  std::string backend;
};

/// What `levysim bench --figures` measures (seconds; the figures best of the repeats).
struct FigureBenchResult {
  double png_s, svg_s, pdf_s;  ///< the 1M-point top view: build, draw or write, and save
  std::uintmax_t png_bytes, svg_bytes, pdf_bytes;
  double run_png_s;    ///< the animated run's top.png, as `levysim render` writes it
  double animation_s;  ///< its animation, every frame drawn, encoded and written
  std::int64_t frames;
  std::string encoder;
};

/// A sweep's charts: efficiency (or `metric`) against the first axis, one line per value
/// of the second axis if any, and a heatmap when both axes are numeric.
struct SweepChartRequest {
  std::string summary_csv;  ///< the content of summary.csv
  std::string out_dir;      ///< efficiency.png (and efficiency_heatmap.png) go here
  std::string metric = "efficiency";
  std::string x_axis, series_axis;          ///< series_axis empty: one line
  bool heatmap = false;                     ///< also the heatmap over x_axis and series_axis
  std::vector<std::string> formats{"png"};  ///< any of png, svg, pdf
  FigureOptions figure;                     ///< size, resolution, type sizes, title
  bool line_chart = true;                   ///< false: only the ensemble figures
  /// The content of curves.csv (a sweep run with --curves): also the ensemble figures,
  /// ensemble/p<point>_rewards and ensemble/p<point>_arrivals, and ensemble_rewards over
  /// every point when there are at most six.
  std::string curves_csv;
};

class RenderPlugin {
 public:
  virtual ~RenderPlugin() = default;
  /// Every scene of a run into out_dir (created if needed); returns the paths written.
  virtual std::vector<std::string> render_run(const RunData& run, const RenderOptions& options,
                                              const std::string& out_dir) = 0;
  /// The sweep's charts; returns the paths written.
  virtual std::vector<std::string> sweep_charts(const SweepChartRequest& request) = 0;
  /// The mu_opt study's figure (Renderer::mu_opt_figure) as out_dir/mu_opt.<format>.
  virtual std::vector<std::string> study_chart(const std::string& study_dir,
                                               const std::string& out_dir,
                                               const std::vector<std::string>& formats,
                                               const FigureOptions& figure) = 0;
  /// An animation of the run (Renderer::animate), drawn with `options`' theme, colouring
  /// and camera.
  virtual AnimationResult animate(
      const RunData& run, const RenderOptions& options, const AnimationOptions& animation,
      const std::function<bool(std::int64_t, std::int64_t)>& progress) = 0;
  /// One frame of that animation, at simulated time t, written as a PNG to png_path.
  virtual void animation_frame(const RunData& run, const RenderOptions& options,
                               const AnimationOptions& animation, double t,
                               const std::string& png_path) = 0;
  /// Times the top view of `big` as PNG, SVG and PDF, then `run`'s top.png against its
  /// 1080p animation of `seconds` at 30 fps, the files written into `dir`.
  virtual FigureBenchResult figure_bench(const RunData& big, const RunData& run, int repeats,
                                         double seconds, const std::string& dir) = 0;
  /// Times the top view of `run` `repeats` times, writing it to png_path.
  virtual RenderBenchResult bench(const RunData& run, int repeats, const std::string& png_path,
                                  bool antialias) = 0;
};

/// The module's entry point, `levysim_render_plugin_v1`.
struct RenderPluginEntry {
  const char* version;   ///< version_string() of the build that made the module
  RenderPlugin* plugin;  ///< lives as long as the module stays loaded
};
using RenderPluginEntryFn = RenderPluginEntry (*)();

}  // namespace levysim

extern "C" levysim::RenderPluginEntry levysim_render_plugin_v1();

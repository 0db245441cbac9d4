// The rendering module's entry point (plugin.hpp): the CLI dlopen()s this.
#include "levysim/render/plugin.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <set>

#include "levysim/io/csv.hpp"
#include "levysim/version.hpp"

namespace levysim {
namespace {

double seconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

class Plugin final : public RenderPlugin {
 public:
  std::vector<std::string> render_run(const RunData& run, const RenderOptions& options,
                                      const std::string& out_dir) override {
    Renderer r(options);
    return r.render_all(run, out_dir);
  }

  std::vector<std::string> sweep_charts(const SweepChartRequest& q) override {
    RenderOptions ro;
    ro.theme = q.figure.theme;
    Renderer r(ro);
    namespace fs = std::filesystem;
    const auto stem = (fs::path(q.out_dir) / q.metric).string();
    std::vector<std::string> written;
    if (q.line_chart)
      for (auto& f : write_figure(
               r, r.sweep_chart_figure(q.summary_csv, q.metric, q.x_axis, q.series_axis, q.figure),
               stem, q.formats, q.figure.dpi))
        written.push_back(std::move(f));
    if (!q.curves_csv.empty()) {
      // The ensemble figures: every grid point's, and all points on one when few.
      const CsvTable t = parse_csv(q.curves_csv);
      std::set<long> points;
      for (std::size_t i = 0; i < t.rows.size(); ++i) {
        const double p = t.number(i, "point");
        if (!(p >= 0 && p < 1e9 && p == std::floor(p)))
          throw RenderError(fmt::format("curves.csv:{}: point is not a grid point index", i + 2));
        // A point whose trials all ended in `error` has no curve to draw.
        if (t.number(i, "n") > 0) points.insert(static_cast<long>(p));
      }
      const fs::path dir = fs::path(q.out_dir) / "ensemble";
      std::error_code ec;
      fs::remove_all(dir, ec);  // no figure of an earlier sweep's points stays beside these
      fs::create_directories(dir, ec);
      if (ec)
        throw RenderError(fmt::format("{}: cannot create folder: {}", dir.string(), ec.message()));
      const bool arrivals = t.column("reached_0") >= 0;
      for (long p : points) {
        for (const char* what : {"rewards", "arrivals"}) {
          if (std::string(what) == "arrivals" && !arrivals) continue;
          for (auto& f : write_figure(r, r.ensemble_figure(q.curves_csv, p, what, q.figure),
                                      (dir / fmt::format("p{}_{}", p, what)).string(), q.formats,
                                      q.figure.dpi))
            written.push_back(std::move(f));
        }
      }
      for (const char* e : {"png", "svg", "pdf"})
        fs::remove(fs::path(q.out_dir) / fmt::format("ensemble_rewards.{}", e), ec);
      if (!points.empty() && points.size() <= 6)
        for (auto& f : write_figure(r, r.ensemble_figure(q.curves_csv, -1, "rewards", q.figure),
                                    (fs::path(q.out_dir) / "ensemble_rewards").string(), q.formats,
                                    q.figure.dpi))
          written.push_back(std::move(f));
    }

    if (q.heatmap)
      for (auto& p : write_figure(
               r,
               r.sweep_heatmap_figure(q.summary_csv, q.metric, q.x_axis, q.series_axis, q.figure),
               stem + "_heatmap", q.formats, q.figure.dpi))
        written.push_back(std::move(p));
    return written;
  }

  std::vector<std::string> study_chart(const std::string& study_dir, const std::string& out_dir,
                                       const std::vector<std::string>& formats,
                                       const FigureOptions& fo) override {
    RenderOptions ro;
    ro.theme = fo.theme;
    Renderer r(ro);
    return write_figure(r, r.mu_opt_figure(study_dir, fo),
                        (std::filesystem::path(out_dir) / "mu_opt").string(), formats, fo.dpi);
  }

  AnimationResult animate(
      const RunData& run, const RenderOptions& options, const AnimationOptions& animation,
      const std::function<bool(std::int64_t, std::int64_t)>& progress) override {
    Renderer r(options);
    return r.animate(run, animation, progress);
  }

  void animation_frame(const RunData& run, const RenderOptions& options,
                       const AnimationOptions& animation, double t,
                       const std::string& png_path) override {
    Renderer r(options);
    write_png(png_path, r.animation_frame(run, animation, t));
  }

  FigureBenchResult figure_bench(const RunData& big, const RunData& run, int repeats,
                                 double seconds, const std::string& dir) override {
    FigureBenchResult out{};
    Renderer r{RenderOptions{}};
    const FigureOptions fo = r.run_figure();
    namespace fs = std::filesystem;
    const std::string stem = (fs::path(dir) / "top").string();
    // Each format from the run: the figure built (decimated at the PNG's pixel) and saved.
    auto best = [&](const std::string& format) {
      double t = 1e300;
      for (int rep = 0; rep < std::max(repeats, 1); ++rep) {
        const auto t0 = std::chrono::steady_clock::now();
        write_figure(r, r.top_figure(big, fo), stem, {format}, fo.dpi);
        t = std::min(t, seconds_since(t0));
      }
      return t;
    };
    out.png_s = best("png"), out.svg_s = best("svg"), out.pdf_s = best("pdf");
    out.png_bytes = fs::file_size(stem + ".png");
    out.svg_bytes = fs::file_size(stem + ".svg");
    out.pdf_bytes = fs::file_size(stem + ".pdf");
    out.run_png_s = 1e300;
    for (int rep = 0; rep < std::max(repeats, 1); ++rep) {
      const auto t0 = std::chrono::steady_clock::now();
      write_figure(r, r.top_figure(run, fo), (fs::path(dir) / "run_top").string(), {"png"}, fo.dpi);
      out.run_png_s = std::min(out.run_png_s, seconds_since(t0));
    }
    AnimationOptions ao;
    ao.path = (fs::path(dir) / "run.mp4").string();
    ao.duration = seconds;
    const auto t0 = std::chrono::steady_clock::now();
    const AnimationResult a = r.animate(run, ao);
    out.animation_s = seconds_since(t0);
    out.frames = a.frames;
    out.encoder = a.encoder;
    return out;
  }

  RenderBenchResult bench(const RunData& run, int repeats, const std::string& png_path,
                          bool antialias) override {
    RenderBenchResult out{};
    out.points = run.trajectory.size();
    out.rewards = run.rewards.size();
    const auto t0 = std::chrono::steady_clock::now();
    RenderOptions ro;
    ro.antialias = antialias;
    // 1600 x 1200 px: a 5.33 x 4 inch figure at 300 dpi, the size the bench has always drawn.
    ro.figure.width_pt = 1600 * 72.0 / 300, ro.figure.height_pt = 1200 * 72.0 / 300;
    Renderer renderer{ro};
    out.context_s = seconds_since(t0);
    out.render_s = out.png_s = 1e300;
    for (int rep = 0; rep < std::max(repeats, 1); ++rep) {
      const auto t1 = std::chrono::steady_clock::now();
      const Image img = renderer.top_view(run);
      const double r = seconds_since(t1);
      const auto t2 = std::chrono::steady_clock::now();
      write_png(png_path, img);
      out.png_s = std::min(out.png_s, seconds_since(t2));
      out.render_s = std::min(out.render_s, r);
    }
    out.backend = renderer.context().description();
    return out;
  }
};

}  // namespace
}  // namespace levysim

extern "C" __attribute__((visibility("default"))) levysim::RenderPluginEntry
levysim_render_plugin_v1() {
  static levysim::Plugin plugin;
  static const std::string version = levysim::version_string();
  return {version.c_str(), &plugin};
}

// levysim chart: a finished sweep's charts, redrawn from its summary.csv as figures for
// papers (PNG, SVG, PDF at a physical size), through the render module.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "cli.hpp"
#include "levysim/io/csv.hpp"

namespace levysim::cli {

namespace {

namespace fs = std::filesystem;

class ChartCommand final : public Command {
 public:
  explicit ChartCommand(CLI::App& app)
      : Command(app.add_subcommand(
            "chart",
            "Redraw a sweep's charts from its summary.csv: a metric against a grid axis (one\n"
            "line per value of a second axis), and the heatmap over two numeric axes, as PNG,\n"
            "SVG or PDF at a physical size; for a sweep run with --curves, its ensemble figures\n"
            "(ensemble/p<point>_rewards, _arrivals, and ensemble_rewards); of a `levysim study\n"
            "mu-opt` folder, its mu_opt figure")) {
    app_->add_option("sweep", dir_,
                     "Sweep folder (holds summary.csv), or a study folder (study.csv)")
        ->required();
    app_->add_option("--metric", metric_,
                     "Metric to chart: efficiency, rewards_collected, time, distance, visits, "
                     "flights, energy_wh, rewards_per_wh")
        ->capture_default_str();
    app_->add_option("--x", x_, "Axis along x (default: the sweep's first grid axis)");
    app_->add_option("--series", series_,
                     "Axis drawn as one line per value (default: the sweep's second, if any)");
    app_->add_flag("--no-heatmap", no_heatmap_, "Only the line chart");
    app_->add_option("--out", out_, "Folder for the figures (default: the sweep folder)");
    add_figure_options(app_, fig_);
  }
  int run() override {
    const auto [formats, fo] = figure_options(fig_);  // every option before any work
    if (fs::exists(fs::path(dir_) / "study.csv")) {
      // A mu_opt study folder: its figure.
      const std::string out = out_.empty() ? dir_ : out_;
      std::error_code ec;
      fs::create_directories(out, ec);
      if (ec) throw std::invalid_argument(fmt::format("--out {}: {}", out, ec.message()));
      for (const auto& p : render_plugin().study_chart(dir_, out, formats, fo))
        fmt::print("  wrote {}\n", p);
      return 0;
    }
    const fs::path summary = fs::path(dir_) / "summary.csv";
    std::ifstream in(summary);
    if (!in)
      throw std::invalid_argument(
          fmt::format("{}: no summary.csv (is this a finished sweep folder?)", summary.string()));
    std::stringstream ss;
    ss << in.rdbuf();
    const std::string text = ss.str();
    const CsvTable t = parse_csv(text);
    // The grid axes are the columns between `point` and `n`.
    std::vector<std::string> axes;
    for (std::size_t c = 1; c < t.header.size() && t.header[c] != "n"; ++c)
      axes.push_back(t.header[c]);
    auto need = [&](const std::string& col, const char* what) {
      if (t.column(col) < 0)
        throw std::invalid_argument(fmt::format("{}: {} '{}' is not a column (the axes are {})",
                                                summary.string(), what, col,
                                                fmt::join(axes, ", ")));
    };
    SweepChartRequest q;
    q.summary_csv = text;
    q.metric = metric_;
    q.x_axis = !x_.empty() ? x_ : axes.empty() ? "" : axes[0];
    q.series_axis = !series_.empty() ? series_ : axes.size() >= 2 ? axes[1] : "";
    if (q.series_axis == q.x_axis) q.series_axis.clear();
    if (q.x_axis.empty()) throw std::invalid_argument(summary.string() + ": the sweep has no axis");
    need(q.x_axis, "--x");
    if (!q.series_axis.empty()) need(q.series_axis, "--series");
    if (t.column(metric_ + "_mean") < 0)
      throw std::invalid_argument(fmt::format("{}: no metric '{}' ({}_mean is not a column)",
                                              summary.string(), metric_, metric_));
    auto numeric = [&](const std::string& col) {
      try {
        for (std::size_t r = 0; r < t.rows.size(); ++r)
          if (!std::isfinite(t.number(r, col))) return false;
      } catch (const std::exception&) {
        return false;
      }
      return !t.rows.empty();
    };
    if (!numeric(q.x_axis))
      throw std::invalid_argument(fmt::format("--x {}: not numeric in every row", q.x_axis));
    q.heatmap = !no_heatmap_ && !q.series_axis.empty() && numeric(q.series_axis);
    // A sweep run with --curves: its ensemble figures too.
    if (std::ifstream cin{fs::path(dir_) / "curves.csv"}) {
      std::stringstream cs;
      cs << cin.rdbuf();
      q.curves_csv = cs.str();
    }
    q.out_dir = out_.empty() ? dir_ : out_;
    q.formats = formats;
    q.figure = fo;
    std::error_code ec;
    fs::create_directories(q.out_dir, ec);
    if (ec) throw std::invalid_argument(fmt::format("--out {}: {}", q.out_dir, ec.message()));
    for (const auto& p : render_plugin().sweep_charts(q)) fmt::print("  wrote {}\n", p);
    return 0;
  }

 private:
  std::string dir_, metric_ = "efficiency", x_, series_, out_;
  bool no_heatmap_ = false;
  FigureArgs fig_;
};

}  // namespace

std::unique_ptr<Command> add_chart(CLI::App& app) {
  return std::make_unique<ChartCommand>(app);
}

}  // namespace levysim::cli

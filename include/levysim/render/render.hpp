#pragma once
/// @file render.hpp
/// Off-screen pictures of a finished run: a top view, a 3D perspective view, and the
/// seed paper's charts (rewards collected and distance travelled over time, with
/// first arrivals marked; altitude for 3D worlds). The renderer consumes RunData
/// (run_io.hpp), never the simulator, so any run folder can be rendered later.
///
/// Files (in the output folder): top.png, view3d.png (3D worlds, or 2D on request),
/// charts.png.

#include <memory>
#include <string>
#include <vector>

#include "levysim/io/run_io.hpp"
#include "levysim/render/gl_context.hpp"
#include "levysim/render/image.hpp"

namespace levysim {

enum class Theme { Light, Dark };
enum class ColorBy { Mode, Time };

/// Orbit camera around the arena centre for the perspective view.
struct Camera {
  double azimuth_deg = -55;   ///< around +z, from +x, counter-clockwise
  double elevation_deg = 28;  ///< above the xy plane
  double distance = 0;        ///< m from the arena centre; 0: fit the arena
  double fov_deg = 35;        ///< vertical field of view
};

struct RenderOptions {
  int width = 1600;  ///< px
  int height = 1200;
  Theme theme = Theme::Light;
  ColorBy color_by = ColorBy::Mode;
  Camera camera;
  bool view3d_for_2d = false;  ///< also write view3d.png for 2D worlds
  /// Multisampling (4x MSAA) anti-aliases every line and point; false draws aliased,
  /// about twice as fast for paths of a million vertices (README, Speed).
  bool antialias = true;
  std::string font;  ///< TrueType file; empty: DejaVu Sans
};

/// Where the top view puts the arena: equal metres per pixel on both axes.
struct TopLayout {
  double scale;     ///< px per m
  double px0, py0;  ///< pixel of the arena's (min x, max y) corner
  Vec3 min, max;    ///< arena, m
  double x(double wx) const { return px0 + (wx - min.x()) * scale; }
  double y(double wy) const { return py0 + (max.y() - wy) * scale; }
};
TopLayout top_layout(const World& world, int width, int height);

class Renderer {
 public:
  /// Creates the off-screen context and loads the font. Throws RenderError.
  explicit Renderer(const RenderOptions& options);
  ~Renderer();

  Image top_view(const RunData& run);
  Image perspective_view(const RunData& run);
  Image charts(const RunData& run);

  /// A sweep's metric against one grid axis: means with 95% confidence bars, one line
  /// per value of a second axis if given. `summary` is the content of summary.csv.
  Image sweep_chart(const std::string& summary_csv, const std::string& metric,
                    const std::string& axis, const std::string& series_axis = "");
  /// A metric over two numeric axes as a heatmap (viridis) with a colour bar.
  Image sweep_heatmap(const std::string& summary_csv, const std::string& metric,
                      const std::string& x_axis, const std::string& y_axis);

  /// Renders every scene for the run into out_dir (created if needed), each PNG written
  /// atomically; returns the paths written.
  std::vector<std::string> render_all(const RunData& run, const std::string& out_dir);

  const GlContext& context() const { return *gl_; }

 private:
  RenderOptions opt_;
  std::unique_ptr<GlContext> gl_;
  std::unique_ptr<Font> font_;
};

}  // namespace levysim

#pragma once
/// @file render.hpp
/// Off-screen pictures of a finished run: a top view, a 3D perspective view, and the
/// seed paper's charts (rewards collected and distance travelled over time, with
/// first arrivals marked; altitude for 3D worlds). The renderer consumes RunData
/// (run_io.hpp), never the simulator, so any run folder can be rendered later.
///
/// Files (in the output folder): top.png, view3d.png (3D worlds, or 2D on request),
/// charts.png.

#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "levysim/io/run_io.hpp"
#include "levysim/render/figure.hpp"
#include "levysim/render/gl_context.hpp"
#include "levysim/render/image.hpp"
#include "levysim/render/video.hpp"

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

/// A figure's physical size, resolution and type sizes (README, "Figures for papers").
struct FigureOptions {
  double width_pt = 252, height_pt = 187.2;  ///< 3.5 x 2.6 inches, one journal column
  double dpi = 300;                          ///< raster output only
  double tick_pt = 8, label_pt = 9, title_pt = 9;
  bool title = true;  ///< false: no title line (the caption says it)
  Theme theme = Theme::Light;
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
  /// top.* and charts.* as figures (view3d.png stays raster, at width x height):
  /// 7 x 5.25 inches at 300 dpi by default, in each of `formats` (png, svg, pdf).
  FigureOptions figure = run_figure_default();
  std::vector<std::string> formats{"png"};
  static FigureOptions run_figure_default() {
    FigureOptions f;
    f.width_pt = 504, f.height_pt = 378;
    return f;
  }
};

/// An animation of a run: `levysim render RUN --animate search.mp4` (README, "Animations").
/// Frame i of N shows the search at t_i = t_end i / (N - 1): the path drawn so far (mode
/// colours), the rewards not yet collected, the searcher and its detection circle, a clock,
/// and each cluster flagged when its first reward is collected.
struct AnimationOptions {
  std::string path;                 ///< .mp4 (H.264) or .gif
  double duration = 20;             ///< s of video, when speedup is 0
  double speedup = 0;               ///< simulated s per s of video; 0: fit `duration`
  double fps = 30;                  ///< frames per second
  int width = 1920, height = 1080;  ///< px
  bool view3d = false;              ///< the perspective view (the quadrotor drawn as a body)
  double orbit_deg = 0;             ///< 3D: the camera's azimuth turns this far over the video

  /// The defaults of a format: 30 fps at 1920 x 1080 for MP4, 15 fps at 800 x 450 for GIF.
  static AnimationOptions defaults_for(VideoFormat f) {
    AnimationOptions o;
    if (f == VideoFormat::Gif) o.fps = 15, o.width = 800, o.height = 450;
    return o;
  }
  /// Frames drawn for a run lasting t_end s: round(t_end fps / speedup) + 1 with a
  /// speed-up, else round(duration fps) (t_end unused). Frame i shows t_end i / (N - 1) at
  /// i / fps, so the search runs at t_end fps / (N - 1) simulated s a second.
  double frame_count(double t_end) const {
    return speedup > 0 ? std::round(t_end * fps / speedup) + 1 : std::round(duration * fps);
  }
  static constexpr double kMinFrames = 2, kMaxFrames = 216000;
};

struct AnimationResult {
  std::int64_t frames = 0;
  double duration = 0;       ///< s of video
  double speedup = 0;        ///< simulated s per s of video
  std::string encoder;       ///< VideoWriter::encoder()
  bool interrupted = false;  ///< progress() said stop: nothing was written
};

class Renderer {
 public:
  /// Creates the off-screen context and loads the font. Throws RenderError.
  explicit Renderer(const RenderOptions& options);
  ~Renderer();

  /// The top view as a figure: the arena at equal metres per point, rewards (remaining
  /// under the path, collected over it), the path decimated at one pixel of options.dpi
  /// and clipped to the arena, cluster outlines, start, end and the dashed detection
  /// circle, a scale bar, the wind's arrow and speed for drift runs, and a legend of
  /// exactly what is drawn, drawn the same way.
  Figure top_figure(const RunData& run, const FigureOptions& options);
  Image top_view(const RunData& run);
  Image perspective_view(const RunData& run);
  /// The seed paper's charts as a figure: rewards collected and distance travelled over
  /// time (altitude and tracking error for flown vehicles), stacked on one time axis, each
  /// cluster's first collection dashed and first detection dotted in its colour, with a
  /// legend of the arrivals where it crosses no curve.
  Figure run_charts_figure(const RunData& run, const FigureOptions& options);
  Image charts(const RunData& run);

  /// A sweep's metric against one grid axis: means with 95% confidence bars, one line
  /// per value of a second axis if given (in numeric order, offset sideways so the bars do
  /// not hide each other, colour-blind-safe colours), axes named with units, the legend
  /// where it crosses no data. `summary_csv` is the content of summary.csv.
  Figure sweep_chart_figure(const std::string& summary_csv, const std::string& metric,
                            const std::string& axis, const std::string& series_axis,
                            const FigureOptions& options);
  /// The mu_opt study's figure from its folder (study.csv and L<lambda>/summary.csv):
  /// lambda eta against mu with 95% intervals per lambda/r_d, the fitted peak with its
  /// bootstrap interval, and both predictions 2 - 1/ln(lambda/r_d) (dashed) and
  /// 2 - 1/ln(lambda/r_d)^2 (dotted) marked in each series' colour.
  Figure mu_opt_figure(const std::string& study_dir, const FigureOptions& options);
  /// A metric over two numeric axes as a heatmap (viridis), each cell's mean and 95%
  /// interval written in it, with a labelled colour bar.
  Figure sweep_heatmap_figure(const std::string& summary_csv, const std::string& metric,
                              const std::string& x_axis, const std::string& y_axis,
                              const FigureOptions& options);
  /// A sweep's ensemble (curves.csv, of a sweep run with --curves) at grid point `point`
  /// (its `point` column). `what` "rewards": rewards collected over time, the mean over the
  /// trials with its 95% band; "arrivals": per cluster, the fraction of trials that had
  /// reached it (first collection) by then, with Wilson's 95% band, in the cluster's
  /// colour. point -1 with "rewards": every grid point's mean and band on one figure, one
  /// colour per point (at most six).
  Figure ensemble_figure(const std::string& curves_csv, long point, const std::string& what,
                         const FigureOptions& options);
  /// A figure as pixels at `dpi` (OpenGL for the shapes, FreeType for the text).
  Image rasterize(const Figure& figure, double dpi);
  /// The two sweep figures at the default FigureOptions (with this renderer's theme),
  /// rasterised.
  Image sweep_chart(const std::string& summary_csv, const std::string& metric,
                    const std::string& axis, const std::string& series_axis = "");
  Image sweep_heatmap(const std::string& summary_csv, const std::string& metric,
                      const std::string& x_axis, const std::string& y_axis);
  FigureOptions figure_options() const;
  /// The run figures' options: RenderOptions::figure in this renderer's theme (--theme
  /// governs every picture of a run).
  FigureOptions run_figure() const {
    FigureOptions f = opt_.figure;
    f.theme = opt_.theme;
    return f;
  }
  Font& font() { return *font_; }

  /// Renders every scene for the run into out_dir (created if needed), each PNG written
  /// atomically; returns the paths written.
  std::vector<std::string> render_all(const RunData& run, const std::string& out_dir);

  const GlContext& context() const { return *gl_; }
  /// The boxes (px) of every text the last 3D view drew: none overlaps another (a tick
  /// label that would is left out). For the tests.
  const std::vector<Box>& view3d_text_boxes() const { return view3d_text_boxes_; }

  /// The top view at time t of the run, as an animation frame draws it (the legend and
  /// layout of the whole run, so frames do not jump).
  Figure top_frame(const RunData& run, const FigureOptions& options, double t);
  /// The perspective view at time t, from `camera`, W x H px (t = +inf: the whole run, as
  /// perspective_view draws it); the quadrotor drawn as a body at its logged attitude.
  Image perspective_at(const RunData& run, const Camera& camera, int width, int height, double t);
  /// One frame of the animation `options` describes: the search at simulated time t, at
  /// options' size and view (the 3D camera turned as far as the orbit has reached at t).
  Image animation_frame(const RunData& run, const AnimationOptions& options, double t);
  /// Streams the animation to options.path (atomically: all of it or nothing). Throws
  /// RenderError. progress(done, total) after each frame; returning false stops it.
  AnimationResult animate(const RunData& run, const AnimationOptions& options,
                          const std::function<bool(std::int64_t, std::int64_t)>& progress = {});

 private:
  struct TopAnimation;
  class FrameMaker;
  Figure top_figure_impl(const RunData& run, const FigureOptions& options, TopAnimation* anim);
  void top_frame_into(Figure& frame, const TopAnimation& anim, const RunData& run, double t) const;
  RenderOptions opt_;
  std::unique_ptr<GlContext> gl_;
  std::unique_ptr<Font> font_;
  std::vector<Box> view3d_text_boxes_;
};

/// The colour of series k in the sweep figures: Okabe and Ito's colour-blind-safe set.
Rgba figure_series_color(std::size_t k);

/// Writes `figure` as stem.png (at dpi), stem.svg and stem.pdf, those of `formats` asked;
/// returns the paths. Throws RenderError.
std::vector<std::string> write_figure(Renderer& renderer, const Figure& figure,
                                      const std::string& stem,
                                      const std::vector<std::string>& formats, double dpi);

}  // namespace levysim

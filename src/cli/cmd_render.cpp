// levysim render: a finished run folder to pictures, or to an animation, through the
// render module.
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "cli.hpp"
#include "levysim/io/log.hpp"
#include "levysim/io/run_io.hpp"
#include "levysim/render/video.hpp"

namespace levysim::cli {

namespace {

class RenderCommand final : public Command {
 public:
  explicit RenderCommand(CLI::App& app)
      : Command(app.add_subcommand(
            "render",
            "Render a finished run folder off-screen: top.png, view3d.png (3D), charts.png; or, "
            "with --animate, the search in motion as an MP4 or GIF")) {
    app_->add_option("run", dir_, "Run folder (written with --logs full)")->required();
    add_render_options(app_, args_, "render");
    auto* g = app_->add_option_group("Animation");
    g->add_option("--animate", anim_path_,
                  "Write the search in motion to FILE.mp4 (H.264) or FILE.gif instead of the "
                  "pictures");
    auto* dur = g->add_option("--duration", duration_, "Seconds of video (default 20)");
    auto* spd = g->add_option("--speedup", speedup_,
                              "Simulated seconds per second of video (instead of --duration)");
    dur->excludes(spd);
    g->add_option("--fps", fps_, "Frames per second (default 30 for MP4, 15 for GIF; GIF <= 50)");
    g->add_option("--video-size", video_size_,
                  "Frame size WIDTHxHEIGHT in px (default 1920x1080 for MP4, 800x450 for GIF)");
    g->add_option("--animate-view", view_, "top: the top view; 3d: the perspective view")
        ->check(CLI::IsMember({"top", "3d"}))
        ->capture_default_str();
    g->add_option("--orbit", orbit_,
                  "3D: turn the camera this many degrees about the arena over the video");
    g->add_option("--frame-at", frame_at_,
                  "Write only the frame at this simulated time, s, as --animate FILE.png");
  }
  int run() override {
    const RenderOptions ro = render_options(args_);  // every option before the run is read
    AnimationOptions ao;
    if (!anim_path_.empty())
      ao = animation_options();
    else if (app_->count("--duration") || app_->count("--speedup") || app_->count("--fps") ||
             app_->count("--video-size") || app_->count("--orbit") ||
             app_->count("--animate-view") || app_->count("--frame-at"))
      throw CLI::ValidationError("--animate",
                                 "the animation options need --animate FILE.mp4 or FILE.gif");
    render_plugin();
    const RunData run = load_run(dir_);
    // With --speedup the run's length gives the frame count: refused as input (exit 2),
    // before any frame.
    if (ao.speedup > 0 && !run.trajectory.empty())
      check_frames(ao, run.trajectory.back().t, "--speedup");
    if (anim_path_.empty()) {
      render_to(run, args_, false);
      return 0;
    }
    if (app_->count("--frame-at")) {
      render_plugin().animation_frame(run, ro, ao, frame_at_, anim_path_);
      fmt::print("  rendered {} (the frame at t = {:g} s)\n", anim_path_, frame_at_);
      return 0;
    }
    catch_interrupts();
    std::int64_t shown = -10;  // the last percentage printed
    const auto res =
        render_plugin().animate(run, ro, ao, [&](std::int64_t done, std::int64_t total) {
          const std::int64_t pct = 100 * done / total;
          if (pct / 10 != shown / 10 || done == total) {
            shown = pct;
            fmt::print(stderr, "  animating: {}/{} frames ({}%)\n", done, total, pct);
          }
          return !g_interrupted.load();
        });
    if (res.interrupted) {
      log_warn("render: interrupted; no animation was written ({} is not there)", ao.path);
      return 130;
    }
    fmt::print("  animated {} ({} frames, {:g} s at {:g} fps, {:.3g}x real time, {})\n", ao.path,
               res.frames, res.duration, ao.fps, res.speedup, res.encoder);
    return 0;
  }

 private:
  AnimationOptions animation_options() {
    AnimationOptions o;
    VideoFormat fmt{};
    const bool still = app_->count("--frame-at") > 0;
    if (still != (lower_extension(anim_path_) == ".png"))
      throw CLI::ValidationError("--frame-at", still ? "writes a PNG: name it --animate FILE.png"
                                                     : "--animate FILE.png needs --frame-at T");
    if (still && !(frame_at_ >= 0 && std::isfinite(frame_at_)))
      throw CLI::ValidationError("--frame-at", "must be a time >= 0, s");
    // What an animation does not use is refused, not ignored.
    for (const char* opt : {"--out", "--format", "--size", "--figsize", "--dpi", "--view3d",
                            "--tick-pt", "--label-pt", "--no-title"})
      if (app_->count(opt))
        throw CLI::ValidationError(
            opt,
            "draws the pictures, not an animation (--animate names its file; its size is "
            "--video-size)");
    if (still)
      for (const char* opt : {"--duration", "--speedup", "--fps"})
        if (app_->count(opt))
          throw CLI::ValidationError(opt, "times a video: --frame-at writes one frame");
    try {
      if (!still) fmt = video_format_of(anim_path_);
    } catch (const std::invalid_argument& e) {
      throw CLI::ValidationError("--animate", e.what());
    }
    const bool gif = fmt == VideoFormat::Gif;
    const auto parent = std::filesystem::path(anim_path_).parent_path();
    if (!parent.empty() && !std::filesystem::is_directory(parent))
      throw CLI::ValidationError("--animate",
                                 fmt::format("the folder '{}' does not exist", parent.string()));
    if (app_->count("--duration") && !(duration_ > 0 && duration_ <= 7200))
      throw CLI::ValidationError("--duration", "must be more than 0 and at most 7200 s");
    if (app_->count("--speedup") && !(speedup_ > 0 && std::isfinite(speedup_)))
      throw CLI::ValidationError("--speedup", "must be a positive number");
    o = AnimationOptions::defaults_for(fmt);
    o.path = anim_path_;
    o.duration = duration_;
    o.speedup = app_->count("--speedup") ? speedup_ : 0;
    if (app_->count("--fps")) o.fps = fps_;
    if (!(o.fps >= 1 && o.fps <= (gif ? 50 : 120)))
      throw CLI::ValidationError(
          "--fps", fmt::format("must be from 1 to {} for {}", gif ? 50 : 120, gif ? "GIF" : "MP4"));
    auto [w, h] = std::pair{o.width, o.height};
    if (!video_size_.empty())
      std::tie(w, h) = parse_pixels("--video-size", video_size_, "1920x1080");
    if (w < 320 || h < 180 || w > 7680 || h > 4320)
      throw CLI::ValidationError("--video-size", "must be from 320x180 to 7680x4320");
    if (!gif && !still && (w % 2 || h % 2))
      throw CLI::ValidationError("--video-size",
                                 "an MP4 (H.264, 4:2:0) needs an even width and height");
    o.width = w, o.height = h;
    // The frame count, when the duration gives it (with --speedup it waits for the run).
    if (!still && !app_->count("--speedup")) check_frames(o, 0, "--duration");
    o.view3d = view_ == "3d";
    if (app_->count("--orbit") && !o.view3d)
      throw CLI::ValidationError("--orbit", "turns the 3D camera; add --animate-view 3d");
    if (!std::isfinite(orbit_)) throw CLI::ValidationError("--orbit", "must be a number");
    o.orbit_deg = orbit_;
    return o;
  }

  static void check_frames(const AnimationOptions& o, double t_end, const std::string& option) {
    const double n = o.frame_count(t_end);
    if (!(n >= AnimationOptions::kMinFrames && n <= AnimationOptions::kMaxFrames))
      throw CLI::ValidationError(
          option,
          fmt::format("{} at {:g} frames per second is {:.0f} frames; from {:g} to {:g} "
                      "are allowed",
                      o.speedup > 0 ? fmt::format("{:g}x on this {:g} s run", o.speedup, t_end)
                                    : fmt::format("{:g} s", o.duration),
                      o.fps, n, AnimationOptions::kMinFrames, AnimationOptions::kMaxFrames));
  }

  std::string dir_;
  RenderArgs args_;
  std::string anim_path_, video_size_, view_ = "top";
  double duration_ = 20, speedup_ = 0, fps_ = 30, orbit_ = 0, frame_at_ = 0;
};

}  // namespace

std::unique_ptr<Command> add_render(CLI::App& app) {
  return std::make_unique<RenderCommand>(app);
}

}  // namespace levysim::cli

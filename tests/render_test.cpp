#include "levysim/render/render.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>

#include "levysim/core/trial.hpp"
#include "levysim/io/output.hpp"
#include "levysim/io/world_io.hpp"

namespace levysim {
namespace {

namespace fs = std::filesystem;

// A tiny hand-made run: one forage segment across the arena, one reward collected and
// one remaining.
RunData tiny_run() {
  RunData r;
  r.world = load_world_text(R"(
name: tiny
dimensions: 2
arena: {min: [0, 0], max: [100, 100]}
start: [10, 50]
search: {detection_radius: 5}
)",
                            "tiny");
  r.seed = 1;
  r.status = "completed";
  r.time = 40;
  r.trajectory = {{0, {10, 47.3, 0}, Mode::Forage}, {40, {90, 47.3, 0}, Mode::Forage}};
  r.rewards = {{{80, 20, 0}, -1}, {{20, 80, 0}, -1}};
  r.collected_time = {12.0, kNaN};
  r.rewards_total = 2;
  r.rewards_collected = 1;
  return r;
}

bool near_color(Rgba a, Rgba b, int tol = 40) {
  return std::abs(a.r - b.r) <= tol && std::abs(a.g - b.g) <= tol && std::abs(a.b - b.b) <= tol;
}

class RenderTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() { renderer_ = new Renderer(RenderOptions{}); }
  static void TearDownTestSuite() { delete renderer_; }
  static Renderer* renderer_;
};
Renderer* RenderTest::renderer_ = nullptr;

TEST_F(RenderTest, TopViewPixels) {
  const RunData run = tiny_run();
  const Image img = renderer_->top_view(run);
  ASSERT_EQ(img.width, 1600);
  ASSERT_EQ(img.height, 1200);
  EXPECT_EQ(img.at(0, 0), (Rgba{255, 255, 255, 255}));  // light background
  const TopLayout L = top_layout(run.world, 1600, 1200);
  auto px = [&](double x, double y) {
    return img.at(static_cast<int>(L.x(x)), static_cast<int>(L.y(y)));
  };
  // A 1.4 px line covers one or two pixel rows: the best of the three rows across it.
  auto best_across = [&](double x, double y, Rgba want) {
    const int cx = static_cast<int>(L.x(x)), cy = static_cast<int>(L.y(y));
    int best = 1000;
    for (int dy = -1; dy <= 1; ++dy) {
      const Rgba c = img.at(cx, cy + dy);
      best = std::min(
          best, std::max({std::abs(c.r - want.r), std::abs(c.g - want.g), std::abs(c.b - want.b)}));
    }
    return best;
  };
  EXPECT_LE(best_across(53.7, 47.3, {31, 119, 180}), 30) << "forage colour on the segment";
  EXPECT_LE(best_across(26.1, 47.3, {31, 119, 180}), 30);
  EXPECT_TRUE(near_color(px(80, 20), {44, 160, 44})) << "collected reward";
  EXPECT_TRUE(near_color(px(20, 80), {150, 150, 150}, 20)) << "remaining reward";
  EXPECT_TRUE(near_color(px(53.7, 33.3), {247, 247, 247}, 3)) << "empty arena";
  EXPECT_FALSE(near_color(px(53.7, 33.3), {31, 119, 180})) << "no path where none was flown";
  // Text in the title band: dark pixels where the title is written.
  int dark = 0;
  for (int y = 10; y < 60; ++y)
    for (int x = 100; x < 700; ++x) dark += img.at(x, y).r < 100;
  EXPECT_GT(dark, 500);
}

TEST_F(RenderTest, PerspectiveViewIsDepthCorrect) {
  RunData run = tiny_run();
  run.world = load_world_text(
      "name: depth\ndimensions: 3\nstart: [0, 90, 90]\nsearch: {detection_radius: 5}\n", "depth");
  run.trajectory.clear();
  // Both rewards lie on the camera's line of sight through the image centre; the near
  // one is drawn first, so only the depth test can keep it in front.
  run.rewards = {{{50, 0, 0}, -1}, {{-50, 0, 0}, -1}};
  run.collected_time = {1.0, kNaN};
  RenderOptions o;
  o.camera.azimuth_deg = 0;
  o.camera.elevation_deg = 0;
  Renderer r(o);
  const Image img = r.perspective_view(run);
  EXPECT_TRUE(near_color(img.at(800, 600), {44, 160, 44}))
      << "the near (collected) reward hides the far one";
}

TEST_F(RenderTest, ChartsAndPngRoundTrip) {
  const RunData run = tiny_run();
  const Image img = renderer_->charts(run);
  const fs::path p = fs::temp_directory_path() / fmt::format("levysim_png_{}.png", ::getpid());
  write_png(p.string(), img);
  const Image back = read_png(p.string());
  fs::remove(p);
  ASSERT_EQ(back.width, img.width);
  ASSERT_EQ(back.height, img.height);
  EXPECT_EQ(back.rgba, img.rgba);
}

TEST_F(RenderTest, RendersARealRunFromItsFolder) {
  const World w =
      load_world(std::string(LEVYSIM_SOURCE_DIR) + "/worlds/paper_four_clusters_3d.yaml",
                 {"stop.max_time=2000"});
  const TrialResult t = run_trial(w, 1);
  const fs::path dir = fs::temp_directory_path() / fmt::format("levysim_render_{}", ::getpid());
  write_run((dir / "run").string(), w, t, true);
  const RunData from_disk = load_run((dir / "run").string());
  EXPECT_EQ(from_disk.trajectory.size(), t.trajectory.size());
  EXPECT_EQ(from_disk.rewards.size(), t.rewards.size());
  EXPECT_EQ(from_disk.world.rewards.clusters.size(), 4u);
  EXPECT_EQ(from_disk.trajectory.back().p, t.trajectory.back().p);  // shortest round-trip text
  const auto files = renderer_->render_all(from_disk, (dir / "png").string());
  EXPECT_EQ(files.size(), 3u);  // top, view3d, charts
  for (const auto& f : files) EXPECT_GT(fs::file_size(f), 10000u) << f;
  fs::remove_all(dir);
}

TEST_F(RenderTest, FailuresAreClearErrors) {
  const RunData run = tiny_run();
  EXPECT_THROW(write_png("/nonexistent-dir/x.png", renderer_->top_view(run)), RenderError);
  RenderOptions tiny;
  tiny.width = tiny.height = 10;
  EXPECT_THROW(Renderer{tiny}, RenderError);
  RenderOptions bad_font;
  bad_font.font = "/nonexistent/font.ttf";
  try {
    Renderer r(bad_font);
    FAIL();
  } catch (const RenderError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/font.ttf"), std::string::npos);
  }
  EXPECT_THROW(load_run("/nonexistent-run"), RunError);
}

}  // namespace
}  // namespace levysim

namespace levysim {
namespace {

const char* kSummary =
    "point,a,b,n,efficiency_mean,efficiency_sd,efficiency_ci95\n"
    "0,1,10,5,0.1,0.01,0.02\n0,1,20,5,0.3,0.01,0.02\n0,2,10,5,0.2,0.01,0.02\n0,2,20,5,0.4,0.01,0."
    "02\n";

TEST_F(RenderTest, SweepChartAndHeatmap) {
  const Image chart = renderer_->sweep_chart(kSummary, "efficiency", "a", "b");
  EXPECT_EQ(chart.width, 1600);
  EXPECT_EQ(chart.at(5, 5), (Rgba{255, 255, 255, 255}));
  const Image heat = renderer_->sweep_heatmap(kSummary, "efficiency", "a", "b");
  // Four cells in the plot area (left 150, right 260, top 110, bottom 110 at this size):
  // the lowest value is viridis(0), dark purple; the highest viridis(1), yellow.
  const int cw = (1600 - 150 - 260) / 2, ch = (1200 - 110 - 110) / 2;
  const Rgba low = heat.at(150 + cw / 2, 1200 - 110 - ch / 2);  // a = 1, b = 10: 0.1
  const Rgba high = heat.at(150 + cw + cw / 2, 110 + ch / 2);   // a = 2, b = 20: 0.4
  EXPECT_LT(low.g, 20);
  EXPECT_GT(low.b, 60);
  EXPECT_GT(high.r, 240);
  EXPECT_GT(high.g, 220);
  EXPECT_THROW(renderer_->sweep_chart(kSummary, "no_such_metric", "a"), RenderError);
}

}  // namespace
}  // namespace levysim

#include "levysim/render/render.hpp"

#include <fmt/format.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <numbers>
#include <set>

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

// The overlap rule: no text box comes within 1 pt of another or of any data box, and
// every text box lies inside the figure.
void expect_no_overlaps(Renderer& r, const Figure& f, const std::string& what) {
  std::vector<Box> boxes;
  for (const auto& t : f.texts) {
    const Box b = text_box(r.font(), t);
    boxes.push_back({b.x0 - 0.5, b.y0 - 0.5, b.x1 + 0.5, b.y1 + 0.5});
  }
  for (std::size_t i = 0; i < boxes.size(); ++i) {
    const Box& b = boxes[i];
    EXPECT_TRUE(b.x0 >= -0.5 && b.y0 >= -0.5 && b.x1 <= f.width + 0.5 && b.y1 <= f.height + 0.5)
        << what << ": '" << f.texts[i].text << "' leaves the figure";
    for (std::size_t j = i + 1; j < boxes.size(); ++j)
      EXPECT_FALSE(b.intersects(boxes[j]))
          << what << ": '" << f.texts[i].text << "' meets '" << f.texts[j].text << "'";
    for (const Box& d : f.data_boxes)
      EXPECT_FALSE(b.intersects(d)) << what << ": '" << f.texts[i].text << "' meets the data";
  }
}

// A real run of a shipped world, written to a folder and read back as `levysim render`
// reads it (the folder is removed again).
RunData saved_run(const std::string& world, const std::vector<std::string>& sets) {
  const World w = load_world(std::string(LEVYSIM_SOURCE_DIR) + "/worlds/" + world + ".yaml", sets);
  const TrialResult t = run_trial(w, 1, TrialOptions{.full_logs = true});
  const fs::path dir =
      fs::temp_directory_path() / fmt::format("levysim_saved_{}_{}", world, ::getpid());
  write_run((dir / "run").string(), w, t, true);
  RunData run = load_run((dir / "run").string());
  fs::remove_all(dir);
  return run;
}

// FigureOptions of a size such as "3.5x2.6in".
FigureOptions sized(const char* size) {
  FigureOptions fo;
  const FigureSize fs = parse_figsize(size);
  fo.width_pt = fs.width_pt, fo.height_pt = fs.height_pt;
  return fo;
}

// A figure's texts of one role ("legend", "tick", ...), in drawing order.
std::vector<std::string> texts_of(const Figure& f, const std::string& role) {
  std::vector<std::string> out;
  for (const auto& t : f.texts)
    if (t.role == role) out.push_back(t.text);
  return out;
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
  const Image img = renderer_->top_view(run);  // 7 x 5.25 in at 300 dpi
  ASSERT_EQ(img.width, 2100);
  ASSERT_EQ(img.height, 1575);
  EXPECT_EQ(img.at(0, 0), (Rgba{255, 255, 255, 255}));  // light background
  // The arena's place in the figure: its clip box, at equal metres per point.
  const Figure f = renderer_->top_figure(run, renderer_->run_figure());
  const double k = 300 / 72.0, m = f.clip_box.width() / 100.0;  // pt per m
  auto at = [&](double x, double y) {
    return std::pair<int, int>{static_cast<int>((f.clip_box.x0 + x * m) * k),
                               static_cast<int>((f.clip_box.y1 - y * m) * k)};
  };
  auto px = [&](double x, double y) {
    const auto [cx, cy] = at(x, y);
    return img.at(cx, cy);
  };
  // A thin line covers one or two pixel rows: the best of the three rows across it.
  auto best_across = [&](double x, double y, Rgba want) {
    const auto [cx, cy] = at(x, y);
    int best = 1000;
    for (int dy = -2; dy <= 2; ++dy) {
      const Rgba c = img.at(cx, cy + dy);
      best = std::min(
          best, std::max({std::abs(c.r - want.r), std::abs(c.g - want.g), std::abs(c.b - want.b)}));
    }
    return best;
  };
  EXPECT_LE(best_across(53.7, 47.3, {0, 114, 178}), 30) << "forage colour on the segment";
  EXPECT_LE(best_across(26.1, 47.3, {0, 114, 178}), 30);
  EXPECT_TRUE(near_color(px(80, 20), {0, 158, 115})) << "collected reward";
  EXPECT_TRUE(near_color(px(20, 80), {160, 160, 160}, 20)) << "remaining reward";
  EXPECT_TRUE(near_color(px(53.7, 33.3), {247, 247, 247}, 3)) << "empty arena";
  EXPECT_FALSE(near_color(px(53.7, 33.3), {0, 114, 178})) << "no path where none was flown";
  // Text in the title band: dark pixels where the title is written.
  int dark = 0;
  for (int y = 10; y < 60; ++y)
    for (int x = 20; x < 700; ++x) dark += img.at(x, y).r < 100;
  EXPECT_GT(dark, 500);
}

TEST_F(RenderTest, TheTopViewsLegendIsWhatIsDrawnAndItsTextCrossesNothing) {
  const RunData run =
      saved_run("paper_two_clusters", {"stop.max_time=4000", "search.drift.velocity=[1.0, -1.0]"});
  // One column, square (the legend under the arena), and the default (beside it).
  for (const char* size : {"7x5.25in", "3.5x3.5in", "5x5in"}) {
    FigureOptions fo = sized(size);
    const Figure f = renderer_->top_figure(run, fo);
    expect_no_overlaps(*renderer_, f, std::string("top view ") + size);
    const std::vector<std::string> legend = texts_of(f, "legend");
    auto has = [&](const std::string& s) {
      return std::find(legend.begin(), legend.end(), s) != legend.end();
    };
    EXPECT_TRUE(has("cluster 0") && has("cluster 1") && has("start") && has("end"));
    EXPECT_TRUE(has("mean drift 1.41 m/s")) << "the drift's arrow and speed";
    // Both kinds of reward are drawn here, so both are listed; neither would be otherwise.
    EXPECT_TRUE(has("reward left") && has("reward collected"));
    // The detection circle is dashed in the plot and in the legend.
    std::size_t dashed_rings = 0;
    for (const auto& c : f.circles) dashed_rings += !c.dash.empty();
    EXPECT_EQ(dashed_rings, 2u);
    // The path is clipped to the arena, and collected rewards are drawn after it (on top).
    ASSERT_EQ(f.strips.size(), 1u);
    EXPECT_TRUE(f.strips[0].clip);
    EXPECT_LT(f.strips[0].points.size(), run.trajectory.size() + 1);
    // The caption line names the wind.
    bool caption = false;
    for (const auto& x : f.texts)
      caption = caption || x.text.find("drift 1.41 m/s towards 315°") != std::string::npos;
    EXPECT_TRUE(caption);
  }
  // Too small for it all: a clear error that says what to do.
  FigureOptions tiny;
  tiny.width_pt = 150, tiny.height_pt = 100;
  try {
    renderer_->top_figure(run, tiny);
    ADD_FAILURE() << "a 150 x 100 pt top view was drawn";
  } catch (const RenderError& e) {
    EXPECT_NE(std::string(e.what()).find("try --figsize"), std::string::npos) << e.what();
  }
  // Colours mean one thing: no cluster outline shares a path's, a reward's or a marker's.
  const Figure f = renderer_->top_figure(run, RenderOptions::run_figure_default());
  std::set<std::uint32_t> rings, others;
  for (const auto& c : f.circles) {
    if (!c.clip) continue;  // the legend's swatches repeat the drawn colours
    (c.stroke.a && c.dash.empty() ? rings : others)
        .insert((c.stroke.a ? c.stroke : c.fill).r << 16 | (c.stroke.a ? c.stroke : c.fill).g << 8 |
                (c.stroke.a ? c.stroke : c.fill).b);
  }
  for (const auto& c : f.strips[0].colors) others.insert(c.r << 16 | c.g << 8 | c.b);
  for (std::uint32_t r : rings) EXPECT_EQ(others.count(r), 0u) << std::hex << r;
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
  EXPECT_TRUE(near_color(img.at(800, 600), {0, 158, 115}))
      << "the near (collected) reward hides the far one";
}

TEST_F(RenderTest, ObstaclesAreDrawnWhereTheyStand) {
  // Top view: a box and a disc filled in the obstacle colour at their places, and named in
  // the legend.
  RunData run = tiny_run();
  run.world = load_world_text(R"(name: walls
arena: {min: [0, 0], max: [100, 100]}
start: [10, 50]
obstacles:
  - {box: {center: [50, 80], size: [10, 10], yaw_deg: 30}}
  - {cylinder: {center: [50, 20], radius: 4}}
search: {detection_radius: 5}
)",
                              "walls");
  const Figure f = renderer_->top_figure(run, renderer_->run_figure());
  const auto legend = texts_of(f, "legend");
  EXPECT_NE(std::find(legend.begin(), legend.end(), "obstacles"), legend.end());
  const Image img = renderer_->top_view(run);
  const double k = 300 / 72.0, m = f.clip_box.width() / 100.0;
  auto px = [&](double x, double y) {
    return img.at(static_cast<int>((f.clip_box.x0 + x * m) * k),
                  static_cast<int>((f.clip_box.y1 - y * m) * k));
  };
  const Rgba slate{120, 126, 140};
  EXPECT_TRUE(near_color(px(50, 80), slate, 3)) << "inside the box";
  EXPECT_TRUE(near_color(px(53, 83), slate, 3)) << "inside the turned box's corner region";
  EXPECT_TRUE(near_color(px(50, 20), slate, 3)) << "inside the disc";
  EXPECT_TRUE(near_color(px(53.7, 26.3), {247, 247, 247}, 3)) << "outside the disc";
  // 3D: a box between the camera and a reward hides it, drawn as a shaded face (its +x
  // face: 0.55 + 0.45 * (n . light) of the obstacle colour).
  RunData r3 = tiny_run();
  r3.world = load_world_text(R"(name: hidden
dimensions: 3
start: [0, 90, 90]
obstacles:
  - {box: {center: [25, 0, 0], size: [10, 10, 10]}}
search: {detection_radius: 5}
)",
                             "hidden");
  r3.trajectory.clear();
  r3.rewards = {{{-50, 0, 0}, -1}};
  r3.collected_time = {1.0};
  RenderOptions o;
  o.camera.azimuth_deg = 0;
  o.camera.elevation_deg = 0;
  Renderer r(o);
  const Image v = r.perspective_view(r3);
  const double lit = 0.55 + 0.45 * Vec3(0.35, 0.25, 0.9).normalized().x();
  const Rgba face{static_cast<std::uint8_t>(std::lround(120 * lit)),
                  static_cast<std::uint8_t>(std::lround(126 * lit)),
                  static_cast<std::uint8_t>(std::lround(140 * lit)), 255};
  EXPECT_TRUE(near_color(v.at(800, 600), face, 4)) << "the box's face, in front of the reward";
}

TEST_F(RenderTest, TwoRenderersInOneProcessNeverReturnEachOthersFrames) {
  // Renderer a draws a frame; renderer b (its own GL context) draws at another size; a
  // draws a different run at its first size. a's image must be that run's, as a fresh
  // renderer draws it: it was once a's previous frame (stale), with the new run's texts.
  RunData other = tiny_run();
  other.trajectory = {{0, {10, 80, 0}, Mode::Forage}, {40, {90, 80, 0}, Mode::Forage}};
  Renderer a{RenderOptions{}};
  const Image first = a.top_view(tiny_run());
  {
    RenderOptions o;
    o.width = 800, o.height = 600;
    Renderer b(o);
    b.perspective_view(tiny_run());
  }
  const Image again = a.top_view(other);
  const Image fresh = Renderer(RenderOptions{}).top_view(other);
  EXPECT_NE(again.rgba, first.rgba);
  EXPECT_EQ(again.rgba, fresh.rgba);
}

TEST_F(RenderTest, ThePerspectiveLegendListsOnlyWhatItDraws) {
  // The 3D view draws no cluster outlines, so neither its legend: no pixel anywhere in a
  // cluster's colour (the old legend had a ring of cluster 0's orange).
  const RunData run = saved_run("paper_four_clusters_3d", {"stop.max_time=1500"});
  const Image img = renderer_->perspective_view(run);
  int orange = 0, purple = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      orange += near_color(img.at(x, y), {230, 159, 0}, 12);
      purple += near_color(img.at(x, y), {204, 121, 167}, 12);
    }
  EXPECT_EQ(orange, 0);
  EXPECT_EQ(purple, 0);
}

TEST_F(RenderTest, The3DViewsTextsNeverOverlap) {
  // Cameras all round, high and low, at two sizes: near a corner the two floor axes' end
  // labels used to touch. Tick labels that would meet another text are left out.
  const RunData run = saved_run("paper_four_clusters_3d", {"stop.max_time=300"});
  std::size_t ticks_drawn = 0, views = 0;
  for (const auto& [w, h] : {std::pair{1600, 1200}, {800, 600}})
    for (double az : {-55.0, 0.0, 45.0, 135.0, 200.0, -120.0})
      for (double el : {10.0, 28.0, 60.0, 85.0}) {
        Camera cam;
        cam.azimuth_deg = az, cam.elevation_deg = el;
        renderer_->perspective_at(run, cam, w, h, kInf);
        const auto& b = renderer_->view3d_text_boxes();
        for (std::size_t i = 0; i < b.size(); ++i)
          for (std::size_t j = i + 1; j < b.size(); ++j)
            EXPECT_FALSE(b[i].intersects(b[j]))
                << w << "x" << h << " azimuth " << az << " elevation " << el << ": texts " << i
                << " and " << j;
        ticks_drawn += b.size();
        ++views;
      }
  // Title, caption, camera line, legend and three axis names, and most of the ticks.
  EXPECT_GT(static_cast<double>(ticks_drawn) / static_cast<double>(views), 20.0);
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

// Three series (5, 10, 20: lexical order would put 10 first) over four x values, with
// wide and narrow intervals, so curves cross and the legend has to find room.
std::string three_series() {
  std::string s =
      "point,search.mu,search.detection_radius,n,efficiency_mean,efficiency_sd,efficiency_ci95\n";
  const double mean[3][4] = {
      {0.19, 0.29, 0.14, 0.15}, {0.15, 0.14, 0.15, 0.11}, {0.08, 0.09, 0.09, 0.07}};
  const double ci[3][4] = {
      {0.04, 0.08, 0.05, 0.18}, {0.03, 0.04, 0.006, 0.12}, {0.04, 0.03, 0.03, 0.01}};
  int p = 0;
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 3; ++j)
      s += fmt::format("{},{},{},4,{},0.01,{}\n", p++, 1.5 + 0.5 * i,
                       j == 0   ? 5
                       : j == 1 ? 10
                                : 20,
                       mean[j][i], ci[j][i]);
  return s;
}

TEST_F(RenderTest, SweepFiguresKeepTheirTextClearOfEachOtherAndTheData) {
  const std::string sum = three_series();
  for (const char* size : {"3.5x2.6in", "7x3.5in", "2.4x3in", "89x66mm"}) {
    FigureOptions fo = sized(size);
    for (bool title : {true, false}) {
      fo.title = title;
      const Figure line = renderer_->sweep_chart_figure(sum, "efficiency", "search.mu",
                                                        "search.detection_radius", fo);
      expect_no_overlaps(*renderer_, line, std::string("chart ") + size);
      const Figure heat = renderer_->sweep_heatmap_figure(sum, "efficiency", "search.mu",
                                                          "search.detection_radius", fo);
      expect_no_overlaps(*renderer_, heat, std::string("heatmap ") + size);
      EXPECT_EQ(std::count_if(line.texts.begin(), line.texts.end(),
                              [](const FigureText& t) { return t.role == "title"; }),
                title ? 1 : 0);
    }
  }
}

TEST_F(RenderTest, SweepFiguresSayWhatIsDrawn) {
  const FigureOptions fo;
  const Figure f = renderer_->sweep_chart_figure(three_series(), "efficiency", "search.mu",
                                                 "search.detection_radius", fo);
  // Axes named with units, the legend titled by the series axis, in numeric order.
  std::vector<std::string> labels, legend;
  for (const auto& t : f.texts) {
    if (t.role == "label") labels.push_back(t.text);
    if (t.role == "legend") legend.push_back(t.text);
  }
  EXPECT_EQ(labels, (std::vector<std::string>{"Lévy exponent μ", "efficiency (visits/m)"}));
  ASSERT_EQ(legend.size(), 4u);
  EXPECT_NE(legend[0].find("detection radius r_d (m)"), std::string::npos);
  EXPECT_EQ((std::vector<std::string>{legend[1], legend[2], legend[3]}),
            (std::vector<std::string>{"5", "10", "20"}));
  // Each series' markers in its own colour, offset sideways from the others' at one x.
  std::map<std::uint32_t, std::vector<double>> xs;
  for (const auto& c : f.circles)
    if (c.clip) xs[(c.fill.r << 16) | (c.fill.g << 8) | c.fill.b].push_back(c.c.x);
  ASSERT_EQ(xs.size(), 3u);
  std::vector<double> first;
  for (const auto& [col, v] : xs) first.push_back(v.front());
  std::sort(first.begin(), first.end());
  EXPECT_GT(first[1] - first[0], 1.0);
  EXPECT_GT(first[2] - first[1], 1.0);
  // Data stays inside the plot area (nothing on the frame): every marker within it.
  for (const auto& c : f.circles) {
    if (!c.clip) continue;
    EXPECT_TRUE(c.c.x - c.r > f.clip_box.x0 && c.c.x + c.r < f.clip_box.x1 &&
                c.c.y - c.r > f.clip_box.y0 && c.c.y + c.r < f.clip_box.y1);
  }
  // The heatmap writes each cell's mean and interval, and labels its colour bar.
  const Figure h = renderer_->sweep_heatmap_figure(kSummary, "efficiency", "a", "b", fo);
  std::vector<std::string> cells;
  for (const auto& t : h.texts)
    if (t.role == "cell") cells.push_back(t.text);
  EXPECT_EQ(cells.size(), 8u);
  EXPECT_NE(std::find(cells.begin(), cells.end(), "0.4"), cells.end());
  EXPECT_NE(std::find(cells.begin(), cells.end(), "±0.02"), cells.end());
  EXPECT_EQ(std::count_if(h.texts.begin(), h.texts.end(),
                          [](const FigureText& t) {
                            return t.role == "label" && t.text == "efficiency (visits/m)";
                          }),
            1);
}

// Machado, Oliveira and Fernandes (2009), severity 1, on linear RGB; then CIELAB.
std::array<double, 3> lab_as_seen(Rgba c, const double (*m)[3]) {
  auto lin = [](double u) {
    u /= 255;
    return u <= 0.04045 ? u / 12.92 : std::pow((u + 0.055) / 1.055, 2.4);
  };
  const double v[3] = {lin(c.r), lin(c.g), lin(c.b)};
  double s[3];
  for (int i = 0; i < 3; ++i)
    s[i] = std::clamp(m[i][0] * v[0] + m[i][1] * v[1] + m[i][2] * v[2], 0.0, 1.0);
  const double X = 0.4124 * s[0] + 0.3576 * s[1] + 0.1805 * s[2],
               Y = 0.2126 * s[0] + 0.7152 * s[1] + 0.0722 * s[2],
               Z = 0.0193 * s[0] + 0.1192 * s[1] + 0.9505 * s[2];
  auto f = [](double t) { return t > 0.008856 ? std::cbrt(t) : 7.787 * t + 16.0 / 116; };
  return {116 * f(Y) - 16, 500 * (f(X / 0.95047) - f(Y)), 200 * (f(Y) - f(Z / 1.08883))};
}

TEST(FigurePalette, SeriesColoursStayApartForColourBlindReaders) {
  static const double prot[3][3] = {{0.152286, 1.052583, -0.204868},
                                    {0.114503, 0.786281, 0.099216},
                                    {-0.003882, -0.048116, 1.051998}};
  static const double deut[3][3] = {{0.367322, 0.860646, -0.227968},
                                    {0.280085, 0.672501, 0.047413},
                                    {-0.011820, 0.042940, 0.968881}};
  static const double trit[3][3] = {{1.255528, -0.076749, -0.178779},
                                    {-0.078411, 0.930809, 0.147602},
                                    {0.004733, 0.691367, 0.303900}};
  // Six series colours: every pair at least 12 CIELAB units apart as a protanope,
  // deuteranope or tritanope sees them (tab10's first six fall to 4.6).
  for (const auto* m : {prot, deut, trit})
    for (std::size_t i = 0; i < 6; ++i)
      for (std::size_t j = i + 1; j < 6; ++j) {
        const auto a = lab_as_seen(figure_series_color(i), m),
                   b = lab_as_seen(figure_series_color(j), m);
        EXPECT_GT(std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]), 12.0) << i << " " << j;
      }
}

TEST_F(RenderTest, SweepFiguresAsPngSvgAndPdf) {
  const FigureOptions fo;  // 3.5 x 2.6 in at 300 dpi
  const Figure heat = renderer_->sweep_heatmap_figure(kSummary, "efficiency", "a", "b", fo);
  const Image img = renderer_->rasterize(heat, 300);
  EXPECT_EQ(img.width, 1050);
  EXPECT_EQ(img.height, 780);
  EXPECT_EQ(img.at(2, 2), (Rgba{255, 255, 255, 255}));
  // The cells are the first four paths, x-major: (a=1, b=10) holds 0.1, the lowest, in
  // viridis(0), dark purple; (a=2, b=20) 0.4, the highest, yellow. Sampled near a corner,
  // away from the cell's text.
  auto sample = [&](std::size_t k) {
    const auto& c = heat.paths[k].points;
    return img.at(static_cast<int>((c[0].x + 3) * 300 / 72),
                  static_cast<int>((c[0].y + 3) * 300 / 72));
  };
  EXPECT_LT(sample(0).g, 20);
  EXPECT_GT(sample(0).b, 60);
  EXPECT_GT(sample(3).r, 240);
  EXPECT_GT(sample(3).g, 220);
  // Text keeps its point size: 8 pt ticks are 33 px at 300 dpi, 8 px at 72 dpi.
  const Image small = renderer_->rasterize(heat, 72);
  EXPECT_EQ(small.width, 252);
  // SVG: well-formed enough to parse (the CLI test parses it), text as <text> elements.
  const std::string svg = svg_text(heat);
  EXPECT_TRUE(svg.starts_with("<?xml"));
  EXPECT_NE(svg.find("width=\"252pt\" height=\"187.2pt\""), std::string::npos);
  std::size_t texts = 0;
  for (std::size_t p = svg.find("<text"); p != std::string::npos; p = svg.find("<text", p + 1))
    ++texts;
  EXPECT_EQ(texts, heat.texts.size());
  EXPECT_NE(svg.find(">efficiency (visits/m)</text>"), std::string::npos);
  EXPECT_TRUE(svg.ends_with("</svg>\n"));
  // PDF: Cairo's, one page of the figure's size, with the font embedded.
  const auto dir =
      std::filesystem::temp_directory_path() / fmt::format("levysim_fig_{}", ::getpid());
  std::filesystem::create_directories(dir);
  const auto paths =
      write_figure(*renderer_, heat, (dir / "h").string(), {"png", "svg", "pdf"}, 150);
  ASSERT_EQ(paths.size(), 3u);
  std::ifstream in(dir / "h.pdf", std::ios::binary);
  const std::string pdf((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_TRUE(pdf.starts_with("%PDF-1."));
  EXPECT_NE(pdf.find("/MediaBox [ 0 0 252 187.2 ]"), std::string::npos);
  EXPECT_NE(pdf.find("DejaVuSans"), std::string::npos);
  EXPECT_NE(pdf.rfind("%%EOF"), std::string::npos);
  EXPECT_EQ(read_png((dir / "h.png").string()).width, 525);
  EXPECT_THROW(write_figure(*renderer_, heat, (dir / "h").string(), {"jpg"}, 150), RenderError);
  std::filesystem::remove_all(dir);
  EXPECT_THROW(renderer_->sweep_chart(kSummary, "no_such_metric", "a"), RenderError);
}

TEST_F(RenderTest, TheMuOptFigureMarksThePeaksAndBothPredictions) {
  // A study folder as `levysim study mu-opt` writes it: study.csv and L<lambda>/summary.csv.
  const auto dir =
      std::filesystem::temp_directory_path() / fmt::format("levysim_mo_{}", ::getpid());
  for (const char* L : {"100", "1000"}) {
    std::filesystem::create_directories(dir / (std::string("L") + L));
    std::ofstream sum(dir / (std::string("L") + L) / "summary.csv");
    sum << "point,search.mu,n,efficiency_mean,efficiency_sd,efficiency_ci95\n";
    const double scale = std::string(L) == "100" ? 1.0 : 0.1;
    for (int i = 0; i < 9; ++i) {
      const double mu = 1.2 + 0.2 * i;
      sum << fmt::format("{},{},10,{},0.001,{}\n", i, mu,
                         scale * 0.012 * (1 - 0.2 * (mu - 2.1) * (mu - 2.1)), scale * 0.0004);
    }
  }
  std::ofstream(dir / "study.csv")
      << "lambda_over_rd,mu_opt,mu_opt_se,mu_opt_lo95,mu_opt_hi95,mu_opt_window_min,"
         "mu_opt_window_max,peak_lambda_eta,predicted_1_over_ln,predicted_1_over_ln2\n"
         "100,2.087,0.016,2.064,2.127,2.087,2.093,1.216,1.783,1.953\n"
         "1000,2.060,0.016,2.018,2.077,2.034,2.066,1.300,1.855,1.979\n";
  for (const char* size : {"3.5x2.6in", "7x3.5in"}) {
    FigureOptions fo = sized(size);
    const Figure f = renderer_->mu_opt_figure(dir.string(), fo);
    expect_no_overlaps(*renderer_, f, std::string("mu_opt ") + size);
    // Two series of lambda eta (efficiency times lambda: 1.2 at the top for both).
    std::size_t markers = 0, peaks = 0;
    for (const auto& c : f.circles) markers += c.clip;
    EXPECT_EQ(markers, 18u);
    for (const auto& p : f.paths) peaks += p.closed && p.clip && p.points.size() == 4;
    EXPECT_EQ(peaks, 2u);  // the fitted peaks' diamonds
    // Four predictions, dashed 2 - 1/ln and dotted 2 - 1/ln^2, at their mu.
    std::vector<double> dashed;
    for (const auto& p : f.paths)
      if (p.clip && !p.dash.empty()) dashed.push_back(p.points[0].x);
    EXPECT_EQ(dashed.size(), 4u);
    std::vector<std::string> legend;
    for (const auto& t : f.texts)
      if (t.role == "legend") legend.push_back(t.text);
    EXPECT_EQ(legend, (std::vector<std::string>{"λ/r_d = 100", "λ/r_d = 1000", "fitted peak",
                                                "2 − 1/ln(λ/r_d)", "2 − 1/ln²(λ/r_d)"}));
  }
  std::filesystem::remove_all(dir);
  EXPECT_THROW(renderer_->mu_opt_figure((dir / "none").string(), FigureOptions{}), std::exception);
}

TEST_F(RenderTest, RunChartsAreAFigureWhoseLabelsCrossNothing) {
  // A real two-cluster run of the idealized searcher: two panels, two arrivals.
  const RunData run = saved_run("paper_two_clusters", {"stop.max_time=8000"});
  const fs::path dir = fs::temp_directory_path() / fmt::format("levysim_charts_{}", ::getpid());
  ASSERT_GE(run.arrival_order.size(), 2u);
  for (const char* size : {"7x5.25in", "3.5x4in", "7x3in"}) {
    FigureOptions fo = sized(size);
    const Figure f = renderer_->run_charts_figure(run, fo);
    expect_no_overlaps(*renderer_, f, std::string("run charts ") + size);
    // The legend lists every arrival, in arrival order, each in its cluster's colour.
    const std::vector<std::string> legend = texts_of(f, "legend");
    ASSERT_EQ(legend.size(), run.arrival_order.size()) << size;
    for (std::size_t k = 0; k < legend.size(); ++k)
      EXPECT_TRUE(legend[k].starts_with(fmt::format("cluster {}:", run.arrival_order[k])));
    // The curves are decimated: a few samples per point of width, not one per row.
    std::size_t most = 0;
    for (const auto& p : f.paths) most = std::max(most, p.points.size());
    EXPECT_LT(most, static_cast<std::size_t>(5 * 4 * fo.width_pt));
  }
  // Written in every format asked, beside the raster views.
  RenderOptions o;
  o.formats = {"png", "svg", "pdf"};
  Renderer r(o);
  const auto files = r.render_all(run, (dir / "out").string());
  for (const char* name : {"top.png", "charts.png", "charts.svg", "charts.pdf"})
    EXPECT_TRUE(fs::exists(dir / "out" / name)) << name;
  EXPECT_EQ(read_png((dir / "out" / "charts.png").string()).width, 2100);  // 7 in at 300 dpi
  fs::remove_all(dir);
}

// The animation: a frame shows the search up to its time and nothing after it.
TEST_F(RenderTest, AnAnimationFrameShowsTheSearchUpToItsTime) {
  const RunData run = tiny_run();  // x from 10 to 90 along y = 47.3 in 40 s; reward 0 at 12 s
  const FigureOptions fo = renderer_->run_figure();
  const double k = fo.dpi / 72.0;
  auto frame_at = [&](double t) { return renderer_->top_frame(run, fo, t); };
  const Figure f5 = frame_at(5), f20 = frame_at(20), f40 = frame_at(40);
  // Frames keep one layout (the legend is sized for its longest text), so they do not jump.
  EXPECT_EQ(f5.clip_box.x0, f40.clip_box.x0);
  EXPECT_EQ(f5.clip_box.x1, f40.clip_box.x1);
  const Box& P = f20.clip_box;
  const double m = P.width() / 100.0;
  const Image img = renderer_->rasterize(f20, fo.dpi);
  auto px = [&](double x, double y) {
    return img.at(static_cast<int>((P.x0 + x * m) * k), static_cast<int>((P.y1 - y * m) * k));
  };
  auto path_near = [&](double x) {
    for (int dy = -2; dy <= 2; ++dy)
      if (near_color(img.at(static_cast<int>((P.x0 + x * m) * k),
                            static_cast<int>((P.y1 - 47.3 * m) * k) + dy),
                     {0, 114, 178}, 30))
        return true;
    return false;
  };
  EXPECT_TRUE(path_near(30)) << "flown by t = 20 s";
  EXPECT_TRUE(path_near(40)) << "up to the searcher (its detection circle crosses 45 m)";
  EXPECT_FALSE(path_near(70)) << "not yet flown at t = 20 s";
  EXPECT_FALSE(near_color(px(80, 20), {160, 160, 160}, 20)) << "collected at 12 s: gone";
  EXPECT_FALSE(near_color(px(80, 20), {0, 158, 115})) << "and not drawn as collected";
  EXPECT_TRUE(near_color(px(20, 80), {160, 160, 160}, 20)) << "never collected: still there";
  const Image img5 = renderer_->rasterize(f5, fo.dpi);
  EXPECT_TRUE(near_color(
      img5.at(static_cast<int>((P.x0 + 80 * m) * k), static_cast<int>((P.y1 - 20 * m) * k)),
      {160, 160, 160}, 20))
      << "at t = 5 s the reward collected at 12 s is still there";
  // The searcher's square is at x = 10 + 80 * 20 / 40 = 50 m.
  EXPECT_TRUE(near_color(px(50, 47.3), {0, 0, 0}, 30));
  std::set<std::string> texts;
  for (const auto& t : f20.texts) texts.insert(t.text);
  EXPECT_TRUE(texts.count("t = 20 s  ·  1/2 rewards")) << "the clock";
  EXPECT_TRUE(texts.count("searcher"));
  EXPECT_FALSE(texts.count("reward collected")) << "an animation draws no collected rewards";
  // Non-destructive foraging consumes nothing: a visited reward stays, in the visited
  // colour, and the legend says so.
  RunData ndf = run;
  ndf.world.search.foraging = Foraging::NonDestructive;
  const Figure g = renderer_->top_frame(ndf, fo, 20);
  const Image gi = renderer_->rasterize(g, fo.dpi);
  EXPECT_TRUE(near_color(
      gi.at(static_cast<int>((P.x0 + 80 * m) * k), static_cast<int>((P.y1 - 20 * m) * k)),
      {0, 158, 115}))
      << "visited at 12 s: still there, visited";
  EXPECT_TRUE(std::any_of(g.texts.begin(), g.texts.end(),
                          [](const FigureText& t) { return t.text == "reward visited"; }));
}

TEST_F(RenderTest, AnAnimationFlagsEachClusterWhenItIsReached) {
  const RunData run = saved_run("paper_two_clusters", {"stop.max_time=4000"});
  ASSERT_EQ(run.clusters.size(), 2u);
  for (std::size_t c = 0; c < 2; ++c) {
    const double at = run.clusters[c].first_collection_time;
    ASSERT_TRUE(at > 0 && at < 4000) << "cluster " << c << " is reached in this run";
    const std::string flag = fmt::format("cluster {}: reached at {:.0f} s", c, at);
    auto has_flag = [&](double t) {
      const Figure f = renderer_->top_frame(run, renderer_->run_figure(), t);
      return std::any_of(f.texts.begin(), f.texts.end(),
                         [&](const FigureText& x) { return x.text == flag; });
    };
    EXPECT_FALSE(has_flag(at - 1)) << flag;
    EXPECT_TRUE(has_flag(at)) << flag;
  }
}

// Boxes of an ISO base media file, top level: (type, size).
std::vector<std::pair<std::string, std::uint64_t>> mp4_boxes(const std::string& bytes) {
  std::vector<std::pair<std::string, std::uint64_t>> out;
  std::size_t at = 0;
  while (at + 8 <= bytes.size()) {
    std::uint64_t size = 0;
    for (int i = 0; i < 4; ++i) size = size << 8 | static_cast<unsigned char>(bytes[at + i]);
    out.emplace_back(bytes.substr(at + 4, 4), size);
    if (size < 8) break;
    at += size;
  }
  return out;
}

std::string slurp_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

TEST_F(RenderTest, AnimationsAreWholeFilesOfTheFramesAsked) {
  const RunData run = tiny_run();
  const fs::path dir = fs::temp_directory_path() / fmt::format("levysim_anim_{}", ::getpid());
  fs::create_directories(dir);
  AnimationOptions o;
  o.width = 320, o.height = 180, o.duration = 0.5, o.fps = 24;
  o.path = (dir / "a.mp4").string();
  const AnimationResult res = renderer_->animate(run, o);
  EXPECT_EQ(res.frames, 12);  // 0.5 s at 24 frames per second
  // Frame i shows t = 40 i / 11 s and is shown at i / 24 s: 40 x 24 / 11 simulated s a second.
  EXPECT_DOUBLE_EQ(res.speedup, 40.0 * 24 / 11);
  // By speed-up: 40 s at 160x and 24 fps is 6 frame periods, 7 frames.
  AnimationOptions by = o;
  by.speedup = 160, by.path = (dir / "by.mp4").string();
  EXPECT_EQ(renderer_->animate(run, by).frames, 7);
  fs::remove(by.path);
  const std::string mp4 = slurp_file(o.path);
  const auto boxes = mp4_boxes(mp4);
  ASSERT_GE(boxes.size(), 3u);
  EXPECT_EQ(boxes[0].first, "ftyp");
  std::uint64_t total = 0;
  std::set<std::string> types;
  for (const auto& [type, size] : boxes) total += size, types.insert(type);
  EXPECT_EQ(total, mp4.size()) << "the boxes tile the file: it is complete";
  EXPECT_TRUE(types.count("moov") && types.count("mdat"));
  // The same run and options give the same bytes.
  renderer_->animate(run, o);
  EXPECT_EQ(slurp_file(o.path), mp4);
  // A GIF: the header, the logical screen size, and a trailer.
  o.path = (dir / "a.gif").string();
  renderer_->animate(run, o);
  const std::string gif = slurp_file(o.path);
  ASSERT_GT(gif.size(), 13u);
  EXPECT_EQ(gif.substr(0, 6), "GIF89a");
  EXPECT_EQ(static_cast<unsigned char>(gif[6]) | static_cast<unsigned char>(gif[7]) << 8, 320);
  EXPECT_EQ(static_cast<unsigned char>(gif[8]) | static_cast<unsigned char>(gif[9]) << 8, 180);
  EXPECT_EQ(gif.back(), '\x3b');
  // Stopped part-way, nothing is left: not the file, not a temporary.
  o.path = (dir / "stopped.mp4").string();
  const auto stopped =
      renderer_->animate(run, o, [](std::int64_t done, std::int64_t) { return done < 5; });
  EXPECT_TRUE(stopped.interrupted);
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir)) left.push_back(e.path().filename().string());
  std::sort(left.begin(), left.end());
  EXPECT_EQ(left, (std::vector<std::string>{"a.gif", "a.mp4"}));
  // Refused: an odd MP4 size, a name that is neither, a run with no trajectory.
  o.path = (dir / "odd.mp4").string(), o.width = 321;
  EXPECT_THROW(renderer_->animate(run, o), RenderError);
  o.width = 320, o.path = (dir / "a.avi").string();
  EXPECT_THROW(renderer_->animate(run, o), std::invalid_argument);
  RunData empty = run;
  empty.trajectory.clear();
  o.path = (dir / "empty.mp4").string();
  EXPECT_THROW(renderer_->animate(empty, o), RenderError);
  EXPECT_FALSE(fs::exists(dir / "odd.mp4") || fs::exists(dir / "empty.mp4"));
  fs::remove_all(dir);
}

TEST_F(RenderTest, The3DAnimationDrawsTheVehicleAtItsAttitude) {
  // A flown run: one leg along x at 2 m, the body rolled 30 degrees half-way.
  RunData run = tiny_run();
  run.world = load_world_text(
      "name: flown\ndimensions: 3\narena: {min: [0, 0, 0], max: [100, 100, 10]}\nstart: [10, "
      "50, 2]\nagent: {type: quadrotor}\nsearch: {detection_radius: 5}\n",
      "flown");
  run.trajectory = {{0, {10, 50, 2}, Mode::Forage}, {40, {90, 50, 2}, Mode::Forage}};
  const Eigen::Quaterniond level = Eigen::Quaterniond::Identity();
  const Eigen::Quaterniond rolled(Eigen::AngleAxisd(std::numbers::pi / 6, Vec3::UnitX()));
  run.attitude = {level, level};
  Camera cam;
  cam.azimuth_deg = -90, cam.elevation_deg = 60;
  const Image a = renderer_->perspective_at(run, cam, 800, 450, 20);
  run.attitude = {rolled, rolled};
  const Image b = renderer_->perspective_at(run, cam, 800, 450, 20);
  int differ = 0;
  for (int y = 0; y < 450; ++y)
    for (int x = 0; x < 800; ++x) differ += !near_color(a.at(x, y), b.at(x, y), 10);
  EXPECT_GT(differ, 50) << "the body turns with the attitude";
  EXPECT_LT(differ, 20000) << "and nothing else changes";
  // The whole run (t = +inf) is the static 3D view.
  RenderOptions ro;
  ro.width = 800, ro.height = 450, ro.camera = cam;
  Renderer r(ro);
  EXPECT_EQ(r.perspective_at(run, cam, 800, 450, kInf).rgba, r.perspective_view(run).rgba);
}

// A curves.csv as `levysim sweep --curves` writes it: two grid points, two clusters.
std::string ensemble_csv() {
  std::string c =
      "point,search.mu,t,n,rewards_mean,rewards_ci95,reached_0,reached_0_lo,reached_0_hi,"
      "reached_1,reached_1_lo,reached_1_hi\n";
  for (int p = 0; p < 2; ++p)
    for (int i = 0; i <= 20; ++i) {
      const double t = 100.0 * i, m = (p ? 30 : 40) * i, r0 = std::min(1.0, i / 10.0),
                   r1 = std::min(1.0, i / 15.0);
      c += fmt::format("{},{},{},20,{},{},{},{},{},{},{},{}\n", p, p ? 2.5 : 1.5, t, m, 0.1 * m, r0,
                       std::max(0.0, r0 - 0.2), std::min(1.0, r0 + 0.2), r1,
                       std::max(0.0, r1 - 0.2), std::min(1.0, r1 + 0.2));
    }
  return c;
}

TEST_F(RenderTest, EnsembleFiguresDrawBandsAndKeepTheirTextClear) {
  const std::string csv = ensemble_csv();
  for (const char* size : {"3.5x2.6in", "7x4in"}) {
    const FigureOptions fo = sized(size);
    for (const auto& [point, what] : std::vector<std::pair<long, std::string>>{
             {0, "rewards"}, {1, "arrivals"}, {-1, "rewards"}}) {
      const Figure f = renderer_->ensemble_figure(csv, point, what, fo);
      expect_no_overlaps(*renderer_, f, fmt::format("{} {} {}", size, point, what));
      const auto in_order = texts_of(f, "legend");
      const std::set<std::string> legend(in_order.begin(), in_order.end());
      if (what == "arrivals") {
        EXPECT_EQ(legend, (std::set<std::string>{"cluster 0", "cluster 1"}));
      }
      if (point < 0) {
        EXPECT_TRUE(legend.count("1.5") && legend.count("2.5")) << "points by value";
      }
      int bands = 0;
      for (const auto& p : f.paths) bands += p.band;
      EXPECT_EQ(bands, what == "arrivals" || point < 0 ? 2 : 1);
    }
  }
  // The band is translucent: where two overlap, both colours mix (neither hides the other).
  const FigureOptions fo = sized("7x4in");
  const Figure f = renderer_->ensemble_figure(csv, 0, "rewards", fo);
  const Image img = renderer_->rasterize(f, fo.dpi);
  const double k = fo.dpi / 72.0;
  // Inside the band, off the line: a light tint of the path blue over the background.
  const FigurePath* band = nullptr;
  for (const auto& p : f.paths)
    if (p.band) band = &p;
  ASSERT_NE(band, nullptr);
  const std::size_t m = band->points.size() / 2;
  const Pt up = band->points[m / 2], lo = band->points[band->points.size() - 1 - m / 2];
  const Rgba c =
      img.at(static_cast<int>(up.x * k), static_cast<int>((0.8 * up.y + 0.2 * lo.y) * k));
  EXPECT_TRUE(c.b > c.r + 20 && c.r > 150)
      << "a light blue tint: " << int(c.r) << "," << int(c.g) << "," << int(c.b);
  // Errors: a point that is not there, a figure that is neither, too many points at once.
  EXPECT_THROW(renderer_->ensemble_figure(csv, 7, "rewards", fo), RenderError);
  EXPECT_THROW(renderer_->ensemble_figure(csv, 0, "speed", fo), RenderError);
  std::string many = "point,search.mu,t,n,rewards_mean,rewards_ci95\n";
  for (int p = 0; p < 7; ++p) many += fmt::format("{},{},0,5,0,0\n{},{},10,5,3,1\n", p, p, p, p);
  EXPECT_THROW(renderer_->ensemble_figure(many, -1, "rewards", fo), RenderError);
  EXPECT_NO_THROW(renderer_->ensemble_figure(many, 6, "rewards", fo));
  EXPECT_THROW(renderer_->ensemble_figure(many, 6, "arrivals", fo), RenderError) << "no clusters";
}

TEST(FigureSize, ParsesUnitsAndRefusesNonsense) {
  EXPECT_DOUBLE_EQ(parse_figsize("3.5x2.6in").width_pt, 252);
  EXPECT_NEAR(parse_figsize("89x66mm").width_pt, 252.283, 1e-3);
  EXPECT_DOUBLE_EQ(parse_figsize("252x187pt").height_pt, 187);
  for (const char* bad : {"3.5x2.6", "3.5in", "ax2in", "0.5x0.5in", "50x50in", "3.5x2.6 in"})
    EXPECT_THROW(parse_figsize(bad), std::invalid_argument) << bad;
}

}  // namespace
}  // namespace levysim

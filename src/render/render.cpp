#include "levysim/render/render.hpp"

#include "levysim/io/csv.hpp"
#include "levysim/render/figure.hpp"
#include "levysim/render/video.hpp"

#define GL_GLEXT_PROTOTYPES
#include <GL/gl.h>
#include <GL/glext.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>
#include <optional>
#include <tuple>

namespace levysim {
namespace {

struct Palette {
  Rgba background, arena, grid, frame, text, muted;
  Rgba forage, collect, remaining, collected, start, end, detection;
  Rgba obstacle = {0, 0, 0};  // set by palette()
};

Palette palette_colours(Theme t);
Palette palette(Theme t) {
  // Obstacles: a slate grey, darker than a remaining reward's (light) or lighter than the
  // arena (dark), so rewards beside a wall still show.
  Palette p = palette_colours(t);
  p.obstacle = t == Theme::Dark ? Rgba{78, 84, 98} : Rgba{120, 126, 140};
  return p;
}
// Terrain: a warm earth tone, lighter the higher (u in [0, 1] from the lowest height to
// the highest), kept apart from the obstacles' slate and the paths' blue and vermillion.
Rgba terrain_colour(const Palette& p, double u) {
  const bool dark = p.background.r < 128;
  const Rgba lo = dark ? Rgba{70, 62, 48} : Rgba{176, 160, 128},
             hi = dark ? Rgba{140, 128, 100} : Rgba{226, 214, 186};
  auto mix = [&](std::uint8_t a, std::uint8_t b) {
    return static_cast<std::uint8_t>(std::lround(a + (b - a) * std::clamp(u, 0.0, 1.0)));
  };
  return {mix(lo.r, hi.r), mix(lo.g, hi.g), mix(lo.b, hi.b), 255};
}
Palette palette_colours(Theme t) {
  // A colour means one thing: blue the Lévy (mode A) path, vermillion the mode B path,
  // bluish green a collected reward, grey a remaining one; markers (start, end, the
  // detection circle) in the text colour; clusters in cluster_color's, which none of
  // these use (Okabe and Ito's colour-blind-safe set throughout).
  if (t == Theme::Dark)
    return {{17, 19, 24},    {26, 29, 36},    {52, 57, 68},   {120, 126, 138}, {230, 230, 230},
            {150, 155, 165}, {86, 180, 233},  {255, 128, 64}, {138, 143, 152}, {0, 200, 150},
            {235, 235, 235}, {255, 255, 255}, {235, 235, 235}};
  return {{255, 255, 255}, {247, 247, 247}, {222, 222, 222}, {90, 90, 90},    {30, 30, 30},
          {110, 110, 110}, {0, 114, 178},   {213, 94, 0},    {160, 160, 160}, {0, 158, 115},
          {30, 30, 30},    {0, 0, 0},       {40, 40, 40}};
}

// Cluster outlines and arrivals: orange, reddish purple, yellow (Okabe-Ito), then brown,
// pink and grey; none is a path's, a reward's or a marker's colour.
Rgba cluster_color(std::size_t k) {
  static const Rgba c[] = {{230, 159, 0}, {204, 121, 167}, {240, 228, 66},
                           {140, 86, 75}, {227, 119, 194}, {127, 127, 127}};
  return c[k % std::size(c)];
}

// Team members' paths: blue, vermillion and bluish green (Okabe-Ito), then sky blue,
// dark red, teal, navy and olive; none is a cluster outline's colour.
Rgba member_color(std::int32_t k) {
  static const Rgba c[] = {{0, 114, 178}, {213, 94, 0},  {0, 158, 115}, {86, 180, 233},
                           {153, 27, 30}, {0, 128, 128}, {40, 40, 120}, {128, 128, 0}};
  return c[static_cast<std::size_t>(k) % std::size(c)];
}

// Viridis, piecewise linear through five of its stops.
Rgba viridis(double u) {
  static const double s[5][3] = {
      {68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  u = std::clamp(u, 0.0, 1.0) * 4;
  const int i = std::min(3, static_cast<int>(u));
  const double f = u - i;
  auto mix = [&](int k) {
    return static_cast<std::uint8_t>(std::lround(s[i][k] * (1 - f) + s[i + 1][k] * f));
  };
  return {mix(0), mix(1), mix(2), 255};
}

// Ticks at 1, 2 or 5 times a power of ten, about `count` of them over [lo, hi].
std::vector<double> nice_ticks(double lo, double hi, int count) {
  const double raw = (hi - lo) / std::max(1, count);
  if (!(raw > 0) || !std::isfinite(raw)) return {lo};
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  const double f = raw / mag;
  const double step = (f < 1.5 ? 1 : f < 3.5 ? 2 : f < 7.5 ? 5 : 10) * mag;
  std::vector<double> t;
  for (double v = std::ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step)
    t.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  return t;
}

std::string tick_label(double v) {
  return fmt::format("{:g}", v);
}

// Vertices and colours for one GL draw call.
struct Batch {
  std::vector<float> xyz;
  std::vector<std::uint8_t> rgba;
  void add(double x, double y, double z, Rgba c) {
    xyz.insert(xyz.end(), {static_cast<float>(x), static_cast<float>(y), static_cast<float>(z)});
    rgba.insert(rgba.end(), {c.r, c.g, c.b, c.a});
  }
  void line(double x0, double y0, double x1, double y1, Rgba c, double z = 0) {
    add(x0, y0, z, c);
    add(x1, y1, z, c);
  }
  void draw(GLenum mode) const {
    if (xyz.empty()) return;
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_COLOR_ARRAY);
    glVertexPointer(3, GL_FLOAT, 0, xyz.data());
    glColorPointer(4, GL_UNSIGNED_BYTE, 0, rgba.data());
    glDrawArrays(mode, 0, static_cast<GLsizei>(xyz.size() / 3));
  }
  // Several GL_LINE_STRIPs from one array.
  void draw_strips(const std::vector<GLint>& first, const std::vector<GLsizei>& count) const {
    if (xyz.empty()) return;
    glEnableClientState(GL_VERTEX_ARRAY);
    glEnableClientState(GL_COLOR_ARRAY);
    glVertexPointer(3, GL_FLOAT, 0, xyz.data());
    glColorPointer(4, GL_UNSIGNED_BYTE, 0, rgba.data());
    glMultiDrawArrays(GL_LINE_STRIP, first.data(), count.data(),
                      static_cast<GLsizei>(first.size()));
  }
  void clear() {
    xyz.clear();
    rgba.clear();
  }
};

void disc(Batch& tri, double x, double y, double r, Rgba c, double z = 0) {
  constexpr int n = 10;
  for (int i = 0; i < n; ++i) {
    const double a0 = 2 * std::numbers::pi * i / n, a1 = 2 * std::numbers::pi * (i + 1) / n;
    tri.add(x, y, z, c);
    tri.add(x + r * std::cos(a0), y + r * std::sin(a0), z, c);
    tri.add(x + r * std::cos(a1), y + r * std::sin(a1), z, c);
  }
}

// A segment as a quad with square caps: full coverage however short it is (GL lines
// shorter than a pixel can vanish under the diamond-exit rule).
void thick_line(Batch& tri, double x0, double y0, double x1, double y1, double width, Rgba c) {
  double dx = x1 - x0, dy = y1 - y0;
  const double len = std::hypot(dx, dy);
  if (len > 0)
    dx /= len, dy /= len;
  else
    dx = 1, dy = 0;
  const double h = width / 2;
  const double ax = x0 - dx * h, ay = y0 - dy * h, bx = x1 + dx * h, by = y1 + dy * h;
  const double nx = -dy * h, ny = dx * h;
  tri.add(ax + nx, ay + ny, 0, c), tri.add(bx + nx, by + ny, 0, c), tri.add(bx - nx, by - ny, 0, c);
  tri.add(ax + nx, ay + ny, 0, c), tri.add(bx - nx, by - ny, 0, c), tri.add(ax - nx, ay - ny, 0, c);
}

void circle(Batch& lines, double x, double y, double r, Rgba c, bool dashed = false) {
  const int n = std::clamp(static_cast<int>(r * 0.8), 48, 720);
  for (int i = 0; i < n; ++i) {
    if (dashed && (i / 3) % 2) continue;
    const double a0 = 2 * std::numbers::pi * i / n, a1 = 2 * std::numbers::pi * (i + 1) / n;
    lines.line(x + r * std::cos(a0), y + r * std::sin(a0), x + r * std::cos(a1),
               y + r * std::sin(a1), c);
  }
}

// Orthographic pixel coordinates, y down: the same frame the text is drawn in.
void pixel_projection(int w, int h) {
  glMatrixMode(GL_PROJECTION);
  glLoadIdentity();
  glOrtho(0, w, h, 0, -1, 1);
  glMatrixMode(GL_MODELVIEW);
  glLoadIdentity();
}

void clear(Rgba c) {
  glClearColor(c.r / 255.f, c.g / 255.f, c.b / 255.f, 1.f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

// A periodic wrap: two vertices at the same time on opposite edges.
// Or the step from one team member's rows to the next's (run_io groups them by member).
bool is_wrap(const TrajectoryPoint& a, const TrajectoryPoint& b) {
  return a.agent != b.agent || (a.t == b.t && a.p != b.p);
}

// A team's paths are coloured by member (mode A and B alike); a single searcher's by mode.
Rgba trajectory_color(const TrajectoryPoint& v, const Palette& pal, ColorBy by, double t_end,
                      bool team = false) {
  if (by == ColorBy::Time) return viridis(t_end > 0 ? v.t / t_end : 0);
  if (team) return member_color(v.agent);
  return v.mode == Mode::Forage ? pal.forage : pal.collect;
}

// Members in a run's trajectory (1 for a single searcher).
int team_size(const RunData& r) {
  return r.trajectory.empty() ? 1 : r.trajectory.back().agent + 1;
}

// Each member's last row (where it ended), in member order.
std::vector<const TrajectoryPoint*> member_ends(const RunData& r) {
  std::vector<const TrajectoryPoint*> out;
  for (std::size_t i = 0; i < r.trajectory.size(); ++i)
    if (i + 1 == r.trajectory.size() || r.trajectory[i + 1].agent != r.trajectory[i].agent)
      out.push_back(&r.trajectory[i]);
  return out;
}

// Each member's first row (its start), in member order.
std::vector<Vec3> member_starts(const RunData& r) {
  std::vector<Vec3> out;
  for (std::size_t i = 0; i < r.trajectory.size(); ++i)
    if (i == 0 || r.trajectory[i - 1].agent != r.trajectory[i].agent)
      out.push_back(r.trajectory[i].p);
  if (out.empty()) out.push_back(r.world.start);
  return out;
}

std::string title_of(const RunData& r) {
  const auto& s = r.world.search;
  std::string policy = to_string(s.policy);
  if (s.policy == Policy::Levy) policy = fmt::format("Lévy μ = {:g}", s.mu);
  return fmt::format("{}  ·  seed {}  ·  {}  ·  {}D", r.world.name, r.seed, policy,
                     r.world.dimensions);
}

std::string subtitle_of(const RunData& r) {
  return fmt::format("{} at t = {:.0f} s  ·  {}/{} rewards  ·  {:.0f} m travelled  ·  r_d = {:g} m",
                     r.status, r.time, r.rewards_collected, r.rewards_total, r.distance,
                     r.world.search.detection_radius);
}

struct LegendItem {
  enum Kind { Line, Dot, Ring, Square } kind;
  Rgba color;
  std::string label;
};

}  // namespace

Renderer::Renderer(const RenderOptions& o) : opt_(o) {
  if (o.width < 200 || o.height < 150 || o.width > 16384 || o.height > 16384)
    throw RenderError(fmt::format("image size {}x{} is out of range (200x150 to 16384x16384)",
                                  o.width, o.height));
  gl_ = make_osmesa_context();
  font_ = std::make_unique<Font>(o.font);
}

Renderer::~Renderer() = default;

namespace {

// Legend panel at (x, y) downwards; s scales it with the image (1 at 1600 px wide).
void draw_legend_geometry(const std::vector<LegendItem>& items, double x, double y, Batch& lines,
                          Batch& tris, double s = 1) {
  for (std::size_t i = 0; i < items.size(); ++i) {
    const double cy = y + 34.0 * s * static_cast<double>(i);
    const auto& it = items[i];
    switch (it.kind) {
      case LegendItem::Line:
        thick_line(tris, x, cy, x + 36 * s, cy, 3 * s, it.color);
        break;
      case LegendItem::Dot:
        disc(tris, x + 18 * s, cy, 5 * s, it.color);
        break;
      case LegendItem::Ring:
        circle(lines, x + 18 * s, cy, 10 * s, it.color);
        break;
      case LegendItem::Square:
        thick_line(tris, x + 18 * s, cy, x + 18 * s, cy, 12 * s, it.color);  // a 12 px square
        break;
    }
  }
}

bool collected_by_end(const RunData& r, std::size_t i);

// The 3D view's legend: exactly what it draws (no cluster outlines, no detection ring).
std::vector<LegendItem> legend_items(const RunData& r, const Palette& pal, ColorBy by) {
  std::vector<LegendItem> items;
  const int team = team_size(r);
  if (by == ColorBy::Mode && team > 1) {
    for (int k = 0; k < std::min(team, 8); ++k)
      items.push_back({LegendItem::Line, member_color(k),
                       team > 8 && k == 7
                           ? fmt::format("members 7 to {} (colours repeat)", team - 1)
                           : fmt::format("member {}", k)});
  } else if (by == ColorBy::Mode) {
    items.push_back({LegendItem::Line, pal.forage, "Lévy flight (mode A)"});
    items.push_back({LegendItem::Line, pal.collect, "collection (mode B)"});
  }
  bool left = false, got = false;
  for (std::size_t i = 0; i < r.rewards.size(); ++i) (collected_by_end(r, i) ? got : left) = true;
  if (left) items.push_back({LegendItem::Dot, pal.remaining, "reward left"});
  if (got) items.push_back({LegendItem::Dot, pal.collected, "reward collected"});
  if (!r.world.obstacles.empty())
    items.push_back({LegendItem::Square, pal.obstacle,
                     r.world.obstacles.size() == 1 ? "obstacle" : "obstacles"});
  if (r.world.terrain) items.push_back({LegendItem::Square, terrain_colour(pal, 0.5), "terrain"});
  items.push_back({LegendItem::Dot, pal.start, team > 1 ? "starts" : "start"});
  if (!r.trajectory.empty())
    items.push_back({LegendItem::Square, pal.end, team > 1 ? "ends" : "end"});
  return items;
}

bool collected_by_end(const RunData& r, std::size_t i) {
  return i < r.collected_time.size() && !std::isnan(r.collected_time[i]);
}

}  // namespace

Image Renderer::top_view(const RunData& r) {
  return rasterize(top_figure(r, run_figure()), opt_.figure.dpi);
}

namespace {

// Column-major 4x4 matrices for glLoadMatrixd.
using Mat4 = std::array<double, 16>;

Mat4 perspective(double fov_deg, double aspect, double n, double f) {
  const double t = 1.0 / std::tan(fov_deg * std::numbers::pi / 360.0);
  return {t / aspect,          0, 0, 0, 0, t, 0, 0, 0, 0, (f + n) / (n - f), -1, 0, 0,
          2 * f * n / (n - f), 0};
}

Mat4 look_at(const Vec3& eye, const Vec3& target, const Vec3& up) {
  const Vec3 f = (target - eye).normalized();
  const Vec3 s = f.cross(up).normalized();
  const Vec3 u = s.cross(f);
  return {s.x(), u.x(), -f.x(), 0, s.y(),       u.y(),       -f.y(),     0,
          s.z(), u.z(), -f.z(), 0, -s.dot(eye), -u.dot(eye), f.dot(eye), 1};
}

// Projects a world point to pixel coordinates (y down) with matrices P and V.
Eigen::Vector3d project(const Mat4& P, const Mat4& V, const Vec3& p, int w, int h) {
  const Eigen::Map<const Eigen::Matrix4d> Pm(P.data()), Vm(V.data());
  const Eigen::Vector4d c = Pm * Vm * Eigen::Vector4d(p.x(), p.y(), p.z(), 1.0);
  return {(c.x() / c.w() + 1) / 2 * w, (1 - c.y() / c.w()) / 2 * h, c.w()};
}

}  // namespace

namespace {

// Where the searcher is at time t: between the trajectory's rows around t (the row it is
// flying to gives the mode). `row` is that row's index (trajectory.size() past the end).
struct Whereabouts {
  Vec3 p;
  Mode mode = Mode::Forage;
  std::size_t row = 0;
  double frac = 0;  // along the segment from row - 1 to row
};

Whereabouts where_at(const RunData& r, double t) {
  const auto& tr = r.trajectory;
  const auto it = std::upper_bound(tr.begin(), tr.end(), t,
                                   [](double v, const TrajectoryPoint& q) { return v < q.t; });
  const auto i = static_cast<std::size_t>(it - tr.begin());
  if (i == 0) return {tr.front().p, tr.front().mode, 0, 0};
  if (i == tr.size()) return {tr.back().p, tr.back().mode, i, 0};
  const auto &u = tr[i - 1], &v = tr[i];
  const double f = (t - u.t) / (v.t - u.t);  // v.t > t >= u.t
  return {u.p + f * (v.p - u.p), v.mode, i, f};
}

}  // namespace

Image Renderer::perspective_view(const RunData& r) {
  return perspective_at(r, opt_.camera, opt_.width, opt_.height, kInf);
}

Image Renderer::perspective_at(const RunData& r, const Camera& cam, int W, int H, double t_now) {
  const bool animated = t_now < kInf;
  const bool destructive = r.world.search.foraging == Foraging::Destructive;
  const double s = W / 1600.0;
  const Palette pal = palette(opt_.theme);
  const auto& a = r.world.arena;
  const bool is3d = r.world.dimensions == 3;
  const Vec3 lo(a.min.x(), a.min.y(), is3d ? a.min.z() : 0.0),
      hi(a.max.x(), a.max.y(), is3d ? a.max.z() : 0.0);
  const Vec3 centre = (lo + hi) / 2;
  const double radius = (hi - lo).norm() / 2;
  const double dist = cam.distance > 0
                          ? cam.distance
                          : radius / std::sin(cam.fov_deg * std::numbers::pi / 360.0) * 1.05;
  const double az = cam.azimuth_deg * std::numbers::pi / 180,
               el = cam.elevation_deg * std::numbers::pi / 180;
  const Vec3 eye =
      centre + dist * Vec3(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az), std::sin(el));
  const Mat4 P = perspective(cam.fov_deg, static_cast<double>(W) / H,
                             std::max(dist - 2 * radius, dist * 0.01), dist + 2 * radius);
  const Mat4 V = look_at(eye, centre, Vec3::UnitZ());

  gl_->begin(W, H, opt_.antialias ? 4 : 1);
  clear(pal.background);
  glMatrixMode(GL_PROJECTION);
  glLoadMatrixd(P.data());
  glMatrixMode(GL_MODELVIEW);
  glLoadMatrixd(V.data());
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LEQUAL);
  glDisable(GL_BLEND);

  Batch lines, pts;
  // Ground grid at the floor of the arena, and the arena box.
  const double floor_z = lo.z();
  // The floor grid at the labelled ticks (below), so each label names a grid line.
  for (double v : nice_ticks(lo.x(), hi.x(), 6))
    lines.add(v, lo.y(), floor_z, pal.grid), lines.add(v, hi.y(), floor_z, pal.grid);
  for (double v : nice_ticks(lo.y(), hi.y(), 6))
    lines.add(lo.x(), v, floor_z, pal.grid), lines.add(hi.x(), v, floor_z, pal.grid);
  glLineWidth(static_cast<float>(1.0 * s));
  lines.draw(GL_LINES);
  lines.clear();
  if (is3d) {
    for (int e = 0; e < 12; ++e) {
      // The 12 edges of the box: pairs of corners differing in one axis.
      const int axis = e / 4, k = e % 4;
      Vec3 p0 = lo, p1 = lo;
      const int o1 = (axis + 1) % 3, o2 = (axis + 2) % 3;
      p0[o1] = p1[o1] = (k & 1) ? hi[o1] : lo[o1];
      p0[o2] = p1[o2] = (k & 2) ? hi[o2] : lo[o2];
      p1[axis] = hi[axis];
      lines.add(p0.x(), p0.y(), p0.z(), pal.frame), lines.add(p1.x(), p1.y(), p1.z(), pal.frame);
    }
  } else {
    const Vec3 c[4] = {
        {lo.x(), lo.y(), 0}, {hi.x(), lo.y(), 0}, {hi.x(), hi.y(), 0}, {lo.x(), hi.y(), 0}};
    for (int i = 0; i < 4; ++i)
      lines.add(c[i].x(), c[i].y(), 0, pal.frame),
          lines.add(c[(i + 1) % 4].x(), c[(i + 1) % 4].y(), 0, pal.frame);
  }
  lines.draw(GL_LINES);
  lines.clear();

  // Obstacles: shaded solids in 3D (each face lit by its normal against a fixed light
  // from above, so faces read apart without GL lighting), footprints on the plane in 2D.
  if (r.world.has_obstacles()) {
    Batch solid;
    const Vec3 light = Vec3(0.35, 0.25, 0.9).normalized();
    auto shade = [&](const Vec3& n) {
      const double k = is3d ? 0.55 + 0.45 * std::max(0.0, n.dot(light)) : 1.0;
      auto ch = [&](std::uint8_t v) { return static_cast<std::uint8_t>(std::lround(v * k)); };
      return Rgba{ch(pal.obstacle.r), ch(pal.obstacle.g), ch(pal.obstacle.b), 255};
    };
    auto quad = [&](const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, const Vec3& n) {
      const Rgba col = shade(n);
      for (const Vec3* p : {&a, &b, &c, &a, &c, &d}) solid.add(p->x(), p->y(), p->z(), col);
    };
    for (const auto& o : r.world.obstacles) {
      if (o.kind == Obstacle::Kind::Box) {
        const double cs = std::cos(o.yaw), sn = std::sin(o.yaw);
        const Vec3 ux(cs, sn, 0), uy(-sn, cs, 0), uz(0, 0, 1);
        const Vec3 hx = ux * (o.size.x() / 2), hy = uy * (o.size.y() / 2),
                   hz = uz * (is3d ? o.size.z() / 2 : 0.0);
        const Vec3 c = is3d ? o.center : Vec3(o.center.x(), o.center.y(), 0);
        if (!is3d) {
          quad(c - hx - hy, c + hx - hy, c + hx + hy, c - hx + hy, uz);
          continue;
        }
        // The six faces, each as (centre offset, two half edges, outward normal).
        for (const auto& [f, e1, e2] : {std::tuple{hz, hx, hy}, std::tuple{Vec3(-hz), hy, hx},
                                        std::tuple{hx, hy, hz}, std::tuple{Vec3(-hx), hz, hy},
                                        std::tuple{hy, hz, hx}, std::tuple{Vec3(-hy), hx, hz}}) {
          const Vec3 m = c + f;
          quad(m - e1 - e2, m + e1 - e2, m + e1 + e2, m - e1 + e2, f.normalized());
        }
      } else {
        constexpr int n = 32;
        const double z0 = is3d ? o.base : 0.0, z1 = is3d ? o.base + o.height : 0.0;
        for (int k = 0; k < n; ++k) {
          const double a0 = 2 * std::numbers::pi * k / n, a1 = 2 * std::numbers::pi * (k + 1) / n;
          const Vec3 d0(std::cos(a0), std::sin(a0), 0), d1(std::cos(a1), std::sin(a1), 0);
          const Vec3 c0(o.center.x(), o.center.y(), z0), c1(o.center.x(), o.center.y(), z1);
          const Vec3 p0 = c0 + o.radius * d0, p1 = c0 + o.radius * d1;
          if (is3d) quad(p0, p1, p1 + (c1 - c0), p0 + (c1 - c0), (d0 + d1).normalized());
          const Rgba top = shade(Vec3::UnitZ());
          for (const Vec3& p : {c1, Vec3(c1 + o.radius * d0), Vec3(c1 + o.radius * d1)})
            solid.add(p.x(), p.y(), p.z(), top);
        }
      }
    }
    // Terrain: each triangle of the ground, lit by its normal, tinted by its height.
    if (r.world.terrain) {
      const auto prisms = terrain_prisms(*r.world.terrain, 0.0);
      const auto [lo, hi] =
          std::minmax_element(r.world.terrain->heights.begin(), r.world.terrain->heights.end());
      for (const auto& o : prisms) {
        const Vec3 n =
            (o.corners[1] - o.corners[0]).cross(o.corners[2] - o.corners[0]).normalized();
        const double mid = (o.corners[0].z() + o.corners[1].z() + o.corners[2].z()) / 3;
        const Rgba base = terrain_colour(pal, *hi > *lo ? (mid - *lo) / (*hi - *lo) : 0.5);
        const double k = 0.55 + 0.45 * std::max(0.0, n.dot(light));
        auto ch = [&](std::uint8_t v) { return static_cast<std::uint8_t>(std::lround(v * k)); };
        const Rgba col{ch(base.r), ch(base.g), ch(base.b), 255};
        for (const auto& v : o.corners) solid.add(v.x(), v.y(), v.z(), col);
      }
    }
    solid.draw(GL_TRIANGLES);
  }

  for (std::size_t i = 0; i < r.rewards.size(); ++i) {
    const auto& p = r.rewards[i].position;
    const bool got = collected_by_end(r, i);
    // An animation draws rewards until collected; non-destructive ones stay, visited.
    const bool by_now = got && (!animated || r.collected_time[i] <= t_now);
    if (animated && by_now && destructive) continue;
    pts.add(p.x(), p.y(), p.z(), by_now ? pal.collected : pal.remaining);
  }
  glPointSize(static_cast<float>(3.0 * s));
  pts.draw(GL_POINTS);
  pts.clear();

  const double t_end = r.trajectory.empty() ? 0 : r.trajectory.back().t;
  const bool team = team_size(r) > 1;
  // An animation draws the path up to t_now, and its last piece up to the searcher.
  const Whereabouts now =
      r.trajectory.empty() ? Whereabouts{r.world.start} : where_at(r, animated ? t_now : t_end);
  const std::size_t rows = animated ? std::min(now.row, r.trajectory.size()) : r.trajectory.size();
  for (std::size_t i = 1; i < rows; ++i) {
    const auto &u = r.trajectory[i - 1], &v = r.trajectory[i];
    if (is_wrap(u, v)) continue;
    const Rgba c = trajectory_color(v, pal, opt_.color_by, t_end, team);
    lines.add(u.p.x(), u.p.y(), u.p.z(), c), lines.add(v.p.x(), v.p.y(), v.p.z(), c);
  }
  if (animated && now.row > 0 && now.row < r.trajectory.size()) {
    const auto& u = r.trajectory[now.row - 1];
    const Rgba c = trajectory_color(r.trajectory[now.row], pal, opt_.color_by, t_end);
    lines.add(u.p.x(), u.p.y(), u.p.z(), c), lines.add(now.p.x(), now.p.y(), now.p.z(), c);
  }
  glLineWidth(static_cast<float>(1.5 * s));
  lines.draw(GL_LINES);
  lines.clear();
  for (const Vec3& p : member_starts(r)) pts.add(p.x(), p.y(), p.z(), pal.start);
  // A flown vehicle in an animation: its body, arms and rotors at the logged attitude
  // (slerped between rows), drawn `body_scale` times its size so that it shows.
  const bool body = animated && !r.attitude.empty() && r.attitude.size() == r.trajectory.size();
  const double arm_drawn = 0.03 * (hi - lo).head<2>().maxCoeff();
  const double body_scale = arm_drawn / std::max(r.world.agent.vehicle.arm, 1e-6);
  if (!r.trajectory.empty() && !body) {
    if (team)
      for (const auto* e : member_ends(r)) pts.add(e->p.x(), e->p.y(), e->p.z(), pal.end);
    else
      pts.add(now.p.x(), now.p.y(), now.p.z(), pal.end);
  }
  glPointSize(static_cast<float>(14.0 * s));
  pts.draw(GL_POINTS);
  if (body) {
    const std::size_t i = std::min(now.row, r.attitude.size() - 1);
    const Eigen::Quaterniond q = i > 0 && now.row < r.attitude.size()
                                     ? r.attitude[i - 1].slerp(now.frac, r.attitude[i])
                                     : r.attitude[i];
    const Eigen::Matrix3d R = q.toRotationMatrix();
    lines.clear();
    // Rotors 0 front-left, 1 rear-left, 2 rear-right, 3 front-right, at 45 degrees off
    // the body's x axis; the front pair drawn in the text colour, the rear pair muted.
    for (int k = 0; k < 4; ++k) {
      const double ang = std::numbers::pi / 4 + std::numbers::pi / 2 * k;
      const Vec3 tip = now.p + R * Vec3(std::cos(ang), std::sin(ang), 0) * arm_drawn;
      const Rgba c = (k == 0 || k == 3) ? pal.end : pal.muted;
      lines.add(now.p.x(), now.p.y(), now.p.z(), c), lines.add(tip.x(), tip.y(), tip.z(), c);
      for (int j = 0; j < 16; ++j) {
        const double a0 = 2 * std::numbers::pi * j / 16, a1 = 2 * std::numbers::pi * (j + 1) / 16;
        const Vec3 p0 = tip + R * Vec3(std::cos(a0), std::sin(a0), 0) * (0.45 * arm_drawn);
        const Vec3 p1 = tip + R * Vec3(std::cos(a1), std::sin(a1), 0) * (0.45 * arm_drawn);
        lines.add(p0.x(), p0.y(), p0.z(), c), lines.add(p1.x(), p1.y(), p1.z(), c);
      }
    }
    const Vec3 up = now.p + R * Vec3(0, 0, 0.6 * arm_drawn);  // the thrust axis
    lines.add(now.p.x(), now.p.y(), now.p.z(), pal.muted),
        lines.add(up.x(), up.y(), up.z(), pal.muted);
    glLineWidth(static_cast<float>(2.5 * s));
    lines.draw(GL_LINES);
    lines.clear();
  }
  glDisable(GL_DEPTH_TEST);
  auto items = legend_items(r, pal, opt_.color_by);
  if (animated) {
    // Rewards are drawn until collected; the marker is where the searcher is now.
    std::erase_if(items, [](const LegendItem& it) {
      return it.label == "reward collected" || it.label == "reward left";
    });
    if (!r.rewards.empty()) {
      const auto at = items.begin() + (opt_.color_by == ColorBy::Mode ? 2 : 0);
      if (destructive)
        items.insert(at, {LegendItem::Dot, pal.remaining, "reward"});
      else
        items.insert(at, {{LegendItem::Dot, pal.remaining, "reward"},
                          {LegendItem::Dot, pal.collected, "reward visited"}});
    }
    if (body)
      std::erase_if(items, [](const LegendItem& it) { return it.label == "end"; }),
          items.push_back(
              {LegendItem::Line, pal.end, fmt::format("quadrotor (drawn ×{:.0f})", body_scale)});
    else
      for (auto& it : items)
        if (it.label == "end") it.label = "searcher";
  }
  const double lgx = W - 300 * s, lgy = 136 * s;
  pixel_projection(W, H);
  lines.clear();
  Batch tris;
  draw_legend_geometry(items, lgx, lgy, lines, tris, s);
  glLineWidth(1.0f);
  lines.draw(GL_LINES);
  tris.draw(GL_TRIANGLES);

  Image img;
  img.width = W, img.height = H;
  img.rgba = gl_->end();
  const int fs = static_cast<int>(std::lround(20 * s));
  // Every text's box (px), so that no tick label is drawn over another text: the fixed
  // texts and axis names are placed first, then each tick label only where it is clear.
  view3d_text_boxes_.clear();
  auto text = [&](double x, double y, const std::string& t, int size, Rgba c, Align al,
                  bool required) {
    const double w = text_width_pt(*font_, t, size);
    const double x0 = al == Align::Center ? x - w / 2 : al == Align::Right ? x - w : x;
    const Box b{x0, y - 0.76 * size, x0 + w, y + 0.24 * size};
    const Box pad{b.x0 - 2, b.y0 - 2, b.x1 + 2, b.y1 + 2};
    if (!required) {
      if (b.x0 < 0 || b.y0 < 0 || b.x1 > W || b.y1 > H) return;
      for (const Box& o : view3d_text_boxes_)
        if (pad.intersects(o)) return;
    }
    view3d_text_boxes_.push_back(b);
    font_->draw(img, x, y, t, size, c, al);
  };
  text(40 * s, 44 * s, title_of(r), static_cast<int>(30 * s), pal.text, Align::Left, true);
  text(40 * s, 78 * s, subtitle_of(r), fs, pal.muted, Align::Left, true);
  for (std::size_t i = 0; i < items.size(); ++i)
    text(lgx + 48 * s, lgy + 34.0 * s * static_cast<double>(i) + 7 * s, items[i].label, fs,
         pal.text, Align::Left, true);
  if (animated) {
    // The clock and the rewards so far, and each cluster as it is reached, under the title.
    std::int64_t got = 0;
    for (std::size_t i = 0; i < r.rewards.size(); ++i)
      got += collected_by_end(r, i) && r.collected_time[i] <= t_now;
    text(40 * s, 118 * s,
         fmt::format("t = {:.0f} s  ·  {}/{} rewards", t_now, got, r.rewards_total),
         static_cast<int>(26 * s), pal.text, Align::Left, true);
    double y = 152 * s;
    for (std::size_t c = 0; c < r.clusters.size(); ++c)
      if (r.clusters[c].first_collection_time <= t_now) {
        text(40 * s, y,
             fmt::format("cluster {} reached at {:.0f} s", c, r.clusters[c].first_collection_time),
             fs, cluster_color(c), Align::Left, true);
        y += 28 * s;
      }
  }
  text(40 * s, H - 30 * s,
       fmt::format("camera: azimuth {:.4g}°, elevation {:.4g}°, distance {:.0f} m", cam.azimuth_deg,
                   cam.elevation_deg, dist),
       fs, pal.muted, Align::Left, true);
  // Labelled axes with ticks, on the box edges nearest the camera: x and y along the floor
  // edges through the floor corner nearest the eye, z up the vertical edge at the floor
  // corner drawn leftmost. Tick marks point away from the box; labels sit beyond them.
  {
    const Vec3 near_corner(eye.x() > centre.x() ? hi.x() : lo.x(),
                           eye.y() > centre.y() ? hi.y() : lo.y(), lo.z());
    const double span = (hi - lo).maxCoeff(), tick = 0.025 * span;
    struct Label {
      Vec3 p;
      std::string text;
      bool name;
    };
    std::vector<Label> labels;
    for (int axis = 0; axis < 2; ++axis) {
      const int other = 1 - axis;
      Vec3 out = Vec3::Zero();  // away from the box, along the other floor axis
      out[other] = near_corner[other] > centre[other] ? 1 : -1;
      for (double v : nice_ticks(lo[axis], hi[axis], 6)) {
        Vec3 p = near_corner;
        p[axis] = v;
        labels.push_back({p + out * (3 * tick), tick_label(v), false});
      }
      Vec3 mid = near_corner;
      mid[axis] = centre[axis];
      labels.push_back({mid + out * (9 * tick), fmt::format("{} (m)", "xy"[axis]), true});
    }
    if (is3d) {
      // The floor corner drawn leftmost carries the z axis.
      Vec3 best = lo;
      double left = kInf;
      for (int k = 0; k < 4; ++k) {
        const Vec3 c((k & 1) ? hi.x() : lo.x(), (k & 2) ? hi.y() : lo.y(), lo.z());
        const double x = project(P, V, c, W, H).x();
        if (x < left) left = x, best = c;
      }
      Vec3 out(best.x() > centre.x() ? 1 : -1, best.y() > centre.y() ? 1 : -1, 0);
      out.normalize();
      for (double v : nice_ticks(lo.z(), hi.z(), 6)) {
        Vec3 p = best;
        p.z() = v;
        labels.push_back({p + out * (3 * tick), tick_label(v), false});
      }
      Vec3 mid = best;
      mid.z() = centre.z();
      labels.push_back({mid + out * (9 * tick), "z (m)", true});
    }
    // Axis names first (always drawn), then the ticks where they keep clear.
    for (int pass = 0; pass < 2; ++pass)
      for (const auto& l : labels) {
        if (l.name != (pass == 0)) continue;
        const auto q = project(P, V, l.p, W, H);
        text(q.x(), q.y() + 7 * s, l.text, fs, l.name ? pal.muted : pal.text, Align::Center,
             l.name);
      }
  }
  return img;
}

namespace {}  // namespace

namespace {

struct Csv {
  CsvTable t;
  int col(const std::string& n) const {
    const int c = t.column(n);
    if (c < 0) throw RenderError(fmt::format("summary.csv has no column '{}'", n));
    return c;
  }
  double num(std::size_t r, const std::string& n) const {
    col(n);
    return t.number(r, n);
  }
};

Csv parse_summary(const std::string& text) {
  return Csv{parse_csv(text)};
}

}  // namespace

namespace {

// Okabe and Ito's colour-blind-safe palette (Color Universal Design), without its yellow
// (too pale on white) and black (the axes' colour): one colour per series.
Rgba series_color(std::size_t k) {
  static const Rgba c[] = {{0, 114, 178}, {230, 159, 0},  {0, 158, 115},
                           {213, 94, 0},  {86, 180, 233}, {204, 121, 167}};
  return c[k % std::size(c)];
}

// Readable names, with units, for the keys and metrics sweeps chart; a key not listed
// reads as itself.
std::string axis_label(const std::string& key) {
  static const std::map<std::string, std::string> names = {
      {"search.mu", "Lévy exponent μ"},
      {"search.detection_radius", "detection radius r_d (m)"},
      {"search.collect_radius", "collect radius c (m)"},
      {"search.restart_distance", "restart distance r_o (m)"},
      {"search.min_flight", "minimum flight l_min (m)"},
      {"search.max_flight", "maximum flight l_max (m)"},
      {"search.speed", "speed (m/s)"},
      {"rewards.poisson.density", "reward density (1/m²)"},
      {"wind.mean_speed", "wind speed (m/s)"},
      {"wind.heading_deg", "wind heading (degrees)"},
      {"agent.acceleration", "leg acceleration (m/s²)"},
      {"navigation.velocity_noise", "velocity noise (m/s)"},
      {"efficiency", "efficiency (visits/m)"},
      {"rewards_collected", "rewards collected"},
      {"time", "time (s)"},
      {"distance", "distance (m)"},
      {"visits", "visits"},
      {"flights", "flights"},
      {"energy_wh", "energy (Wh)"},
      {"rewards_per_wh", "rewards per Wh"},
  };
  const auto it = names.find(key);
  return it == names.end() ? key : it->second;
}

// Series names in numeric order when they are all numbers (lexical order would put 10
// before 5), else as text.
bool numeric_less(const std::string& a, const std::string& b) {
  char *ea = nullptr, *eb = nullptr;
  const double x = std::strtod(a.c_str(), &ea), y = std::strtod(b.c_str(), &eb);
  const bool na = !a.empty() && *ea == '\0', nb = !b.empty() && *eb == '\0';
  if (na && nb && x != y) return x < y;
  if (na != nb) return na;
  return a < b;
}

double luminance(Rgba c) {
  return (0.2126 * c.r + 0.7152 * c.g + 0.0722 * c.b) / 255.0;
}

Box grow(Box b, double d) {
  return {b.x0 - d, b.y0 - d, b.x1 + d, b.y1 + d};
}

// The first of `corners` where a w x h box stays inside `bounds`, 1 pt clear of every data
// box and clear of every text already placed; none if no corner is.
std::optional<Box> clear_corner(Font& font, const Figure& f, const std::vector<Pt>& corners,
                                double w, double h, const Box& bounds) {
  for (const Pt& at : corners) {
    const Box box{at.x, at.y, at.x + w, at.y + h};
    bool clear =
        box.x0 >= bounds.x0 && box.y0 >= bounds.y0 && box.x1 <= bounds.x1 && box.y1 <= bounds.y1;
    for (const Box& d : f.data_boxes) clear = clear && !grow(box, 1).intersects(d);
    for (const auto& t : f.texts) clear = clear && !box.intersects(text_box(font, t));
    if (clear) return box;
  }
  return std::nullopt;
}

// A legend's box: the background colour, a grid-coloured outline.
void legend_frame(Figure& f, const Box& box, const Palette& pal) {
  FigurePath bg;
  bg.points = {{box.x0, box.y0}, {box.x1, box.y0}, {box.x1, box.y1}, {box.x0, box.y1}};
  bg.closed = true, bg.fill = pal.background, bg.stroke = pal.grid, bg.width = 0.5;
  f.paths.push_back(bg);
}

Box segment_box(Pt a, Pt b, double half) {
  return {std::min(a.x, b.x) - half, std::min(a.y, b.y) - half, std::max(a.x, b.x) + half,
          std::max(a.y, b.y) + half};
}

// Ticks that fit: as many nice ticks as labels of `label_pt` can stand side by side
// along `length` pt with a gap between.
std::vector<double> fitting_ticks(Font& font, double lo, double hi, double length, double label_pt,
                                  bool along) {
  for (int count = 10; count >= 2; --count) {
    const auto t = nice_ticks(lo, hi, count);
    double need = 0;
    for (double v : t)
      need += (along ? text_width_pt(font, tick_label(v), label_pt) : label_pt * 1.2) + label_pt;
    if (need <= length) return t;
  }
  return nice_ticks(lo, hi, 2);
}

}  // namespace

namespace {

// A line chart's content, before layout: series of (x, mean, 95% half-width), vertical
// marks (predictions) and peaks with horizontal intervals (fits), and the legend.
struct LineSeries {
  std::string name;
  Rgba color;
  std::vector<std::array<double, 3>> pts;
  /// A band series (an ensemble's curve): a line through the means over a shaded 95%
  /// band from band[i].first to band[i].second, instead of dots with error bars; pts'
  /// third number unused. Drawn sorted by x as given.
  std::vector<std::pair<double, double>> band = {};
};
struct VMark {
  double x;
  Rgba color;
  std::vector<double> dash;
};
struct PeakMark {
  double x, y, lo, hi;  // the peak at (x, y), its x interval [lo, hi]
  Rgba color;
};
struct LegendEntry {
  enum Style { Series, Line, Peak } style;
  std::string text;
  Rgba color;
  std::vector<double> dash;
};
struct LineChartSpec {
  std::string x_label, y_label, title, title_short;  // short: when the title does not fit
  std::string y_label_short;
  std::vector<LineSeries> series;
  std::vector<VMark> vmarks;
  std::vector<PeakMark> peaks;
  std::string legend_title;
  std::vector<LegendEntry> legend;
};

Figure line_chart_figure(Font& font, const Palette& pal, LineChartSpec spec,
                         const FigureOptions& fo) {
  double x0 = kInf, x1 = -kInf, y0 = kInf, y1 = -kInf;
  for (const auto& s : spec.series)
    for (std::size_t i = 0; i < s.pts.size(); ++i) {
      const auto& p = s.pts[i];
      x0 = std::min(x0, p[0]), x1 = std::max(x1, p[0]);
      const double lo = s.band.empty() ? p[1] - p[2] : s.band[i].first,
                   hi = s.band.empty() ? p[1] + p[2] : s.band[i].second;
      y0 = std::min(y0, lo), y1 = std::max(y1, hi);
    }
  for (const auto& v : spec.vmarks) x0 = std::min(x0, v.x), x1 = std::max(x1, v.x);
  for (const auto& k : spec.peaks)
    x0 = std::min(x0, k.lo), x1 = std::max(x1, k.hi), y0 = std::min(y0, k.y),
    y1 = std::max(y1, k.y);
  if (!(x1 >= x0) || !(y1 >= y0)) throw RenderError("nothing finite to chart");
  if (x1 <= x0) x0 -= 0.5, x1 += 0.5;
  if (!(y1 > y0)) y0 -= 0.5, y1 += 0.5;
  // Padding keeps every marker and bar off the frame.
  const double xpad = (x1 - x0) * 0.06, ypad = (y1 - y0) * 0.08;
  x0 -= xpad, x1 += xpad, y0 -= ypad, y1 += ypad;

  Figure f;
  f.width = fo.width_pt, f.height = fo.height_pt;
  f.background = pal.background;
  const double tp = fo.tick_pt, lp = fo.label_pt, gap = 0.5 * tp;
  const auto& legend = spec.legend;
  const bool has_legend = !legend.empty();
  const std::string& legend_title = spec.legend_title;
  // The legend as a column (inside a corner, or right of the plot) or as one row above
  // the plot, whichever keeps clear of the data and fits.
  double legend_w = 0, legend_h = 0, row_w = 0;
  const double swatch = 1.6 * tp, row_h = 1.35 * tp;
  const bool titled = !legend_title.empty();
  // Above the plot the entries wrap into rows (at most three) of the figure's width.
  std::vector<std::vector<std::size_t>> rows_of;
  if (has_legend) {
    if (titled) {
      legend_w = text_width_pt(font, legend_title, tp);
      row_w = text_width_pt(font, legend_title + ":", tp) + 0.6 * tp;
    }
    double x = 0.5 * tp + row_w;
    rows_of.emplace_back();
    for (std::size_t i = 0; i < legend.size(); ++i) {
      const auto& e = legend[i];
      legend_w = std::max(legend_w, swatch + 0.4 * tp + text_width_pt(font, e.text, tp));
      const double w = swatch + 0.3 * tp + text_width_pt(font, e.text, tp) + 0.9 * tp;
      if (x + w > fo.width_pt - 0.5 * tp && !rows_of.back().empty()) {
        rows_of.emplace_back();
        x = 0.5 * tp;
      }
      rows_of.back().push_back(i);
      x += w;
      row_w = std::max(row_w, x);
    }
    legend_w += 0.8 * tp;
    legend_h = row_h * static_cast<double>(legend.size() + (titled ? 1 : 0)) + 0.5 * tp;
  }
  const double rows_h = row_h * static_cast<double>(rows_of.size());
  // The title, shortened to fit the width, then smaller.
  std::string title = spec.title;
  double title_pt = fo.title_pt;
  if (fo.title) {
    const double room = fo.width_pt - 1.0 * tp;
    if (text_width_pt(font, title, title_pt) > room && !spec.title_short.empty())
      title = spec.title_short;
    while (title_pt > 5 && text_width_pt(font, title, title_pt) > room) title_pt -= 0.5;
  }
  const double title_h = fo.title ? 1.8 * title_pt : 0.6 * tp;
  const double B = 3 + gap + 1.2 * tp + 0.5 * lp + 1.2 * lp;
  double last_xw = 0;
  for (double v : nice_ticks(x0, x1, 10))
    last_xw = std::max(last_xw, text_width_pt(font, tick_label(v), tp));
  enum Place { Inside, Row, Column };
  // The plot area, and the y ticks that fit its height (their labels set its left edge).
  std::vector<double> yt;
  auto layout = [&](Place where) {
    // Room above the plot for the top tick's label, and right of it for the last x label.
    const double R = where == Column ? legend_w + 1.0 * tp : 0.8 * tp + 0.5 * last_xw;
    const double T = (where == Row ? title_h + rows_h + 0.4 * tp : title_h) + 0.6 * tp;
    yt = fitting_ticks(font, y0, y1, fo.height_pt - B - T, tp, false);
    double ytw = 0;
    for (double v : yt) ytw = std::max(ytw, text_width_pt(font, tick_label(v), tp));
    const double L = 1.9 * lp + ytw + gap + 3;  // y label, tick labels, marks
    return Box{L, T, fo.width_pt - R, fo.height_pt - B};
  };
  if (layout(Inside).width() < 60 || layout(Inside).height() < 40)
    throw RenderError(fmt::format("a {:.0f} x {:.0f} pt figure is too small for this chart",
                                  fo.width_pt, fo.height_pt));

  auto build = [&](Place where) {
    f.paths.clear(), f.circles.clear(), f.texts.clear(), f.data_boxes.clear();
    const Box P = layout(where);
    f.clip_box = P;
    auto X = [&](double x) { return P.x0 + P.width() * (x - x0) / (x1 - x0); };
    auto Y = [&](double y) { return P.y1 - P.height() * (y - y0) / (y1 - y0); };
    const auto xt = fitting_ticks(font, x0 + xpad * 0.5, x1 - xpad * 0.5, P.width(), tp, true);
    for (double v : xt) f.line({X(v), P.y0}, {X(v), P.y1}, pal.grid, 0.4, {}, true);
    for (double v : yt) f.line({P.x0, Y(v)}, {P.x1, Y(v)}, pal.grid, 0.4, {}, true);
    // Axes: left and bottom only, with outward ticks; their boxes count as data.
    f.line({P.x0, P.y1}, {P.x1, P.y1}, pal.frame, 0.8);
    f.line({P.x0, P.y0}, {P.x0, P.y1}, pal.frame, 0.8);
    f.data_boxes.push_back(segment_box({P.x0, P.y1}, {P.x1, P.y1}, 0.4));
    f.data_boxes.push_back(segment_box({P.x0, P.y0}, {P.x0, P.y1}, 0.4));
    for (double v : xt) {
      f.line({X(v), P.y1}, {X(v), P.y1 + 3}, pal.frame, 0.8);
      f.text({X(v), P.y1 + 3 + gap + 0.76 * tp}, tick_label(v), tp, pal.text, Align::Center, false,
             "tick");
    }
    for (double v : yt) {
      f.line({P.x0 - 3, Y(v)}, {P.x0, Y(v)}, pal.frame, 0.8);
      f.text({P.x0 - 3 - gap, Y(v) + 0.28 * tp}, tick_label(v), tp, pal.text, Align::Right, false,
             "tick");
    }
    f.text({(P.x0 + P.x1) / 2, fo.height_pt - 0.5 * lp}, spec.x_label, lp, pal.text, Align::Center,
           false, "label");
    {
      // The y label within the plot's height: its short form, then smaller.
      std::string yl = spec.y_label;
      double ylp = lp;
      if (text_width_pt(font, yl, ylp) > P.height() && !spec.y_label_short.empty())
        yl = spec.y_label_short;
      while (ylp > 5 && text_width_pt(font, yl, ylp) > P.height()) ylp -= 0.5;
      f.text({1.06 * lp, (P.y0 + P.y1) / 2}, yl, ylp, pal.text, Align::Center, true, "label");
    }
    if (fo.title)
      f.text({0.5 * tp, 1.25 * title_pt}, title, title_pt, pal.text, Align::Left, false, "title");
    // Vertical marks across the plot (predictions): data too, for the legend's placement.
    for (const auto& v : spec.vmarks) {
      f.line({X(v.x), P.y0}, {X(v.x), P.y1}, v.color, 0.9, v.dash, true);
      f.data_boxes.push_back(segment_box({X(v.x), P.y0}, {X(v.x), P.y1}, 0.5));
    }
    // Band series: every band first, translucent (overlapping bands both show), then the
    // lines over them.
    for (int pass = 0; pass < 2; ++pass)
      for (const auto& s : spec.series) {
        if (s.band.empty()) continue;
        FigurePath band, curve;
        band.fill = s.color, band.fill.a = 64, band.closed = true, band.clip = true;
        band.band = true;
        curve.stroke = s.color, curve.width = 1.0, curve.clip = true;
        for (std::size_t i = 0; i < s.pts.size(); ++i) {
          const Pt m{X(s.pts[i][0]), Y(s.pts[i][1])};
          band.points.push_back({m.x, Y(s.band[i].second)});
          if (i > 0) {
            const double xa = X(s.pts[i - 1][0]);
            f.data_boxes.push_back({xa, std::min(Y(s.band[i - 1].second), Y(s.band[i].second)), m.x,
                                    std::max(Y(s.band[i - 1].first), Y(s.band[i].first))});
            f.data_boxes.push_back(segment_box(curve.points.back(), m, 0.6));
          }
          curve.points.push_back(m);
        }
        for (std::size_t i = s.pts.size(); i-- > 0;)
          band.points.push_back({X(s.pts[i][0]), Y(s.band[i].first)});
        f.paths.push_back(pass == 0 ? band : curve);
      }
    // Series, each offset sideways by a few points so their bars do not hide each other.
    const double n = static_cast<double>(spec.series.size());
    for (std::size_t k = 0; k < spec.series.size(); ++k) {
      if (!spec.series[k].band.empty()) continue;
      auto& pts = spec.series[k].pts;
      std::sort(pts.begin(), pts.end());
      const Rgba col = spec.series[k].color;
      const double off = (static_cast<double>(k) - (n - 1) / 2) * std::min(3.0, 0.6 * tp);
      FigurePath curve;
      curve.stroke = col, curve.width = 1.0, curve.clip = true;
      for (const auto& p : pts) {
        const Pt m{X(p[0]) + off, Y(p[1])};
        const Pt lo{m.x, Y(p[1] - p[2])}, hi{m.x, Y(p[1] + p[2])};
        f.line(lo, hi, col, 0.8, {}, true);
        f.line({m.x - 1.8, lo.y}, {m.x + 1.8, lo.y}, col, 0.8, {}, true);
        f.line({m.x - 1.8, hi.y}, {m.x + 1.8, hi.y}, col, 0.8, {}, true);
        f.data_boxes.push_back({m.x - 2, hi.y - 0.5, m.x + 2, lo.y + 0.5});
        if (!curve.points.empty()) f.data_boxes.push_back(segment_box(curve.points.back(), m, 0.6));
        curve.points.push_back(m);
        FigureCircle dot;
        dot.c = m, dot.r = 1.8, dot.fill = col, dot.clip = true;
        f.circles.push_back(dot);
      }
      f.paths.push_back(curve);
    }
    // Peaks: a diamond with its horizontal interval.
    for (const auto& k : spec.peaks) {
      const Pt m{X(k.x), Y(k.y)};
      f.line({X(k.lo), m.y}, {X(k.hi), m.y}, k.color, 1.2, {}, true);
      for (double e : {k.lo, k.hi})
        f.line({X(e), m.y - 2}, {X(e), m.y + 2}, k.color, 1.0, {}, true);
      FigurePath d;
      d.points = {{m.x, m.y - 3}, {m.x + 3, m.y}, {m.x, m.y + 3}, {m.x - 3, m.y}};
      d.closed = true, d.fill = pal.background, d.stroke = k.color, d.width = 1.0, d.clip = true;
      f.paths.push_back(d);
      f.data_boxes.push_back({X(k.lo) - 1, m.y - 3, X(k.hi) + 1, m.y + 3});
    }
    if (!has_legend) return true;
    auto swatch_at = [&](double x, double y, const LegendEntry& e) {
      const double cy = y - 0.3 * tp;
      if (e.style == LegendEntry::Peak) {
        f.line({x, cy}, {x + swatch, cy}, e.color, 1.2);
        FigurePath d;
        const double c = x + swatch / 2;
        d.points = {{c, cy - 3}, {c + 3, cy}, {c, cy + 3}, {c - 3, cy}};
        d.closed = true, d.fill = pal.background, d.stroke = e.color, d.width = 1.0;
        f.paths.push_back(d);
        return;
      }
      f.line({x, cy}, {x + swatch, cy}, e.color, e.style == LegendEntry::Line ? 0.9 : 1.0, e.dash);
      if (e.style == LegendEntry::Series) {
        FigureCircle dot;
        dot.c = {x + swatch / 2, cy}, dot.r = 1.8, dot.fill = e.color;
        f.circles.push_back(dot);
      }
    };
    if (where == Row) {
      if (rows_of.size() > 3 || row_w > fo.width_pt - 0.5 * tp) return false;
      for (std::size_t r = 0; r < rows_of.size(); ++r) {
        double x = 0.5 * tp;
        const double y = title_h + row_h * static_cast<double>(r + 1);
        if (titled && r == 0) {
          f.text({x, y}, legend_title + ":", tp, pal.text, Align::Left, false, "legend");
          x += text_width_pt(font, legend_title + ":", tp) + 0.6 * tp;
        }
        for (std::size_t i : rows_of[r]) {
          const auto& e = legend[i];
          swatch_at(x, y, e);
          x += swatch + 0.3 * tp;
          f.text({x, y}, e.text, tp, pal.text, Align::Left, false, "legend");
          x += text_width_pt(font, e.text, tp) + 0.9 * tp;
        }
      }
      return true;
    }
    // A column: the first inside corner clear of the data, or right of the plot.
    std::vector<Pt> corners;
    if (where == Column)
      corners = {{P.x1 + 0.6 * tp, P.y0}};
    else
      corners = {{P.x1 - legend_w - 0.3 * tp, P.y0 + 0.3 * tp},
                 {P.x0 + 0.3 * tp, P.y0 + 0.3 * tp},
                 {P.x1 - legend_w - 0.3 * tp, P.y1 - legend_h - 0.3 * tp},
                 {P.x0 + 0.3 * tp, P.y1 - legend_h - 0.3 * tp}};
    if (const auto at =
            clear_corner(font, f, corners, legend_w, legend_h, {0, 0, fo.width_pt, fo.height_pt})) {
      const Box& box = *at;
      legend_frame(f, box, pal);
      double y = box.y0 + row_h;
      if (titled) {
        f.text({box.x0 + 0.4 * tp, y}, legend_title, tp, pal.text, Align::Left, false, "legend");
        y += row_h;
      }
      for (const auto& e : legend) {
        swatch_at(box.x0 + 0.4 * tp, y, e);
        f.text({box.x0 + 0.8 * tp + swatch, y}, e.text, tp, pal.text, Align::Left, false, "legend");
        y += row_h;
      }
      return true;
    }
    return false;
  };
  if (!build(Inside) && !build(Row) && !build(Column))
    throw RenderError(fmt::format("a {:.0f} x {:.0f} pt figure has no room for this chart's legend",
                                  fo.width_pt, fo.height_pt));
  return f;
}

}  // namespace

// Where the animated parts of a top view sit in its Figure (top_frame_into moves them).
struct Renderer::TopAnimation {
  std::vector<double> path_t;                          // the time of each strip point
  std::vector<std::size_t> reward;                     // the circle of each reward
  std::vector<std::size_t> ring;                       // the circle of each cluster's outline
  std::vector<std::size_t> ring_label;                 // the legend text of each cluster
  std::size_t detection = 0, searcher = 0, clock = 0;  // circle, path, text
  Pt searcher_at;
  double t_end = 0;
  Palette pal;
};

Figure Renderer::top_figure(const RunData& r, const FigureOptions& fo) {
  return top_figure_impl(r, fo, nullptr);
}

Figure Renderer::top_figure_impl(const RunData& r, const FigureOptions& fo, TopAnimation* anim) {
  const Palette pal = palette(fo.theme);
  Font& font = *font_;
  const auto& a = r.world.arena;
  const double tp = fo.tick_pt, lp = fo.label_pt, gap = 0.5 * tp;
  const double t_end = r.trajectory.empty() ? 0 : r.trajectory.back().t;
  const bool team = team_size(r) > 1;
  const bool by_time = opt_.color_by == ColorBy::Time;
  // Drift runs show what carried the searcher: the quadrotor's mean wind, or the idealized
  // searcher's drift velocity (search.drift).
  const bool flown = r.world.agent.type == AgentType::Quadrotor;
  const Vec3 wind = flown ? r.world.wind.mean : r.world.search.drift_velocity;
  const double wind_speed = std::hypot(wind.x(), wind.y());
  const char* carrier = flown ? "wind" : "drift";

  // The legend: exactly what is drawn, each item as it is drawn.
  struct Item {
    enum Kind { Line, Dot, Ring, Square, Arrow, Scale, Clock } kind;
    Rgba color;
    std::string label;
    std::vector<double> dash;
    std::string sizing = {};  // an animation's longest label for this entry
    int cluster = -1;
  };
  std::vector<Item> items;
  // An animation's clock heads the legend: the time and the rewards collected so far.
  const std::string t_room = fmt::format("{:.0f}", std::max(t_end, 1.0)) + "0";
  if (anim)
    items.push_back(
        {Item::Clock,
         pal.text,
         "t = 0 s",
         {},
         fmt::format("t = {} s  ·  {}/{} rewards", t_room, r.rewards_total, r.rewards_total)});
  const int members = team_size(r);
  if (!by_time && team) {
    for (int k = 0; k < std::min(members, 8); ++k)
      items.push_back({Item::Line,
                       member_color(k),
                       members > 8 && k == 7
                           ? fmt::format("members 7 to {} (colours repeat)", members - 1)
                           : fmt::format("member {}", k),
                       {}});
  } else if (!by_time) {
    items.push_back({Item::Line, pal.forage, "Lévy flight (mode A)", {}});
    items.push_back({Item::Line, pal.collect, "collection (mode B)", {}});
  }
  bool any_remaining = false, any_collected = false;
  for (std::size_t i = 0; i < r.rewards.size(); ++i)
    (collected_by_end(r, i) ? any_collected : any_remaining) = true;
  if (anim) {
    // Rewards are drawn until collected; non-destructive ones stay, visited.
    if (!r.rewards.empty()) items.push_back({Item::Dot, pal.remaining, "reward", {}});
    if (!r.rewards.empty() && r.world.search.foraging == Foraging::NonDestructive)
      items.push_back({Item::Dot, pal.collected, "reward visited", {}});
  } else {
    if (any_remaining) items.push_back({Item::Dot, pal.remaining, "reward left", {}});
    if (any_collected) items.push_back({Item::Dot, pal.collected, "reward collected", {}});
  }
  if (!r.world.obstacles.empty())
    items.push_back({Item::Square,
                     pal.obstacle,
                     fmt::format("obstacle{}", r.world.obstacles.size() == 1 ? "" : "s"),
                     {}});
  if (r.world.terrain) items.push_back({Item::Square, terrain_colour(pal, 0.5), "terrain", {}});
  for (std::size_t k = 0; k < r.world.rewards.clusters.size(); ++k)
    items.push_back({Item::Ring,
                     cluster_color(k),
                     fmt::format("cluster {}", k),
                     {},
                     anim ? fmt::format("cluster {}: reached at {} s", k, t_room) : "",
                     static_cast<int>(k)});
  items.push_back({Item::Dot, pal.start, team ? "starts" : "start", {}});
  if (!r.trajectory.empty()) {
    items.push_back({Item::Square, pal.end, anim ? "searcher" : team ? "ends" : "end", {}});
    items.push_back({Item::Ring,
                     pal.detection,
                     anim   ? "detection radius"
                     : team ? "detection radius (ends)"
                            : "detection radius (end)",
                     {2, 1.5}});
  }
  if (wind_speed > 0)
    items.push_back(
        {Item::Arrow, pal.text, fmt::format("mean {} {:.3g} m/s", carrier, wind_speed), {}});
  const double swatch = 1.8 * tp, row_h = 1.45 * tp;
  double legend_w = 0;
  auto sized = [](const Item& it) -> const std::string& {
    return it.sizing.empty() ? it.label : it.sizing;
  };
  for (const auto& it : items)
    legend_w = std::max(legend_w, swatch + 0.5 * tp + text_width_pt(font, sized(it), tp));
  const double bar_w = by_time ? 0.9 * tp : 0;

  Figure f;
  f.width = fo.width_pt, f.height = fo.height_pt;
  f.background = pal.background;
  std::string title = title_of(r), sub = subtitle_of(r);
  if (wind_speed > 0)
    sub +=
        fmt::format("  ·  {} {:.3g} m/s towards {:.0f}°", carrier, wind_speed,
                    std::fmod(std::atan2(wind.y(), wind.x()) * 180 / std::numbers::pi + 360, 360));
  double title_pt = fo.title_pt, sub_pt = tp;
  while (fo.title && title_pt > 5 && text_width_pt(font, title, title_pt) > fo.width_pt - tp)
    title_pt -= 0.5;
  // The caption line: smaller to fit, down to 6 pt; then in two lines, broken at the
  // separator nearest its middle.
  std::vector<std::string> subs{sub};
  while (fo.title && sub_pt > 6 && text_width_pt(font, sub, sub_pt) > fo.width_pt - tp)
    sub_pt -= 0.5;
  if (fo.title && text_width_pt(font, sub, sub_pt) > fo.width_pt - tp) {
    const std::string sep = "  ·  ";
    std::size_t best = std::string::npos;
    for (std::size_t p = sub.find(sep); p != std::string::npos; p = sub.find(sep, p + 1))
      if (best == std::string::npos || std::abs(static_cast<double>(p) - sub.size() / 2.0) <
                                           std::abs(static_cast<double>(best) - sub.size() / 2.0))
        best = p;
    if (best != std::string::npos) subs = {sub.substr(0, best), sub.substr(best + sep.size())};
    sub_pt = tp;
    for (const auto& line : subs)
      while (sub_pt > 4.5 && text_width_pt(font, line, sub_pt) > fo.width_pt - tp) sub_pt -= 0.5;
  }
  const double head =
      fo.title ? 1.5 * title_pt + 1.5 * sub_pt * static_cast<double>(subs.size()) + 0.6 * tp
               : 0.6 * tp;
  // The arena at equal metres per point on both axes, left of the legend column.
  const auto yt0 = nice_ticks(a.min.y(), a.max.y(), 8);
  double ytw = 0;
  for (double v : yt0) ytw = std::max(ytw, text_width_pt(font, tick_label(v), tp));
  const double L = 1.9 * lp + ytw + gap + 3;
  const double B = 3 + gap + 1.2 * tp + 0.5 * lp + 1.2 * lp;
  const double span_x = a.max.x() - a.min.x(), span_y = a.max.y() - a.min.y();
  // The legend as a column beside the arena, or as a grid of columns under it, whichever
  // leaves the larger arena (the time colour bar needs the column).
  const std::size_t n_items = items.size() + 1;  // and the scale bar
  // Under the arena the entries flow left to right at their own widths, wrapping at the
  // figure's width (the scale bar's entry counted at most 0.6 legend widths).
  std::vector<double> widths;
  for (const auto& it : items)
    widths.push_back(swatch + 0.5 * tp + text_width_pt(font, sized(it), tp) + 1.0 * tp);
  widths.push_back(std::max(swatch, 0.6 * legend_w) + 0.5 * tp + text_width_pt(font, "5000 m", tp) +
                   1.0 * tp);
  std::vector<Pt> flow;  // each entry's (x offset, row), under the arena
  auto flow_rows = [&]() {
    flow.clear();
    double x = 0;
    int row = 0;
    for (double w : widths) {
      if (x > 0 && L + x + w > fo.width_pt - 0.3 * tp) x = 0, ++row;
      flow.push_back({x, static_cast<double>(row)});
      x += w;
    }
    return row + 1;
  };
  auto arena_scale = [&](bool below, int*) {
    double R = legend_w + 1.2 * tp + (by_time ? bar_w + 4 * tp : 0), BB = B;
    if (below) {
      const double rows = flow_rows();
      R = 0.8 * tp, BB = B + rows * row_h + 0.4 * tp;
    } else if (static_cast<double>(n_items) * row_h + (by_time ? 8 * row_h : 0) >
               fo.height_pt - head - B) {
      return 0.0;  // the column does not fit the height
    }
    const double aw = fo.width_pt - L - R, ah = fo.height_pt - head - BB;
    if (aw < 40 || ah < 40) return 0.0;  // pt: a smaller arena says nothing
    return std::min(aw / span_x, ah / span_y);
  };
  const double s_col = arena_scale(false, nullptr);
  const double s_below = by_time ? 0.0 : arena_scale(true, nullptr);
  const bool below = s_below > s_col;
  const double scale = std::max(s_col, s_below);  // pt per m
  if (!(scale > 0))
    throw RenderError(
        fmt::format("a {:.0f} x {:.0f} pt figure is too small for the top view and its legend (try "
                    "--figsize 3.5x3.5in, or --no-title, or a smaller --tick-pt)",
                    fo.width_pt, fo.height_pt));
  const double px0 = L, py0 = head;
  auto X = [&](double x) { return px0 + (x - a.min.x()) * scale; };
  auto Y = [&](double y) { return py0 + (a.max.y() - y) * scale; };
  const Box P{X(a.min.x()), Y(a.max.y()), X(a.max.x()), Y(a.min.y())};
  f.clip_box = P;
  // Arena, grid and ticks (outside), frame.
  FigurePath arena;
  arena.points = {{P.x0, P.y0}, {P.x1, P.y0}, {P.x1, P.y1}, {P.x0, P.y1}};
  arena.closed = true, arena.fill = pal.arena;
  f.paths.push_back(arena);
  f.data_boxes.push_back(P);  // nothing written inside the arena
  const auto xt = fitting_ticks(font, a.min.x(), a.max.x(), P.width(), tp, true);
  const auto yt = fitting_ticks(font, a.min.y(), a.max.y(), P.height(), tp, false);
  for (double v : xt) {
    f.line({X(v), P.y0}, {X(v), P.y1}, pal.grid, 0.4, {}, true);
    f.line({X(v), P.y1}, {X(v), P.y1 + 3}, pal.frame, 0.8);
    f.text({X(v), P.y1 + 3 + gap + 0.76 * tp}, tick_label(v), tp, pal.text, Align::Center, false,
           "tick");
  }
  for (double v : yt) {
    f.line({P.x0, Y(v)}, {P.x1, Y(v)}, pal.grid, 0.4, {}, true);
    f.line({P.x0 - 3, Y(v)}, {P.x0, Y(v)}, pal.frame, 0.8);
    f.text({P.x0 - 3 - gap, Y(v) + 0.28 * tp}, tick_label(v), tp, pal.text, Align::Right, false,
           "tick");
  }
  const double xlabel_y = P.y1 + 3 + gap + 1.2 * tp + 1.0 * lp;
  f.text({(P.x0 + P.x1) / 2, xlabel_y}, "x (m)", lp, pal.text, Align::Center, false, "label");
  f.text({1.06 * lp, (P.y0 + P.y1) / 2}, "y (m)", lp, pal.text, Align::Center, true, "label");
  if (fo.title) {
    f.text({0.5 * tp, 1.2 * title_pt}, title, title_pt, pal.text, Align::Left, false, "title");
    for (std::size_t i = 0; i < subs.size(); ++i)
      f.text({0.5 * tp, 1.5 * title_pt + 1.1 * sub_pt + 1.5 * sub_pt * static_cast<double>(i)},
             subs[i], sub_pt, pal.muted, Align::Left, false, "title");
  }
  // Terrain first, each triangle's footprint tinted by its height; then obstacles, filled
  // footprints under everything else: a box as its turned rectangle, a cylinder as its
  // disc.
  if (r.world.terrain) {
    const auto [lo, hi] =
        std::minmax_element(r.world.terrain->heights.begin(), r.world.terrain->heights.end());
    for (const auto& o : terrain_prisms(*r.world.terrain, 0.0)) {
      FigurePath q;
      for (const auto& v : o.corners) q.points.push_back({X(v.x()), Y(v.y())});
      const double mid = (o.corners[0].z() + o.corners[1].z() + o.corners[2].z()) / 3;
      q.closed = true, q.clip = true;
      q.fill = terrain_colour(pal, *hi > *lo ? (mid - *lo) / (*hi - *lo) : 0.5);
      f.paths.push_back(q);
    }
  }
  for (const auto& o : r.world.obstacles) {
    if (o.kind == Obstacle::Kind::Cylinder) {
      FigureCircle c;
      c.c = {X(o.center.x()), Y(o.center.y())};
      c.r = o.radius * scale, c.fill = pal.obstacle, c.clip = true;
      f.circles.push_back(c);
      continue;
    }
    FigurePath q;
    const double cs = std::cos(o.yaw), sn = std::sin(o.yaw);
    for (const auto& [u, v] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
      const double lx = u * o.size.x() / 2, ly = v * o.size.y() / 2;
      q.points.push_back(
          {X(o.center.x() + cs * lx - sn * ly), Y(o.center.y() + sn * lx + cs * ly)});
    }
    q.closed = true, q.fill = pal.obstacle, q.clip = true;
    f.paths.push_back(q);
  }
  // Remaining rewards under the path, collected ones over it (they would hide beneath the
  // collection path), cluster outlines and markers over both.
  const double dot = std::clamp(scale * 0.25, 0.35, 1.0);
  if (anim) anim->reward.assign(r.rewards.size(), 0);
  for (std::size_t i = 0; i < r.rewards.size(); ++i)
    if (anim || !collected_by_end(r, i)) {
      if (anim) anim->reward[i] = f.circles.size();
      FigureCircle c;
      c.c = {X(r.rewards[i].position.x()), Y(r.rewards[i].position.y())};
      c.r = dot, c.fill = pal.remaining, c.clip = true;
      f.circles.push_back(c);
    }
  // The path, decimated at one device pixel of the figure's dpi (vertices closer than that
  // to the last one kept are dropped; mode changes and wraps are kept), clipped to the
  // arena: what the PNG shows at its resolution, and the vector files at 300 dpi's.
  FigureStrip path;
  path.width = 0.5, path.clip = true;
  {
    const double px = 72.0 / std::max(fo.dpi, 72.0), px2 = px * px;
    const TrajectoryPoint* last = nullptr;
    double lx = 0, ly = 0;
    for (std::size_t i = 0; i < r.trajectory.size(); ++i) {
      const auto& v = r.trajectory[i];
      const double x = X(v.p.x()), y = Y(v.p.y());
      if (last && !is_wrap(*last, v)) {
        const bool keep = i + 1 == r.trajectory.size() || r.trajectory[i + 1].mode != v.mode ||
                          last->mode != v.mode || is_wrap(v, r.trajectory[i + 1]);
        if ((x - lx) * (x - lx) + (y - ly) * (y - ly) < px2 && !keep) continue;
      } else if (last) {
        path.breaks.push_back(path.points.size());
      }
      path.points.push_back({x, y});
      path.colors.push_back(trajectory_color(v, pal, opt_.color_by, t_end, team));
      if (anim) anim->path_t.push_back(v.t);
      last = &v;
      lx = x, ly = y;
    }
  }
  f.strips.push_back(std::move(path));
  for (std::size_t i = 0; i < r.rewards.size(); ++i)
    if (!anim && collected_by_end(r, i)) {
      FigureCircle c;
      c.c = {X(r.rewards[i].position.x()), Y(r.rewards[i].position.y())};
      c.r = dot, c.fill = pal.collected, c.clip = true;
      f.circles.push_back(c);
    }
  for (std::size_t k = 0; k < r.world.rewards.clusters.size(); ++k) {
    const auto& c = r.world.rewards.clusters[k];
    FigureCircle ring;
    ring.c = {X(c.center.x()), Y(c.center.y())};
    ring.r = c.radius * scale, ring.stroke = cluster_color(k), ring.width = 0.9, ring.clip = true;
    ring.layer = 1;
    if (anim) anim->ring.push_back(f.circles.size());
    f.circles.push_back(ring);
  }
  for (const Vec3& p : member_starts(r)) {
    FigureCircle st;
    st.c = {X(p.x()), Y(p.y())};
    st.r = 2.4, st.fill = pal.start, st.layer = 1, st.clip = true;
    f.circles.push_back(st);
  }
  // Where each searcher ended, with its detection ring: every member of a team (an
  // animation draws one searcher, and refuses teams), or the single searcher.
  std::vector<const TrajectoryPoint*> ends;
  if (team && !anim)
    ends = member_ends(r);
  else if (!r.trajectory.empty())
    ends = {&r.trajectory.back()};
  for (const auto* end : ends) {
    const auto& e = end->p;
    FigureCircle det;
    det.c = {X(e.x()), Y(e.y())};
    det.r = r.world.member_search(end->agent).detection_radius * scale;
    det.stroke = pal.detection, det.width = 0.8;
    det.dash = {2, 1.5}, det.layer = 1, det.clip = true;
    if (anim) anim->detection = f.circles.size(), anim->searcher = f.paths.size();
    if (anim) anim->searcher_at = det.c;
    f.circles.push_back(det);
    FigurePath sq;
    const double h = 2.0, ex = X(e.x()), ey = Y(e.y());
    sq.points = {{ex - h, ey - h}, {ex + h, ey - h}, {ex + h, ey + h}, {ex - h, ey + h}};
    sq.closed = true, sq.fill = pal.end, sq.layer = 1, sq.clip = true;
    f.paths.push_back(sq);
  }
  // A scale bar as the legend's last entry: 1, 2 or 5 times a power of ten metres, as
  // long as fits the legend column.
  double bar_m = 0;
  {
    const double room = std::max(swatch, 0.6 * legend_w) / scale;  // m
    bar_m = std::pow(10.0, std::floor(std::log10(room)));
    for (double m : {5.0, 2.0})
      if (bar_m * m <= room) {
        bar_m *= m;
        break;
      }
    items.push_back({Item::Scale, pal.text, fmt::format("{:g} m", bar_m), {}});
  }
  // The legend: a column right of the arena, or a grid under it.
  double lx = P.x1 + 1.0 * tp;
  double ly = P.y0 + row_h * 0.8;
  const double grid_x = L, grid_y = xlabel_y + 0.5 * lp + 0.9 * row_h;
  std::size_t index = 0;
  for (const auto& it : items) {
    if (below) {
      lx = grid_x + flow[index].x;
      ly = grid_y + row_h * flow[index].y;
    }
    ++index;
    const double cy = ly - 0.3 * tp, cx = lx + swatch / 2;
    switch (it.kind) {
      case Item::Line:
        f.line({lx, cy}, {lx + swatch, cy}, it.color, 1.2);
        break;
      case Item::Dot: {
        FigureCircle c;
        c.c = {cx, cy}, c.r = 1.6, c.fill = it.color;
        f.circles.push_back(c);
        break;
      }
      case Item::Ring: {
        FigureCircle c;
        c.c = {cx, cy}, c.r = 0.32 * tp, c.stroke = it.color, c.width = 0.9, c.dash = it.dash;
        f.circles.push_back(c);
        break;
      }
      case Item::Square: {
        FigurePath q;
        q.points = {{cx - 2, cy - 2}, {cx + 2, cy - 2}, {cx + 2, cy + 2}, {cx - 2, cy + 2}};
        q.closed = true, q.fill = it.color;
        f.paths.push_back(q);
        break;
      }
      case Item::Arrow: {
        // Pointing the way the wind blows, seen from above (y up on the page is north).
        const double ux = wind.x() / wind_speed, uy = -wind.y() / wind_speed, h = swatch / 2;
        const Pt tip{cx + ux * h, cy + uy * h}, tail{cx - ux * h, cy - uy * h};
        f.line(tail, tip, it.color, 1.0);
        FigurePath head;
        const double hx = -ux * 0.35 * tp, hy = -uy * 0.35 * tp;
        head.points = {tip,
                       {tip.x + hx - hy * 0.6, tip.y + hy + hx * 0.6},
                       {tip.x + hx + hy * 0.6, tip.y + hy - hx * 0.6}};
        head.closed = true, head.fill = it.color;
        f.paths.push_back(head);
        break;
      }
      case Item::Scale:  // drawn below, at its own length
      case Item::Clock:  // text only
        break;
    }
    double text_x = it.kind == Item::Clock ? lx : lx + swatch + 0.5 * tp;
    if (it.kind == Item::Scale) {
      const double len = bar_m * scale;
      f.line({lx, cy}, {lx + len, cy}, it.color, 1.2);
      f.line({lx, cy - 2}, {lx, cy + 2}, it.color, 0.8);
      f.line({lx + len, cy - 2}, {lx + len, cy + 2}, it.color, 0.8);
      text_x = lx + std::max(len, swatch) + 0.5 * tp;
    }
    if (anim && it.kind == Item::Clock) anim->clock = f.texts.size();
    if (anim && it.cluster >= 0) anim->ring_label.push_back(f.texts.size());
    f.text({text_x, ly}, it.label, tp, pal.text, Align::Left, false, "legend");
    ly += row_h;
  }
  if (by_time) {
    // The time colour bar under the legend, labelled.
    const double cy = ly + 0.5 * tp, ch = std::min(6.0 * row_h, P.y1 - cy - tp);
    if (ch > 2 * tp) {
      for (int k = 0; k < 64; ++k) {
        FigurePath sgm;
        const double ya = cy + ch * k / 64.0, yb = cy + ch * (k + 1) / 64.0 + 0.3;
        sgm.points = {{lx, ya}, {lx + bar_w, ya}, {lx + bar_w, yb}, {lx, yb}};
        sgm.closed = true, sgm.fill = viridis(1.0 - k / 63.0);
        f.paths.push_back(sgm);
      }
      f.text({lx + bar_w + 0.4 * tp, cy + 0.7 * tp}, fmt::format("{:.0f} s", t_end), tp, pal.text,
             Align::Left, false, "legend");
      f.text({lx + bar_w + 0.4 * tp, cy + ch}, "0 s", tp, pal.text, Align::Left, false, "legend");
    }
  }
  return f;
}

Figure Renderer::top_frame(const RunData& r, const FigureOptions& fo, double t) {
  TopAnimation anim;
  Figure f = top_figure_impl(r, fo, &anim);
  anim.t_end = r.trajectory.empty() ? 0 : r.trajectory.back().t;
  anim.pal = palette(fo.theme);
  Figure frame = f;
  top_frame_into(frame, anim, r, t);
  return frame;
}

void Renderer::top_frame_into(Figure& f, const TopAnimation& a, const RunData& r, double t) const {
  if (r.trajectory.empty()) return;
  // The path so far: the decimated vertices up to t, and the searcher's position.
  FigureStrip& st = f.strips.front();
  const auto k = static_cast<std::size_t>(std::upper_bound(a.path_t.begin(), a.path_t.end(), t) -
                                          a.path_t.begin());
  st.points.resize(std::max<std::size_t>(k, 1));
  st.colors.resize(st.points.size());
  std::erase_if(st.breaks, [&](std::size_t b) { return b >= st.points.size(); });
  const Whereabouts w = where_at(r, t);
  const Box& P = f.clip_box;
  const auto& ar = r.world.arena;
  const double scale = P.width() / (ar.max.x() - ar.min.x());
  const Pt head{P.x0 + (w.p.x() - ar.min.x()) * scale, P.y0 + (ar.max.y() - w.p.y()) * scale};
  if (w.row > 0 && w.row < r.trajectory.size() && k > 0) {
    st.points.push_back(head);
    st.colors.push_back(
        trajectory_color(TrajectoryPoint{t, w.p, w.mode}, a.pal, opt_.color_by, a.t_end));
  }
  // Rewards vanish when collected; clusters are flagged when first reached.
  std::int64_t got = 0;
  for (std::size_t i = 0; i < a.reward.size(); ++i)
    if (collected_by_end(r, i) && r.collected_time[i] <= t) {
      // Collected: gone; visited (non-destructive foraging): still there, visited.
      if (r.world.search.foraging == Foraging::NonDestructive)
        f.circles[a.reward[i]].fill = a.pal.collected;
      else
        f.circles[a.reward[i]].fill.a = 0;
      ++got;
    }
  for (std::size_t c = 0; c < a.ring.size() && c < r.clusters.size(); ++c) {
    const double at = r.clusters[c].first_collection_time;
    if (!(at <= t)) continue;
    f.circles[a.ring[c]].width = 2.4;
    f.texts[a.ring_label[c]].text = fmt::format("cluster {}: reached at {:.0f} s", c, at);
  }
  f.texts[a.clock].text = fmt::format("t = {:.0f} s  ·  {}/{} rewards", t, got, r.rewards_total);
  // The searcher and its detection circle where it is.
  const double dx = head.x - a.searcher_at.x, dy = head.y - a.searcher_at.y;
  f.circles[a.detection].c = head;
  for (auto& p : f.paths[a.searcher].points) p.x += dx, p.y += dy;
}

Figure Renderer::run_charts_figure(const RunData& r, const FigureOptions& fo) {
  const Palette pal = palette(fo.theme);
  Font& font = *font_;
  const double tp = fo.tick_pt, lp = fo.label_pt, gap = 0.5 * tp;
  // Altitude for 3D worlds and for flown vehicles (whose 2D worlds have a flight height).
  const bool altitude = r.world.dimensions == 3 || r.world.agent.type == AgentType::Quadrotor;
  const double t_max = std::max(r.time, 1e-9);
  std::vector<std::pair<double, double>> rewards{{0, 0}}, dist{{0, 0}}, alt, err;
  {
    std::vector<double> t;
    for (double c : r.collected_time)
      if (!std::isnan(c)) t.push_back(c);
    std::sort(t.begin(), t.end());
    for (std::size_t i = 0; i < t.size(); ++i)
      rewards.emplace_back(t[i], static_cast<double>(i + 1));
    rewards.emplace_back(t_max, static_cast<double>(t.size()));
    double d = 0;
    for (std::size_t i = 0; i < r.trajectory.size(); ++i) {
      if (i > 0 && !is_wrap(r.trajectory[i - 1], r.trajectory[i]))
        d += (r.trajectory[i].p - r.trajectory[i - 1].p).norm();
      dist.emplace_back(r.trajectory[i].t, d);
      alt.emplace_back(r.trajectory[i].t, r.trajectory[i].p.z());
    }
  }
  // A team: the curves above are the team's (its rewards; its distance summed over members
  // at each moment), and each member's own is drawn in its colour (at most 8).
  const int members = team_size(r);
  std::vector<std::vector<std::pair<double, double>>> m_rewards, m_dist, m_alt, m_err;
  const std::vector<std::pair<double, double>> none;
  if (members > 1) {
    const auto shown = static_cast<std::size_t>(std::min(members, 8));
    m_rewards.resize(shown), m_dist.resize(shown);
    std::vector<std::vector<double>> got(shown);
    for (std::size_t i = 0; i < r.collected_time.size() && i < r.collected_by.size(); ++i)
      if (!std::isnan(r.collected_time[i]) && r.collected_by[i] >= 0 &&
          static_cast<std::size_t>(r.collected_by[i]) < shown)
        got[static_cast<std::size_t>(r.collected_by[i])].push_back(r.collected_time[i]);
    for (std::size_t k = 0; k < shown; ++k) {
      std::sort(got[k].begin(), got[k].end());
      m_rewards[k].emplace_back(0, 0);
      for (std::size_t i = 0; i < got[k].size(); ++i)
        m_rewards[k].emplace_back(got[k][i], static_cast<double>(i + 1));
      m_rewards[k].emplace_back(t_max, static_cast<double>(got[k].size()));
    }
    // Each member's distance at its own vertices; the team's at every vertex time, each
    // member's interpolated there (a long flight counts as it goes, not at its end).
    std::vector<std::vector<std::pair<double, double>>> all(static_cast<std::size_t>(members));
    for (std::size_t i = 0; i < r.trajectory.size(); ++i) {
      const auto& v = r.trajectory[i];
      auto& m = all[static_cast<std::size_t>(v.agent)];
      const bool joined = i > 0 && !is_wrap(r.trajectory[i - 1], v);
      const double d0 = m.empty() ? 0.0 : m.back().second;
      m.emplace_back(v.t, d0 + (joined ? (v.p - r.trajectory[i - 1].p).norm() : 0.0));
    }
    for (std::size_t k = 0; k < shown; ++k) m_dist[k] = all[k];
    std::vector<double> times;
    for (const auto& v : r.trajectory) times.push_back(v.t);
    std::sort(times.begin(), times.end());
    times.erase(std::unique(times.begin(), times.end()), times.end());
    std::vector<std::size_t> at(all.size(), 0);
    dist.clear();
    for (double t : times) {
      double d = 0;
      for (std::size_t k = 0; k < all.size(); ++k) {
        const auto& m = all[k];
        if (m.empty()) continue;
        while (at[k] + 1 < m.size() && m[at[k] + 1].first <= t) ++at[k];
        const auto& u = m[at[k]];
        if (t <= m.front().first || at[k] + 1 == m.size()) {
          d += t < m.front().first ? 0.0 : u.second;
        } else {
          const auto& w = m[at[k] + 1];
          d += u.second + (t - u.first) / (w.first - u.first) * (w.second - u.second);
        }
      }
      dist.emplace_back(t, d);
    }
    if (dist.empty()) dist.emplace_back(0.0, 0.0);
    // Altitude and tracking error have no team total: each member's alone (rows grouped by
    // member, so each in time order).
    m_alt.resize(shown), m_err.resize(shown);
    for (std::size_t i = 0; i < r.trajectory.size(); ++i) {
      const auto k = static_cast<std::size_t>(r.trajectory[i].agent);
      if (k >= shown) continue;
      m_alt[k].push_back(alt[i]);
      if (r.tracking_error.size() == r.trajectory.size())
        m_err[k].emplace_back(r.trajectory[i].t, r.tracking_error[i]);
    }
  }
  struct Spec {
    std::string title, ylabel;
    const std::vector<std::pair<double, double>>* series;
    double v_lo, v_hi;
    bool step;
    const std::vector<std::vector<std::pair<double, double>>>* members = nullptr;
  };
  std::vector<Spec> specs = {
      {"Rewards collected over time", members > 1 ? "rewards (team, members)" : "rewards", &rewards,
       0, std::max(1.0, static_cast<double>(r.rewards_total)), true, &m_rewards},
      {"Distance travelled over time", members > 1 ? "distance (m, team, members)" : "distance (m)",
       &dist, 0, std::max(1.0, dist.back().second * 1.05), false, &m_dist}};
  if (altitude) {
    double lo = r.world.arena.min.z(), hi = r.world.arena.max.z();
    if (r.world.dimensions == 2) {
      lo = kInf, hi = -kInf;
      for (const auto& q : alt) lo = std::min(lo, q.second), hi = std::max(hi, q.second);
      if (alt.empty()) lo = hi = 0;
      lo = std::floor(lo - 0.5), hi = std::ceil(hi + 0.5);
    }
    specs.push_back({"Altitude over time", members > 1 ? "z (m, members)" : "z (m)",
                     members > 1 ? &none : &alt, lo, hi, false, &m_alt});
  }
  if (r.tracking_error.size() == r.trajectory.size() && !r.tracking_error.empty()) {
    double hi = 0;
    for (std::size_t i = 0; i < r.trajectory.size(); ++i) {
      err.emplace_back(r.trajectory[i].t, r.tracking_error[i]);
      hi = std::max(hi, r.tracking_error[i]);
    }
    specs.push_back({"Tracking error over time", members > 1 ? "error (m, members)" : "error (m)",
                     members > 1 ? &none : &err, 0, std::max(0.01, hi * 1.1), false, &m_err});
  }
  // The legend of the first panel: each cluster's first arrival, in arrival order, in the
  // cluster's colour (dashed: first collected; dotted: first detected). Colours mean
  // clusters only: every curve is drawn in the text colour.
  struct Entry {
    std::string text;
    Rgba color;
    std::vector<double> dash;
  };
  std::vector<Entry> legend;
  if (members > 1) {
    legend.push_back({fmt::format("team of {}", members), pal.text, {}});
    for (int k = 0; k < std::min(members, 8); ++k)
      legend.push_back({members > 8 && k == 7 ? fmt::format("member 7 (of {} in all)", members)
                                              : fmt::format("member {}", k),
                        member_color(k),
                        {}});
  }
  for (const int ci : r.arrival_order) {
    const auto c = static_cast<std::size_t>(ci);
    const double td = r.clusters[c].first_detection_time, tc = r.clusters[c].first_collection_time;
    legend.push_back(
        {std::isnan(tc)
             ? fmt::format("cluster {}: detected {:.0f} s, none collected", c, td)
             : fmt::format("cluster {}: first collected {:.0f} s (detected {:.0f} s)", c, tc, td),
         cluster_color(c),
         {3, 2}});
  }
  const double swatch = 1.6 * tp, row_h = 1.35 * tp;
  double legend_w = 0;
  for (const auto& e : legend)
    legend_w = std::max(legend_w, swatch + 0.4 * tp + text_width_pt(font, e.text, tp));
  legend_w += 0.8 * tp;
  const double legend_h = row_h * static_cast<double>(legend.size()) + 0.5 * tp;

  Figure f;
  f.width = fo.width_pt, f.height = fo.height_pt;
  f.background = pal.background;
  // Title and subtitle, shortened to fit.
  std::string title = title_of(r), sub = subtitle_of(r);
  double title_pt = fo.title_pt;
  while (fo.title && title_pt > 5 && text_width_pt(font, title, title_pt) > fo.width_pt - tp)
    title_pt -= 0.5;
  double sub_pt = tp;
  while (fo.title && sub_pt > 4.5 && text_width_pt(font, sub, sub_pt) > fo.width_pt - tp)
    sub_pt -= 0.5;
  const double head = fo.title ? 1.5 * title_pt + 1.5 * sub_pt + 0.4 * tp : 0.4 * tp;
  const double n = static_cast<double>(specs.size());
  const double panel_title = 1.5 * lp;  // each panel's title line above it
  const double bottom = 3 + gap + 1.2 * tp + 0.5 * lp + 1.2 * lp;  // x ticks and label
  const double between = 0.6 * tp;                                 // under each panel but the last
  const double xt_last = text_width_pt(font, tick_label(t_max), tp);
  // The panels' y ticks, and the left margin their widest label needs.
  auto build = [&](bool legend_above) {
    f.paths.clear(), f.circles.clear(), f.texts.clear(), f.data_boxes.clear();
    const double top =
        head + (legend_above ? row_h * static_cast<double>(legend.size()) + 0.3 * tp : 0);
    const double ph = (fo.height_pt - top - bottom - n * panel_title - (n - 1) * between) / n;
    if (ph < 24) return false;
    std::vector<std::vector<double>> yts;
    double ytw = 0;
    for (const auto& sp : specs) {
      yts.push_back(fitting_ticks(font, sp.v_lo, sp.v_hi, ph, tp, false));
      for (double v : yts.back()) ytw = std::max(ytw, text_width_pt(font, tick_label(v), tp));
    }
    const double L = 1.9 * lp + ytw + gap + 3, R = fo.width_pt - 0.8 * tp - 0.5 * xt_last;
    const auto tt = fitting_ticks(font, 0, t_max, R - L, tp, true);
    if (fo.title) {
      f.text({0.5 * tp, 1.2 * title_pt}, title, title_pt, pal.text, Align::Left, false, "title");
      f.text({0.5 * tp, 1.5 * title_pt + 1.1 * sub_pt}, sub, sub_pt, pal.muted, Align::Left, false,
             "title");
    }
    Box first{};
    for (std::size_t k = 0; k < specs.size(); ++k) {
      const auto& sp = specs[k];
      const double y0 = top + panel_title + static_cast<double>(k) * (ph + panel_title + between);
      const Box P{L, y0, R, y0 + ph};
      if (k == 0) first = P;
      auto X = [&](double t) { return P.x0 + P.width() * t / t_max; };
      auto Y = [&](double v) { return P.y1 - P.height() * (v - sp.v_lo) / (sp.v_hi - sp.v_lo); };
      f.clip_box = P;  // the last panel's; each panel's data is checked against its own box below
      f.text({P.x0, y0 - 0.45 * lp}, sp.title, lp, pal.text, Align::Left, false, "label");
      for (double v : yts[k]) {
        f.line({P.x0, Y(v)}, {P.x1, Y(v)}, pal.grid, 0.4);
        f.line({P.x0 - 3, Y(v)}, {P.x0, Y(v)}, pal.frame, 0.8);
        f.text({P.x0 - 3 - gap, Y(v) + 0.28 * tp}, tick_label(v), tp, pal.text, Align::Right, false,
               "tick");
      }
      for (double t : tt) {
        f.line({X(t), P.y0}, {X(t), P.y1}, pal.grid, 0.4);
        f.line({X(t), P.y1}, {X(t), P.y1 + (k + 1 == specs.size() ? 3 : 0)}, pal.frame, 0.8);
        if (k + 1 == specs.size())
          f.text({X(t), P.y1 + 3 + gap + 0.76 * tp}, tick_label(t), tp, pal.text, Align::Center,
                 false, "tick");
      }
      f.line({P.x0, P.y1}, {P.x1, P.y1}, pal.frame, 0.8);
      f.line({P.x0, P.y0}, {P.x0, P.y1}, pal.frame, 0.8);
      f.data_boxes.push_back(segment_box({P.x0, P.y1}, {P.x1, P.y1}, 0.4));
      f.data_boxes.push_back(segment_box({P.x0, P.y0}, {P.x0, P.y1}, 0.4));
      {
        std::string yl = sp.ylabel;
        double ylp = lp;
        while (ylp > 5 && text_width_pt(font, yl, ylp) > P.height()) ylp -= 0.5;
        f.text({1.06 * lp, (P.y0 + P.y1) / 2}, yl, ylp, pal.text, Align::Center, true, "label");
      }
      // Arrivals: dashed at the first collection, dotted at the first detection.
      for (std::size_t c = 0; c < r.clusters.size(); ++c) {
        const double tc = r.clusters[c].first_collection_time,
                     td = r.clusters[c].first_detection_time;
        if (!std::isnan(tc)) f.line({X(tc), P.y0}, {X(tc), P.y1}, cluster_color(c), 0.9, {3, 2});
        if (!std::isnan(td) && td != tc)
          f.line({X(td), P.y0}, {X(td), P.y1}, cluster_color(c), 0.9, {1, 1.5});
        for (double t : {tc, td})
          if (!std::isnan(t)) f.data_boxes.push_back(segment_box({X(t), P.y0}, {X(t), P.y1}, 0.5));
      }
      // The curve, decimated to four samples a point of width (each column's first,
      // lowest, highest and last), so a million samples stay a few thousand. A team's
      // members first, under the team's.
      const double cols = 4 * P.width();
      std::vector<std::pair<const std::vector<std::pair<double, double>>*, Rgba>> curves;
      if (sp.members)
        for (std::size_t m = 0; m < sp.members->size(); ++m)
          curves.emplace_back(&(*sp.members)[m], member_color(static_cast<std::int32_t>(m)));
      curves.emplace_back(sp.series, pal.text);
      for (const auto& [series, colour] : curves) {
        const auto& pts = *series;
        FigurePath curve;
        curve.stroke = colour, curve.width = 1.0;
        std::size_t i = 0;
        auto add = [&](double t, double v) {
          const Pt q{X(t), Y(std::clamp(v, sp.v_lo, sp.v_hi))};
          if (!curve.points.empty()) {
            if (sp.step) {
              const Pt corner{q.x, curve.points.back().y};
              f.data_boxes.push_back(segment_box(curve.points.back(), corner, 0.6));
              curve.points.push_back(corner);
            }
            f.data_boxes.push_back(segment_box(curve.points.back(), q, 0.6));
          }
          curve.points.push_back(q);
        };
        while (i < pts.size()) {
          const long col = static_cast<long>(pts[i].first / t_max * cols);
          std::size_t j = i, lo = i, hi = i;
          while (j < pts.size() && static_cast<long>(pts[j].first / t_max * cols) == col) {
            if (pts[j].second < pts[lo].second) lo = j;
            if (pts[j].second > pts[hi].second) hi = j;
            ++j;
          }
          const std::size_t keep[4] = {i, std::min(lo, hi), std::max(lo, hi), j - 1};
          for (int q = 0; q < 4; ++q)
            if (q == 0 || keep[q] != keep[q - 1]) add(pts[keep[q]].first, pts[keep[q]].second);
          i = j;
        }
        f.paths.push_back(curve);
      }
    }
    const Box& P = first;
    f.text({(L + R) / 2, fo.height_pt - 0.5 * lp}, "time (s)", lp, pal.text, Align::Center, false,
           "label");
    if (legend.empty()) return true;
    auto entry = [&](double x, double y, const Entry& e) {
      f.line({x, y - 0.3 * tp}, {x + swatch, y - 0.3 * tp}, e.color, 0.9, e.dash);
      f.text({x + swatch + 0.4 * tp, y}, e.text, tp, pal.text, Align::Left, false, "legend");
    };
    if (legend_above) {
      for (std::size_t k = 0; k < legend.size(); ++k)
        entry(0.5 * tp, head + row_h * static_cast<double>(k + 1), legend[k]);
      return true;
    }
    const std::vector<Pt> corners = {{P.x0 + 0.3 * tp, P.y0 + 0.3 * tp},
                                     {P.x1 - legend_w - 0.3 * tp, P.y1 - legend_h - 0.3 * tp},
                                     {P.x1 - legend_w - 0.3 * tp, P.y0 + 0.3 * tp},
                                     {P.x0 + 0.3 * tp, P.y1 - legend_h - 0.3 * tp}};
    if (const auto at = clear_corner(font, f, corners, legend_w, legend_h, P)) {
      const Box& box = *at;
      legend_frame(f, box, pal);
      for (std::size_t k = 0; k < legend.size(); ++k)
        entry(box.x0 + 0.4 * tp, box.y0 + row_h * static_cast<double>(k + 1), legend[k]);
      return true;
    }
    return false;
  };
  if (!build(false) && !build(true))
    throw RenderError(fmt::format("a {:.0f} x {:.0f} pt figure is too small for this run's charts",
                                  fo.width_pt, fo.height_pt));
  f.clip_box = {0, 0, f.width, f.height};  // every panel's data is inside its own axes
  return f;
}

Image Renderer::charts(const RunData& r) {
  return rasterize(run_charts_figure(r, run_figure()), opt_.figure.dpi);
}

Figure Renderer::sweep_chart_figure(const std::string& summary_csv, const std::string& metric,
                                    const std::string& axis, const std::string& series_axis,
                                    const FigureOptions& fo) {
  const Csv c = parse_summary(summary_csv);
  // Series: one per value of series_axis (or one), points (x, mean, ci), in numeric order.
  std::map<std::string, std::vector<std::array<double, 3>>, decltype(&numeric_less)> series(
      &numeric_less);
  for (std::size_t r = 0; r < c.t.rows.size(); ++r) {
    const double x = c.num(r, axis), m = c.num(r, metric + "_mean"),
                 ci = c.num(r, metric + "_ci95");
    if (!std::isfinite(x) || !std::isfinite(m)) continue;
    series[series_axis.empty() ? "" : c.t.rows[r][static_cast<std::size_t>(c.col(series_axis))]]
        .push_back({x, m, std::isfinite(ci) ? ci : 0});
  }
  if (series.empty()) throw RenderError(fmt::format("no finite {} values to chart", metric));
  LineChartSpec spec;
  spec.x_label = axis_label(axis);
  spec.y_label = axis_label(metric);
  spec.title = fmt::format("{} against {} (mean, 95% interval)", spec.y_label, spec.x_label);
  spec.title_short = fmt::format("{} against {}", spec.y_label, spec.x_label);
  std::size_t k = 0;
  for (auto& [name, pts] : series) {
    spec.series.push_back({name, series_color(k), pts});
    if (series.size() > 1) spec.legend.push_back({LegendEntry::Series, name, series_color(k), {}});
    ++k;
  }
  if (series.size() > 1) spec.legend_title = axis_label(series_axis);
  return line_chart_figure(*font_, palette(fo.theme), std::move(spec), fo);
}

Figure Renderer::ensemble_figure(const std::string& curves_csv, long point, const std::string& what,
                                 const FigureOptions& fo) {
  const Csv c = parse_summary(curves_csv);
  // The grid axes are the columns between `point` and `t`.
  std::vector<std::string> axes;
  for (std::size_t i = 1; i < c.t.header.size() && c.t.header[i] != "t"; ++i)
    axes.push_back(c.t.header[i]);
  c.col("t"), c.col("n"), c.col("rewards_mean"), c.col("rewards_ci95");
  std::size_t clusters = 0;
  while (c.t.column(fmt::format("reached_{}", clusters)) >= 0) ++clusters;
  // Rows by point, in file order (time order within a point).
  std::map<long, std::vector<std::size_t>> rows;
  for (std::size_t r = 0; r < c.t.rows.size(); ++r) {
    const double p = c.num(r, "point");
    if (!(p >= 0 && p == std::floor(p))) throw RenderError("curves.csv: a point is not an index");
    rows[static_cast<long>(p)].push_back(r);
  }
  auto where = [&](long p) {
    std::string s;
    for (const auto& a : axes) {
      const auto& v = c.t.rows[rows[p].front()][static_cast<std::size_t>(c.col(a))];
      s += (s.empty() ? "" : ", ") + fmt::format("{} = {}", a, v);
    }
    return s.empty() ? std::string("the sweep") : s;
  };
  auto rewards_series = [&](long p, Rgba col, std::string name) {
    LineSeries s{std::move(name), col, {}};
    for (std::size_t r : rows[p]) {
      const double t = c.num(r, "t"), m = c.num(r, "rewards_mean"), ci = c.num(r, "rewards_ci95");
      if (!std::isfinite(t) || !std::isfinite(m)) continue;
      const double h = std::isfinite(ci) ? ci : 0;
      s.pts.push_back({t, m, 0});
      s.band.push_back({m - h, m + h});
    }
    return s;
  };
  LineChartSpec spec;
  spec.x_label = "time (s)";
  if (point < 0) {
    if (what != "rewards") throw RenderError("the ensemble over every point is of rewards only");
    if (rows.size() > 6)
      throw RenderError(
          fmt::format("{} grid points are too many for one ensemble figure (six at "
                      "most; each point has its own)",
                      rows.size()));
    spec.y_label = "rewards collected";
    spec.title = "rewards collected over time (mean over the trials, 95% band)";
    spec.title_short = "rewards collected over time";
    std::size_t k = 0;
    for (const auto& [p, rs] : rows) {
      std::string name = where(p);
      if (axes.size() == 1) name = c.t.rows[rs.front()][static_cast<std::size_t>(c.col(axes[0]))];
      spec.series.push_back(rewards_series(p, series_color(k), name));
      spec.legend.push_back({LegendEntry::Line, name, series_color(k), {}});
      ++k;
    }
    if (axes.size() == 1) spec.legend_title = axis_label(axes[0]);
    return line_chart_figure(*font_, palette(fo.theme), std::move(spec), fo);
  }
  if (!rows.count(point)) throw RenderError(fmt::format("curves.csv has no grid point {}", point));
  const auto n = static_cast<long>(c.num(rows[point].front(), "n"));
  if (what == "rewards") {
    spec.y_label = "rewards collected";
    spec.title = fmt::format("rewards collected: {} ({} trials; mean, 95% band)", where(point), n);
    spec.title_short = fmt::format("rewards collected: {}", where(point));
    spec.series.push_back(rewards_series(point, palette(fo.theme).forage, "mean"));
  } else if (what == "arrivals") {
    if (clusters == 0) throw RenderError("the world has no clusters: there are no arrivals");
    spec.y_label = "fraction of trials that reached it";
    spec.y_label_short = "trials that reached it";
    spec.title = fmt::format("first arrivals: {} ({} trials; Wilson 95% bands)", where(point), n);
    spec.title_short = fmt::format("first arrivals: {}", where(point));
    for (std::size_t k = 0; k < clusters; ++k) {
      const std::string col = fmt::format("reached_{}", k);
      LineSeries s{fmt::format("cluster {}", k), cluster_color(k), {}};
      for (std::size_t r : rows[point]) {
        const double t = c.num(r, "t"), v = c.num(r, col), lo = c.num(r, col + "_lo"),
                     hi = c.num(r, col + "_hi");
        if (!std::isfinite(t) || !std::isfinite(v)) continue;
        s.pts.push_back({t, v, 0});
        s.band.push_back({std::isfinite(lo) ? lo : v, std::isfinite(hi) ? hi : v});
      }
      spec.series.push_back(std::move(s));
      spec.legend.push_back(
          {LegendEntry::Line, fmt::format("cluster {}", k), cluster_color(k), {}});
    }
  } else {
    throw RenderError(fmt::format("ensemble figure '{}' is not rewards or arrivals", what));
  }
  return line_chart_figure(*font_, palette(fo.theme), std::move(spec), fo);
}

Figure Renderer::mu_opt_figure(const std::string& study_dir, const FigureOptions& fo) {
  namespace fs = std::filesystem;
  const fs::path dir(study_dir);
  const CsvTable study = read_csv_file((dir / "study.csv").string());
  LineChartSpec spec;
  spec.x_label = axis_label("search.mu");
  spec.y_label = "search efficiency λη (visits per mean free path)";
  spec.y_label_short = "efficiency λη";
  spec.title = "The optimal Lévy exponent (means, 95% intervals; fitted peaks, bootstrap 95%)";
  spec.title_short = "The optimal Lévy exponent";
  for (std::size_t r = 0; r < study.rows.size(); ++r) {
    const double L = study.number(r, "lambda_over_rd");
    const Rgba col = series_color(r);
    const std::string sub =
        fmt::format("L{}", study.rows[r][static_cast<std::size_t>(study.column("lambda_over_rd"))]);
    const Csv c{read_csv_file((dir / sub / "summary.csv").string())};
    LineSeries s{fmt::format("λ/r_d = {:g}", L), col, {}};
    for (std::size_t i = 0; i < c.t.rows.size(); ++i) {
      const double mu = c.num(i, "search.mu"), m = c.num(i, "efficiency_mean"),
                   e = c.num(i, "efficiency_ci95");
      if (std::isfinite(mu) && std::isfinite(m))
        s.pts.push_back({mu, L * m, std::isfinite(e) ? L * e : 0});
    }
    spec.series.push_back(s);
    spec.legend.push_back({LegendEntry::Series, s.name, col, {}});
    const double opt = study.number(r, "mu_opt");
    if (std::isfinite(opt))
      spec.peaks.push_back({opt, study.number(r, "peak_lambda_eta"), study.number(r, "mu_opt_lo95"),
                            study.number(r, "mu_opt_hi95"), col});
    spec.vmarks.push_back({study.number(r, "predicted_1_over_ln"), col, {3, 2}});
    spec.vmarks.push_back({study.number(r, "predicted_1_over_ln2"), col, {1, 1.5}});
  }
  if (spec.series.empty()) throw RenderError((dir / "study.csv").string() + ": no rows");
  const Rgba ink = palette(fo.theme).text;
  spec.legend.push_back({LegendEntry::Peak, "fitted peak", ink, {}});
  spec.legend.push_back({LegendEntry::Line, "2 − 1/ln(λ/r_d)", ink, {3, 2}});
  spec.legend.push_back({LegendEntry::Line, "2 − 1/ln²(λ/r_d)", ink, {1, 1.5}});
  return line_chart_figure(*font_, palette(fo.theme), std::move(spec), fo);
}

Figure Renderer::sweep_heatmap_figure(const std::string& summary_csv, const std::string& metric,
                                      const std::string& xa, const std::string& ya,
                                      const FigureOptions& fo) {
  const Csv c = parse_summary(summary_csv);
  const Palette pal = palette(fo.theme);
  Font& font = *font_;
  std::vector<double> xs, ys;
  std::map<std::pair<double, double>, std::pair<double, double>> val;  // mean, ci95
  double lo = kInf, hi = -kInf;
  for (std::size_t r = 0; r < c.t.rows.size(); ++r) {
    const double x = c.num(r, xa), y = c.num(r, ya), v = c.num(r, metric + "_mean");
    const double ci = c.t.column(metric + "_ci95") >= 0 ? c.num(r, metric + "_ci95") : kNaN;
    xs.push_back(x), ys.push_back(y);
    val[{x, y}] = {v, ci};
    if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
  }
  auto uniq = [](std::vector<double>& v) {
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end()), v.end());
  };
  uniq(xs), uniq(ys);
  if (xs.empty() || ys.empty()) throw RenderError("no grid points to draw");
  if (!(hi > lo)) hi = lo + 1e-12;
  Figure f;
  f.width = fo.width_pt, f.height = fo.height_pt;
  f.background = pal.background;
  const double tp = fo.tick_pt, lp = fo.label_pt, gap = 0.5 * tp;
  double ytw = 0;
  for (double v : ys) ytw = std::max(ytw, text_width_pt(font, tick_label(v), tp));
  const auto bar_ticks = nice_ticks(lo, hi, 5);
  double btw = 0;
  for (double v : bar_ticks) btw = std::max(btw, text_width_pt(font, tick_label(v), tp));
  std::string title = fmt::format("{} (mean, ± 95% interval)", axis_label(metric));
  double title_pt = fo.title_pt;
  if (fo.title)
    while (title_pt > 5 && text_width_pt(font, title, title_pt) > fo.width_pt - 1.0 * tp)
      title_pt -= 0.5;
  const double title_h = fo.title ? 1.8 * title_pt : 0.6 * tp;
  const double L = 1.9 * lp + ytw + gap + 3;
  const double B = 3 + gap + 1.2 * tp + 0.5 * lp + 1.2 * lp;
  const double bar_w = 0.9 * tp, R = 0.8 * tp + bar_w + 3 + gap + btw + gap + 1.3 * lp;
  const Box P{L, title_h + 0.6 * tp, fo.width_pt - R, fo.height_pt - B};
  if (P.width() < 60 || P.height() < 40)
    throw RenderError(fmt::format("a {:.0f} x {:.0f} pt figure is too small for this heatmap",
                                  fo.width_pt, fo.height_pt));
  f.clip_box = P;
  const double cw = P.width() / static_cast<double>(xs.size()),
               ch = P.height() / static_cast<double>(ys.size());
  // Cell text: the mean, and the interval below it, as large as fits (5 pt at least).
  auto cell_label = [](double m) { return fmt::format("{:.3g}", m); };
  auto ci_label = [](double e) { return fmt::format("±{:.2g}", e); };
  double cell_pt = tp;
  for (const auto& [k, v] : val) {
    const double need = std::max(text_width_pt(font, cell_label(v.first), 1),
                                 text_width_pt(font, ci_label(v.second), 1));
    cell_pt = std::min(cell_pt, 0.85 * cw / std::max(need, 1e-9));
  }
  cell_pt = std::min(cell_pt, ch / 2.8);
  const bool cell_text = cell_pt >= 4.5;
  for (std::size_t i = 0; i < xs.size(); ++i)
    for (std::size_t j = 0; j < ys.size(); ++j) {
      const auto it = val.find({xs[i], ys[j]});
      const bool ok = it != val.end() && std::isfinite(it->second.first);
      const Rgba col = ok ? viridis((it->second.first - lo) / (hi - lo)) : pal.grid;
      const double cx = P.x0 + cw * static_cast<double>(i),
                   cy = P.y1 - ch * static_cast<double>(j + 1);
      FigurePath cell;
      cell.points = {{cx, cy}, {cx + cw, cy}, {cx + cw, cy + ch}, {cx, cy + ch}};
      cell.closed = true, cell.fill = col;
      f.paths.push_back(cell);
      if (!ok || !cell_text) continue;
      const Rgba ink = luminance(col) < 0.5 ? Rgba{255, 255, 255, 255} : Rgba{0, 0, 0, 255};
      const bool ci = std::isfinite(it->second.second);
      const double mid = cy + ch / 2;
      f.text({cx + cw / 2, ci ? mid - 0.15 * cell_pt : mid + 0.35 * cell_pt},
             cell_label(it->second.first), cell_pt, ink, Align::Center, false, "cell");
      if (ci)
        f.text({cx + cw / 2, mid + 1.05 * cell_pt}, ci_label(it->second.second), cell_pt * 0.85,
               ink, Align::Center, false, "cell");
    }
  for (std::size_t i = 0; i < xs.size(); ++i) {
    const double x = P.x0 + cw * (static_cast<double>(i) + 0.5);
    f.line({x, P.y1}, {x, P.y1 + 3}, pal.frame, 0.8);
    if (xs.size() <= 12 || i % ((xs.size() + 11) / 12) == 0)
      f.text({x, P.y1 + 3 + gap + 0.76 * tp}, tick_label(xs[i]), tp, pal.text, Align::Center, false,
             "tick");
  }
  for (std::size_t j = 0; j < ys.size(); ++j) {
    const double y = P.y1 - ch * (static_cast<double>(j) + 0.5);
    f.line({P.x0 - 3, y}, {P.x0, y}, pal.frame, 0.8);
    f.text({P.x0 - 3 - gap, y + 0.28 * tp}, tick_label(ys[j]), tp, pal.text, Align::Right, false,
           "tick");
  }
  f.text({(P.x0 + P.x1) / 2, fo.height_pt - 0.5 * lp}, axis_label(xa), lp, pal.text, Align::Center,
         false, "label");
  f.text({1.06 * lp, (P.y0 + P.y1) / 2}, axis_label(ya), lp, pal.text, Align::Center, true,
         "label");
  if (fo.title)
    f.text({0.5 * tp, 1.25 * title_pt}, title, title_pt, pal.text, Align::Left, false, "title");
  // The colour bar: its own ticks and label.
  const double bx = P.x1 + 0.8 * tp;
  for (int k = 0; k < 64; ++k) {
    const double a = P.y0 + P.height() * k / 64.0, b = P.y0 + P.height() * (k + 1) / 64.0;
    FigurePath s;
    s.points = {{bx, a}, {bx + bar_w, a}, {bx + bar_w, b + 0.3}, {bx, b + 0.3}};
    s.closed = true, s.fill = viridis(1.0 - k / 63.0);
    f.paths.push_back(s);
  }
  f.data_boxes.push_back({bx, P.y0, bx + bar_w, P.y1});
  for (double v : bar_ticks) {
    const double y = P.y1 - P.height() * (v - lo) / (hi - lo);
    if (y < P.y0 - 0.01 || y > P.y1 + 0.01) continue;
    f.line({bx + bar_w, y}, {bx + bar_w + 3, y}, pal.frame, 0.8);
    f.text({bx + bar_w + 3 + gap, y + 0.28 * tp}, tick_label(v), tp, pal.text, Align::Left, false,
           "tick");
  }
  f.text({fo.width_pt - 0.4 * lp, (P.y0 + P.y1) / 2}, axis_label(metric), lp, pal.text,
         Align::Center, true, "label");
  return f;
}

Image Renderer::rasterize(const Figure& f, double dpi) {
  const double k = dpi / 72.0;
  const int W = static_cast<int>(std::lround(f.width * k)),
            H = static_cast<int>(std::lround(f.height * k));
  if (W < 16 || H < 16 || W > 16384 || H > 16384)
    throw RenderError(
        fmt::format("a {:.0f} x {:.0f} pt figure at {:g} dpi is {}x{} px, out of "
                    "range (16 to 16384 a side)",
                    f.width, f.height, dpi, W, H));
  gl_->begin(W, H, opt_.antialias ? 4 : 1);
  pixel_projection(W, H);
  clear(f.background);
  glEnable(GL_BLEND);
  glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
  Batch tris;
  bool clipped = false;
  // Flushes before the clip state changes, so the draw order stays the description's.
  auto use_clip = [&](bool clip) {
    if (clip == clipped) return;
    tris.draw(GL_TRIANGLES);
    tris.clear();
    clipped = clip;
    if (clip) {
      glEnable(GL_SCISSOR_TEST);
      const Box& c = f.clip_box;
      glScissor(static_cast<GLint>(std::floor(c.x0 * k)),
                static_cast<GLint>(std::floor(H - c.y1 * k)),
                static_cast<GLsizei>(std::ceil(c.width() * k)),
                static_cast<GLsizei>(std::ceil(c.height() * k)));
    } else {
      glDisable(GL_SCISSOR_TEST);
    }
  };
  auto stroke = [&](const std::vector<Pt>& pts, bool closed, double width, Rgba col,
                    const std::vector<double>& dash) {
    const std::size_t n = pts.size();
    const std::size_t segs = closed ? n : n - 1;
    double phase = 0;  // along the dash pattern, pt
    double period = 0;
    for (double d : dash) period += d;
    for (std::size_t i = 0; i < segs; ++i) {
      const Pt a = pts[i], b = pts[(i + 1) % n];
      const double len = std::hypot(b.x - a.x, b.y - a.y);
      if (dash.empty() || period <= 0) {
        thick_line(tris, a.x * k, a.y * k, b.x * k, b.y * k, width * k, col);
        continue;
      }
      // Walks the segment through the pattern's on and off pieces.
      double s = 0;
      while (s < len) {
        double at = std::fmod(phase, period), acc = 0;
        std::size_t j = 0;
        while (acc + dash[j] <= at) acc += dash[j], j = (j + 1) % dash.size();
        const double step = std::min(len - s, acc + dash[j] - at);
        if (j % 2 == 0) {
          const double u0 = s / len, u1 = (s + step) / len;
          thick_line(tris, (a.x + (b.x - a.x) * u0) * k, (a.y + (b.y - a.y) * u0) * k,
                     (a.x + (b.x - a.x) * u1) * k, (a.y + (b.y - a.y) * u1) * k, width * k, col);
        }
        s += step, phase += step;
      }
    }
  };
  for (int layer = 0; layer < 2; ++layer) {
    for (const auto& p : f.paths) {
      if (p.points.size() < 2 || p.layer != layer) continue;
      use_clip(p.clip);
      if (p.fill.a && p.band && p.points.size() >= 4) {
        // Quads between upper point i and the lower point under it: GL's fill rules cover
        // each sample once across shared edges, so a translucent band shows no seams.
        const std::size_t m = p.points.size() / 2, last = p.points.size() - 1;
        for (std::size_t i = 0; i + 1 < m; ++i) {
          const Pt a = p.points[i], b = p.points[i + 1], c = p.points[last - i - 1],
                   d = p.points[last - i];
          for (const Pt& q : {a, b, c, a, c, d}) tris.add(q.x * k, q.y * k, 0, p.fill);
        }
      } else if (p.fill.a && p.points.size() >= 3) {  // convex polygons (cells, boxes): a fan
        for (std::size_t i = 1; i + 1 < p.points.size(); ++i) {
          tris.add(p.points[0].x * k, p.points[0].y * k, 0, p.fill);
          tris.add(p.points[i].x * k, p.points[i].y * k, 0, p.fill);
          tris.add(p.points[i + 1].x * k, p.points[i + 1].y * k, 0, p.fill);
        }
      }
      if (p.stroke.a) stroke(p.points, p.closed, p.width, p.stroke, p.dash);
    }
    if (layer == 0 && !f.strips.empty()) {
      // Paths of up to millions of vertices: one GL line strip per run between breaks,
      // flat-shaded so each segment takes its own colour (the vertex it reaches). Opaque:
      // llvmpipe then writes samples without reading them.
      for (const auto& st : f.strips) {
        use_clip(st.clip);
        tris.draw(GL_TRIANGLES);
        tris.clear();
        Batch path;
        path.xyz.reserve(3 * st.points.size());
        path.rgba.reserve(4 * st.points.size());
        std::vector<GLint> first;
        std::vector<GLsizei> count;
        std::size_t b = 0;
        for (std::size_t i = 0; i < st.points.size(); ++i) {
          const bool brk = b < st.breaks.size() && st.breaks[b] == i;
          if (brk) ++b;
          if (i == 0 || brk) {
            first.push_back(static_cast<GLint>(path.xyz.size() / 3));
            count.push_back(0);
          }
          path.add(st.points[i].x * k, st.points[i].y * k, 0, st.colors[i]);
          ++count.back();
        }
        glDisable(GL_BLEND);
        glShadeModel(GL_FLAT);
        glLineWidth(static_cast<float>(std::max(1.0, st.width * k)));
        path.draw_strips(first, count);
        glShadeModel(GL_SMOOTH);
        glEnable(GL_BLEND);
      }
    }
    for (const auto& c : f.circles) {
      if (c.layer != layer) continue;
      use_clip(c.clip);
      if (c.fill.a) disc(tris, c.c.x * k, c.c.y * k, c.r * k, c.fill);
      if (c.stroke.a) {
        std::vector<Pt> ring;
        const int n = std::clamp(static_cast<int>(c.r * k * 0.8), 48, 720);
        for (int i = 0; i < n; ++i)
          ring.push_back({c.c.x + c.r * std::cos(2 * std::numbers::pi * i / n),
                          c.c.y + c.r * std::sin(2 * std::numbers::pi * i / n)});
        stroke(ring, true, c.width, c.stroke, c.dash);
      }
    }
  }
  use_clip(false);
  tris.draw(GL_TRIANGLES);
  Image img;
  img.width = W, img.height = H;
  img.rgba = gl_->end();
  for (const auto& t : f.texts)
    font_->draw(img, t.at.x * k, t.at.y * k, t.text,
                std::max(1, static_cast<int>(std::lround(t.size * k))), t.color, t.align,
                t.vertical);
  return img;
}

FigureOptions Renderer::figure_options() const {
  FigureOptions fo;
  fo.theme = opt_.theme;
  return fo;
}

Image Renderer::sweep_chart(const std::string& summary_csv, const std::string& metric,
                            const std::string& axis, const std::string& series_axis) {
  const FigureOptions fo = figure_options();
  return rasterize(sweep_chart_figure(summary_csv, metric, axis, series_axis, fo), fo.dpi);
}

Image Renderer::sweep_heatmap(const std::string& summary_csv, const std::string& metric,
                              const std::string& xa, const std::string& ya) {
  const FigureOptions fo = figure_options();
  return rasterize(sweep_heatmap_figure(summary_csv, metric, xa, ya, fo), fo.dpi);
}

Rgba figure_series_color(std::size_t k) {
  return series_color(k);
}

std::vector<std::string> write_figure(Renderer& r, const Figure& f, const std::string& stem,
                                      const std::vector<std::string>& formats, double dpi) {
  std::vector<std::string> out;
  for (const auto& fmt_name : formats) {
    const std::string path = stem + "." + fmt_name;
    if (fmt_name == "png")
      write_png(path, r.rasterize(f, dpi));
    else if (fmt_name == "svg")
      write_svg(path, f);
    else if (fmt_name == "pdf")
      write_pdf(path, f);
    else
      throw RenderError(fmt::format("format '{}' is not png, svg or pdf", fmt_name));
    out.push_back(path);
  }
  return out;
}

std::vector<std::string> Renderer::render_all(const RunData& r, const std::string& out_dir) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw RenderError(fmt::format("{}: cannot create folder: {}", out_dir, ec.message()));
  std::vector<std::string> out;
  auto save = [&](const std::string& name, const Image& img) {
    const std::string p = (std::filesystem::path(out_dir) / name).string();
    write_png(p, img);
    out.push_back(p);
  };
  for (auto& p : write_figure(*this, top_figure(r, run_figure()),
                              (std::filesystem::path(out_dir) / "top").string(), opt_.formats,
                              opt_.figure.dpi))
    out.push_back(std::move(p));
  if (r.world.dimensions == 3 || opt_.view3d_for_2d) save("view3d.png", perspective_view(r));
  for (auto& p : write_figure(*this, run_charts_figure(r, run_figure()),
                              (std::filesystem::path(out_dir) / "charts").string(), opt_.formats,
                              opt_.figure.dpi))
    out.push_back(std::move(p));
  return out;
}

// Draws an animation's frames: the top view's figure is laid out once, and each frame
// moves what moves in a copy of it.
class Renderer::FrameMaker {
 public:
  FrameMaker(Renderer& rr, const RunData& r, const AnimationOptions& o) : rr_(rr), r_(r), o_(o) {
    if (r.trajectory.size() < 2 || !(r.trajectory.back().t > 0))
      throw RenderError(
          "the run has nothing to animate (its trajectory has fewer than two rows, or lasts 0 s)");
    if (team_size(r) > 1)
      throw RenderError(
          "animations follow one searcher: a team's run is not supported yet (its still "
          "pictures are: levysim render without --animate)");
    t_end_ = r.trajectory.back().t;
    // The top view as a figure W x H px: 5.4 inches high at 1080 px (200 dpi), so its
    // type keeps the proportions of a 1080p frame at any size.
    fo_ = rr.run_figure();
    fo_.dpi = 200.0 * o.height / 1080.0;
    fo_.width_pt = o.width * 72.0 / fo_.dpi, fo_.height_pt = o.height * 72.0 / fo_.dpi;
    if (!o.view3d) {
      base_ = rr.top_figure_impl(r, fo_, &anim_);
      anim_.t_end = t_end_;
      anim_.pal = palette(fo_.theme);
    }
  }
  Image operator()(double t) {
    if (o_.view3d) {
      Camera cam = rr_.opt_.camera;
      cam.azimuth_deg += o_.orbit_deg * std::clamp(t / t_end_, 0.0, 1.0);
      return rr_.perspective_at(r_, cam, o_.width, o_.height, t);
    }
    Figure f = base_;
    rr_.top_frame_into(f, anim_, r_, t);
    Image img = rr_.rasterize(f, fo_.dpi);
    if (img.width != o_.width || img.height != o_.height)
      throw RenderError(fmt::format("internal: a {}x{} frame for a {}x{} video", img.width,
                                    img.height, o_.width, o_.height));
    return img;
  }

 private:
  Renderer& rr_;
  const RunData& r_;
  const AnimationOptions& o_;
  double t_end_ = 0;
  FigureOptions fo_;
  TopAnimation anim_;
  Figure base_;
};

Image Renderer::animation_frame(const RunData& r, const AnimationOptions& o, double t) {
  FrameMaker make(*this, r, o);
  return make(t);
}

AnimationResult Renderer::animate(const RunData& r, const AnimationOptions& o,
                                  const std::function<bool(std::int64_t, std::int64_t)>& progress) {
  FrameMaker make(*this, r, o);  // refuses a run with nothing to animate
  const double t_end = r.trajectory.back().t;
  AnimationResult out;
  const double frames_d = o.frame_count(t_end);
  if (!(frames_d >= AnimationOptions::kMinFrames && frames_d <= AnimationOptions::kMaxFrames))
    throw RenderError(fmt::format(
        "{:.0f} frames ({:g} s of video at {:g} frames per second) is out of range ({:g} to {:g})",
        frames_d, frames_d / o.fps, o.fps, AnimationOptions::kMinFrames,
        AnimationOptions::kMaxFrames));
  const auto n = static_cast<std::int64_t>(frames_d);
  out.duration = static_cast<double>(n) / o.fps;
  out.speedup = t_end * o.fps / static_cast<double>(n - 1);
  auto time_of = [&](std::int64_t i) { return t_end * static_cast<double>(i) / (n - 1); };
  auto frame = [&](std::int64_t i) { return make(time_of(i)); };
  // A GIF's one palette comes from the first and the last frame: every colour the
  // animation draws is in one of them (rewards in the first, the whole path in the last).
  std::vector<Image> samples;
  std::vector<const Image*> sample_ptrs;
  if (video_format_of(o.path) == VideoFormat::Gif) {
    samples.push_back(frame(0));
    samples.push_back(frame(n - 1));
    for (const auto& im : samples) sample_ptrs.push_back(&im);
  }
  VideoWriter video(o.path, o.width, o.height, o.fps, sample_ptrs);
  out.encoder = video.encoder();
  for (std::int64_t i = 0; i < n; ++i) {
    video.write(i == 0 && !samples.empty() ? samples[0] : frame(i));
    if (i == 0) samples.clear();
    if (progress && !progress(i + 1, n)) {
      out.interrupted = true;
      return out;  // the writer removes its partial file
    }
  }
  video.finish();
  out.frames = video.frames();
  return out;
}

}  // namespace levysim

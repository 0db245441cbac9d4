#pragma once
/// @file figure.hpp
/// A 2D figure as a description, drawn by more than one back end: SVG (written directly,
/// so text stays text), PDF (Cairo) and raster (OpenGL through OSMesa, text by FreeType).
/// A chart is built once as a Figure; every format comes from that one description.
///
/// Units: points (1/72 inch), origin at the top-left corner, y down. Sizes are physical:
/// a Figure of 252 x 187 pt is a 3.5 x 2.6 inch figure at any resolution, and its text
/// keeps its point size in print.

#include <fmt/format.h>

#include <stdexcept>
#include <string>
#include <vector>

#include "levysim/render/image.hpp"

namespace levysim {

struct Pt {
  double x = 0, y = 0;
};

/// A text box in points: where text (or data) sits, for the overlap rule.
struct Box {
  double x0 = 0, y0 = 0, x1 = 0, y1 = 0;
  bool intersects(const Box& o) const { return x0 < o.x1 && o.x0 < x1 && y0 < o.y1 && o.y0 < y1; }
  double width() const { return x1 - x0; }
  double height() const { return y1 - y0; }
};

struct FigurePath {
  std::vector<Pt> points;
  bool closed = false;
  Rgba stroke{0, 0, 0, 0};   ///< alpha 0: no outline
  Rgba fill{0, 0, 0, 0};     ///< alpha 0: no fill
  double width = 1;          ///< pt
  std::vector<double> dash;  ///< on, off lengths in pt; empty: solid
  bool clip = false;         ///< clipped to Figure::clip_box (data drawn inside the axes)
  int layer = 0;             ///< 0, or 1: drawn after every layer-0 item (markers on top)
  /// A band (a filled interval around a curve): `points` are its upper edge left to right,
  /// then its lower edge right to left, one lower point under each upper one. The raster
  /// back end fills it quad by quad (it fans only convex polygons); SVG and PDF fill the
  /// polygon.
  bool band = false;
};

/// A polyline whose segments each have a colour (segment i runs from points[i - 1] to
/// points[i] in colors[i]): a searcher's path, coloured by mode or time. `breaks` lists
/// the indices where a new run starts (a periodic wrap): no segment leads to them.
struct FigureStrip {
  std::vector<Pt> points;
  std::vector<Rgba> colors;  ///< one per point; colors[0] unused
  std::vector<std::size_t> breaks;
  double width = 0.5;  ///< pt
  bool clip = false;
};

struct FigureCircle {
  Pt c;
  double r = 1;  ///< pt
  Rgba stroke{0, 0, 0, 0}, fill{0, 0, 0, 0};
  double width = 1;
  std::vector<double> dash;
  bool clip = false;
  int layer = 0;
};

struct FigureText {
  Pt at;  ///< the anchor on the baseline (rotated with the text)
  std::string text;
  double size = 8;  ///< pt
  Rgba color{0, 0, 0, 255};
  Align align = Align::Left;
  bool vertical = false;  ///< turned 90 degrees counter-clockwise, reading upwards
  bool bold = false;
  std::string role;  ///< "tick", "label", "title", "legend", "cell": what the tests check
};

struct Figure {
  double width = 252, height = 187;  ///< pt
  Rgba background{255, 255, 255, 255};
  Box clip_box{0, 0, 0, 0};  ///< the plot area clipped paths and circles stay inside
  std::vector<FigurePath> paths;
  std::vector<FigureStrip> strips;
  std::vector<FigureCircle> circles;
  std::vector<FigureText> texts;
  /// Boxes of the plotted data (curves, error bars, markers): labels must not cross them.
  std::vector<Box> data_boxes;
  /// Draw order: for layer 0 then 1, paths, strips (layer 0 only), circles; then texts;
  /// each in insertion order.

  void line(Pt a, Pt b, Rgba c, double width, std::vector<double> dash = {}, bool clip = false);
  FigureText& text(Pt at, std::string s, double size, Rgba c, Align a = Align::Left,
                   bool vertical = false, std::string role = "");
};

/// How a figure's text measures: the advance width of `text` at `size` pt in DejaVu Sans
/// (FreeType, through Font). Used for layout and for the overlap rule.
double text_width_pt(Font& font, const std::string& text, double size);
/// The box a text item covers (ascent 0.76 and descent 0.24 of its size, DejaVu Sans).
Box text_box(Font& font, const FigureText& t);

/// Figure sizes: "3.5x2.6in", "89x66mm", "252x187pt". Throws std::invalid_argument.
struct FigureSize {
  double width_pt = 0, height_pt = 0;
};
/// Inline: the CLI checks --figsize before it loads the render module.
inline FigureSize parse_figsize(const std::string& s) {
  auto bad = [&](const std::string& why) {
    return std::invalid_argument(fmt::format(
        "--figsize '{}': {} (write WIDTHxHEIGHT with a unit: 3.5x2.6in, 89x66mm or 252x187pt)", s,
        why));
  };
  std::string unit;
  double factor = 0;
  for (auto [u, f] : {std::pair{"in", 72.0}, {"mm", 72.0 / 25.4}, {"cm", 72.0 / 2.54}, {"pt", 1.0}})
    if (s.size() > 2 && s.ends_with(u)) unit = u, factor = f;
  if (unit.empty()) throw bad("no unit");
  const std::string body = s.substr(0, s.size() - 2);
  const auto x = body.find('x');
  if (x == std::string::npos) throw bad("no 'x' between width and height");
  double w = 0, h = 0;
  try {
    std::size_t a = 0, b = 0;
    w = std::stod(body.substr(0, x), &a);
    h = std::stod(body.substr(x + 1), &b);
    if (a != x || b != body.size() - x - 1) throw bad("not two numbers");
  } catch (const std::logic_error&) {
    throw bad("not two numbers");
  }
  FigureSize f{w * factor, h * factor};
  // A page's worth at most: 1 to 40 inches a side.
  if (!(f.width_pt >= 72 && f.height_pt >= 72 && f.width_pt <= 2880 && f.height_pt <= 2880))
    throw bad("each side must be from 1 to 40 inches");
  return f;
}

/// A strip's runs of one colour (point indices first..last), in order.
struct StripRun {
  std::size_t first, last;
  Rgba color;
};
std::vector<StripRun> strip_runs(const FigureStrip& strip);

/// SVG 1.1 with <text> elements (font DejaVu Sans); atomically written. Throws RenderError.
void write_svg(const std::string& path, const Figure& f);
std::string svg_text(const Figure& f);
/// PDF through Cairo (fonts embedded as subsets); atomically written. Throws RenderError.
void write_pdf(const std::string& path, const Figure& f);

}  // namespace levysim

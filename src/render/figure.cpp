#include "levysim/render/figure.hpp"

#include <cairo-pdf.h>
#include <cairo.h>
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <stdexcept>

#include "levysim/render/gl_context.hpp"

namespace levysim {

void Figure::line(Pt a, Pt b, Rgba c, double w, std::vector<double> dash, bool clip) {
  FigurePath p;
  p.points = {a, b};
  p.stroke = c;
  p.width = w;
  p.dash = std::move(dash);
  p.clip = clip;
  paths.push_back(std::move(p));
}

FigureText& Figure::text(Pt at, std::string s, double size, Rgba c, Align a, bool vertical,
                         std::string role) {
  FigureText t;
  t.at = at;
  t.text = std::move(s);
  t.size = size;
  t.color = c;
  t.align = a;
  t.vertical = vertical;
  t.role = std::move(role);
  texts.push_back(std::move(t));
  return texts.back();
}

double text_width_pt(Font& font, const std::string& text, double size) {
  // Measured at 100 px per em and scaled: FreeType's hinting at small sizes would
  // otherwise round the advance.
  return font.width(text, 100) * size / 100.0;
}

Box text_box(Font& font, const FigureText& t) {
  const double w = text_width_pt(font, t.text, t.size);
  const double start = t.align == Align::Left ? 0 : t.align == Align::Center ? -w / 2 : -w;
  const double asc = 0.76 * t.size, desc = 0.24 * t.size;
  if (!t.vertical) return {t.at.x + start, t.at.y - asc, t.at.x + start + w, t.at.y + desc};
  // Reading upwards: the text runs along -y from the anchor, its top towards -x.
  return {t.at.x - asc, t.at.y - start - w, t.at.x + desc, t.at.y - start};
}

namespace {

std::string color(Rgba c) {
  return fmt::format("#{:02x}{:02x}{:02x}", c.r, c.g, c.b);
}

std::string escape(const std::string& s) {
  std::string o;
  for (char ch : s) {
    switch (ch) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += ch;
    }
  }
  return o;
}

// 1/100 pt (3.5 um on paper), trailing zeros dropped: a million-vertex path stays a
// file that viewers open.
std::string num(double v) {
  std::string t = fmt::format("{:.2f}", v);
  while (t.back() == '0') t.pop_back();
  if (t.back() == '.') t.pop_back();
  return t == "-0" ? "0" : t;
}

std::string paint(const char* what, Rgba c) {
  if (c.a == 0) return fmt::format(" {}=\"none\"", what);
  std::string s = fmt::format(" {}=\"{}\"", what, color(c));
  if (c.a != 255) s += fmt::format(" {}-opacity=\"{:.3f}\"", what, c.a / 255.0);
  return s;
}

std::string dash_attr(const std::vector<double>& d) {
  if (d.empty()) return "";
  std::string s = " stroke-dasharray=\"";
  for (std::size_t i = 0; i < d.size(); ++i) {
    if (i) s += ',';
    s += num(d[i]);
  }
  return s + "\"";
}

void write_atomically(const std::string& path, const std::string& bytes) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) throw RenderError(fmt::format("{}: cannot write", path));
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw RenderError(fmt::format("{}: cannot write: {}", path, ec.message()));
}

}  // namespace

std::vector<StripRun> strip_runs(const FigureStrip& k) {
  // Consecutive segments of one colour become one polyline: segment i (ending at point i)
  // has colors[i]; a break at i starts a new run there.
  std::vector<StripRun> runs;
  std::size_t b = 0;
  for (std::size_t i = 1; i < k.points.size(); ++i) {
    while (b < k.breaks.size() && k.breaks[b] < i) ++b;
    if (b < k.breaks.size() && k.breaks[b] == i) continue;  // no segment leads to a break
    if (!runs.empty() && runs.back().last == i - 1 && runs.back().color == k.colors[i])
      runs.back().last = i;
    else
      runs.push_back({i - 1, i, k.colors[i]});
  }
  return runs;
}

std::string svg_text(const Figure& f) {
  std::string s = fmt::format(
      "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
      "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"{0}pt\" "
      "height=\"{1}pt\" viewBox=\"0 0 {0} {1}\">\n",
      num(f.width), num(f.height));
  const Box& c = f.clip_box;
  s += fmt::format(
      "<defs><clipPath id=\"plot\"><rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\"/>"
      "</clipPath></defs>\n",
      num(c.x0), num(c.y0), num(c.width()), num(c.height()));
  s += fmt::format("<rect width=\"100%\" height=\"100%\"{}/>\n", paint("fill", f.background));
  for (int layer = 0; layer < 2; ++layer) {
    for (const auto& p : f.paths) {
      if (p.layer != layer) continue;
      std::string d;
      for (std::size_t i = 0; i < p.points.size(); ++i)
        d += fmt::format("{}{} {}", i ? " L" : "M", num(p.points[i].x), num(p.points[i].y));
      if (p.closed) d += " Z";
      s += fmt::format("<path d=\"{}\"{}{} stroke-width=\"{}\"{} stroke-linejoin=\"round\"{}/>\n",
                       d, paint("fill", p.fill), paint("stroke", p.stroke), num(p.width),
                       dash_attr(p.dash), p.clip ? " clip-path=\"url(#plot)\"" : "");
    }
    if (layer == 0)
      for (const auto& k : f.strips)
        for (const auto& run : strip_runs(k)) {
          std::string d;
          for (std::size_t i = run.first; i <= run.last; ++i)
            // After the first pair, pairs are implicit line-tos (SVG 1.1, 8.3.2).
            d += fmt::format("{}{} {}", i == run.first ? "M" : " ", num(k.points[i].x),
                             num(k.points[i].y));
          s += fmt::format(
              "<path d=\"{}\" fill=\"none\"{} stroke-width=\"{}\" stroke-linejoin=\"round\" "
              "stroke-linecap=\"round\"{}/>\n",
              d, paint("stroke", run.color), num(k.width),
              k.clip ? " clip-path=\"url(#plot)\"" : "");
        }
    for (const auto& k : f.circles) {
      if (k.layer != layer) continue;
      s += fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"{}\"{}{} stroke-width=\"{}\"{}{}/>\n",
                       num(k.c.x), num(k.c.y), num(k.r), paint("fill", k.fill),
                       paint("stroke", k.stroke), num(k.width), dash_attr(k.dash),
                       k.clip ? " clip-path=\"url(#plot)\"" : "");
    }
  }
  for (const auto& t : f.texts) {
    const char* anchor = t.align == Align::Left     ? "start"
                         : t.align == Align::Center ? "middle"
                                                    : "end";
    const std::string rot =
        t.vertical ? fmt::format(" transform=\"rotate(-90 {} {})\"", num(t.at.x), num(t.at.y)) : "";
    s += fmt::format(
        "<text x=\"{}\" y=\"{}\" font-family=\"DejaVu Sans\" font-size=\"{}\"{}{} "
        "text-anchor=\"{}\"{}>{}</text>\n",
        num(t.at.x), num(t.at.y), num(t.size), paint("fill", t.color),
        t.bold ? " font-weight=\"bold\"" : "", anchor, rot, escape(t.text));
  }
  return s + "</svg>\n";
}

void write_svg(const std::string& path, const Figure& f) {
  write_atomically(path, svg_text(f));
}

namespace {

void source(cairo_t* cr, Rgba c) {
  cairo_set_source_rgba(cr, c.r / 255.0, c.g / 255.0, c.b / 255.0, c.a / 255.0);
}

void stroke_style(cairo_t* cr, double width, const std::vector<double>& dash) {
  cairo_set_line_width(cr, width);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  cairo_set_dash(cr, dash.empty() ? nullptr : dash.data(), static_cast<int>(dash.size()), 0);
}

void begin_clip(cairo_t* cr, const Figure& f, bool clip) {
  cairo_save(cr);
  if (clip) {
    cairo_rectangle(cr, f.clip_box.x0, f.clip_box.y0, f.clip_box.width(), f.clip_box.height());
    cairo_clip(cr);
  }
}

void fill_and_stroke(cairo_t* cr, Rgba fill, Rgba stroke, double width,
                     const std::vector<double>& dash) {
  if (fill.a) {
    source(cr, fill);
    stroke.a ? cairo_fill_preserve(cr) : cairo_fill(cr);
  }
  if (stroke.a) {
    source(cr, stroke);
    stroke_style(cr, width, dash);
    cairo_stroke(cr);
  }
  cairo_new_path(cr);
}

cairo_status_t append(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

}  // namespace

void write_pdf(const std::string& path, const Figure& f) {
  std::string bytes;
  cairo_surface_t* surface = cairo_pdf_surface_create_for_stream(append, &bytes, f.width, f.height);
  cairo_pdf_surface_set_metadata(surface, CAIRO_PDF_METADATA_CREATOR, "levysim");
  cairo_t* cr = cairo_create(surface);
  source(cr, f.background);
  cairo_paint(cr);
  for (int layer = 0; layer < 2; ++layer) {
    for (const auto& p : f.paths) {
      if (p.points.empty() || p.layer != layer) continue;
      begin_clip(cr, f, p.clip);
      cairo_move_to(cr, p.points[0].x, p.points[0].y);
      for (std::size_t i = 1; i < p.points.size(); ++i)
        cairo_line_to(cr, p.points[i].x, p.points[i].y);
      if (p.closed) cairo_close_path(cr);
      fill_and_stroke(cr, p.fill, p.stroke, p.width, p.dash);
      cairo_restore(cr);
    }
    if (layer == 0)
      for (const auto& k : f.strips) {
        begin_clip(cr, f, k.clip);
        cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
        for (const auto& run : strip_runs(k)) {
          cairo_move_to(cr, k.points[run.first].x, k.points[run.first].y);
          for (std::size_t i = run.first + 1; i <= run.last; ++i)
            cairo_line_to(cr, k.points[i].x, k.points[i].y);
          fill_and_stroke(cr, Rgba{0, 0, 0, 0}, run.color, k.width, {});
        }
        cairo_restore(cr);
      }
    for (const auto& k : f.circles) {
      if (k.layer != layer) continue;
      begin_clip(cr, f, k.clip);
      cairo_new_sub_path(cr);
      cairo_arc(cr, k.c.x, k.c.y, k.r, 0, 2 * std::numbers::pi);
      fill_and_stroke(cr, k.fill, k.stroke, k.width, k.dash);
      cairo_restore(cr);
    }
  }
  for (const auto& t : f.texts) {
    cairo_save(cr);
    cairo_select_font_face(cr, "DejaVu Sans", CAIRO_FONT_SLANT_NORMAL,
                           t.bold ? CAIRO_FONT_WEIGHT_BOLD : CAIRO_FONT_WEIGHT_NORMAL);
    cairo_set_font_size(cr, t.size);
    cairo_text_extents_t e;
    cairo_text_extents(cr, t.text.c_str(), &e);
    const double shift = t.align == Align::Left     ? 0
                         : t.align == Align::Center ? -e.x_advance / 2
                                                    : -e.x_advance;
    cairo_translate(cr, t.at.x, t.at.y);
    if (t.vertical) cairo_rotate(cr, -std::numbers::pi / 2);
    cairo_move_to(cr, shift, 0);
    source(cr, t.color);
    cairo_show_text(cr, t.text.c_str());
    cairo_restore(cr);
  }
  cairo_destroy(cr);
  cairo_surface_finish(surface);
  const cairo_status_t st = cairo_surface_status(surface);
  cairo_surface_destroy(surface);
  if (st != CAIRO_STATUS_SUCCESS)
    throw RenderError(
        fmt::format("{}: Cairo could not write the PDF: {}", path, cairo_status_to_string(st)));
  write_atomically(path, bytes);
}

}  // namespace levysim

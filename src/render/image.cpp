#include "levysim/render/image.hpp"

#include <fmt/format.h>
#include <ft2build.h>
#include <png.h>
#include <unistd.h>
#include FT_FREETYPE_H

#include <cmath>
#include <csetjmp>
#include <cstdio>
#include <filesystem>

#include "levysim/io/durable.hpp"
#include "levysim/render/gl_context.hpp"
#include "levysim/version.hpp"

namespace levysim {

Image::Image(int w, int h, Rgba fill)
    : width(w), height(h), rgba(static_cast<std::size_t>(w) * h * 4) {
  for (std::size_t i = 0; i < rgba.size(); i += 4) {
    rgba[i] = fill.r, rgba[i + 1] = fill.g, rgba[i + 2] = fill.b, rgba[i + 3] = fill.a;
  }
}

Rgba Image::at(int x, int y) const {
  const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 4;
  return {rgba[i], rgba[i + 1], rgba[i + 2], rgba[i + 3]};
}

void Image::blend(int x, int y, Rgba c, double alpha) {
  if (x < 0 || y < 0 || x >= width || y >= height || alpha <= 0) return;
  const std::size_t i = (static_cast<std::size_t>(y) * width + x) * 4;
  const double a = std::min(1.0, alpha) * c.a / 255.0;
  rgba[i] = static_cast<std::uint8_t>(std::lround(rgba[i] * (1 - a) + c.r * a));
  rgba[i + 1] = static_cast<std::uint8_t>(std::lround(rgba[i + 1] * (1 - a) + c.g * a));
  rgba[i + 2] = static_cast<std::uint8_t>(std::lround(rgba[i + 2] * (1 - a) + c.b * a));
  rgba[i + 3] = std::max(rgba[i + 3], static_cast<std::uint8_t>(std::lround(255 * a)));
}

void write_png(const std::string& path, const Image& img) {
  const std::string tmp = fmt::format("{}.tmp.{}", path, ::getpid());
  FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw RenderError(fmt::format("{}: cannot open for writing", path));
  remember_temporary(tmp);
  png_structp png = png_create_write_struct(PNG_LIBPNG_VER_STRING, nullptr, nullptr, nullptr);
  png_infop info = png ? png_create_info_struct(png) : nullptr;
  if (!png || !info || setjmp(png_jmpbuf(png))) {
    png_destroy_write_struct(&png, &info);
    std::fclose(f);
    std::remove(tmp.c_str());
    forget_temporary(tmp);
    throw RenderError(fmt::format("{}: PNG encoding failed", path));
  }
  png_init_io(png, f);
  png_set_IHDR(png, info, static_cast<png_uint_32>(img.width), static_cast<png_uint_32>(img.height),
               8, PNG_COLOR_TYPE_RGB, PNG_INTERLACE_NONE, PNG_COMPRESSION_TYPE_DEFAULT,
               PNG_FILTER_TYPE_DEFAULT);
  // zlib level 3: half the time of the default 6 for 6% more bytes on these plots.
  png_set_compression_level(png, 3);
  // What made the picture, in its metadata.
  const std::string software = "levysim " + version_string();
  png_text text{};
  text.compression = PNG_TEXT_COMPRESSION_NONE;
  text.key = const_cast<char*>("Software");
  text.text = const_cast<char*>(software.c_str());
  png_set_text(png, info, &text, 1);
  png_write_info(png, info);
  png_set_filler(png, 0, PNG_FILLER_AFTER);  // drop our alpha byte: images are opaque
  std::vector<png_bytep> rows(static_cast<std::size_t>(img.height));
  for (int y = 0; y < img.height; ++y)
    rows[static_cast<std::size_t>(y)] =
        const_cast<png_bytep>(img.rgba.data() + static_cast<std::size_t>(y) * img.width * 4);
  png_write_image(png, rows.data());
  png_write_end(png, nullptr);
  png_destroy_write_struct(&png, &info);
  // On disk before the rename, and the folder after it (durable.hpp).
  const bool ok = std::fflush(f) == 0 && ::fsync(::fileno(f)) == 0;
  std::fclose(f);
  std::error_code ec;
  if (ok) std::filesystem::rename(tmp, path, ec);
  forget_temporary(tmp);
  if (!ok || ec) {
    std::filesystem::remove(tmp, ec);
    throw RenderError(fmt::format("{}: cannot write the file", path));
  }
  sync_parent_folder(path);
}

Image read_png(const std::string& path) {
  png_image im{};
  im.version = PNG_IMAGE_VERSION;
  if (!png_image_begin_read_from_file(&im, path.c_str()))
    throw RenderError(fmt::format("{}: cannot read PNG: {}", path, im.message));
  im.format = PNG_FORMAT_RGBA;
  Image out(static_cast<int>(im.width), static_cast<int>(im.height));
  if (!png_image_finish_read(&im, nullptr, out.rgba.data(), 0, nullptr))
    throw RenderError(fmt::format("{}: cannot decode PNG: {}", path, im.message));
  return out;
}

struct Font::Impl {
  FT_Library lib = nullptr;
  FT_Face face = nullptr;
  int size = 0;
  void set_size(int px) {
    if (px != size) FT_Set_Pixel_Sizes(face, 0, static_cast<FT_UInt>(px)), size = px;
  }
};

namespace {

// UTF-8 to code points; malformed bytes become U+FFFD.
std::vector<char32_t> decode_utf8(const std::string& s) {
  std::vector<char32_t> out;
  for (std::size_t i = 0; i < s.size();) {
    const auto c = static_cast<unsigned char>(s[i]);
    int n = c < 0x80 ? 0 : (c >> 5) == 6 ? 1 : (c >> 4) == 14 ? 2 : (c >> 3) == 30 ? 3 : -1;
    if (n < 0 || i + n >= s.size() + (n == 0 ? 1 : 0)) {
      out.push_back(0xFFFD);
      ++i;
      continue;
    }
    char32_t cp = n == 0 ? c : c & (0x3F >> n);
    for (int k = 1; k <= n; ++k) cp = (cp << 6) | (static_cast<unsigned char>(s[i + k]) & 0x3F);
    out.push_back(cp);
    i += static_cast<std::size_t>(n) + 1;
  }
  return out;
}

}  // namespace

Font::Font(const std::string& path) : impl_(std::make_unique<Impl>()) {
  if (FT_Init_FreeType(&impl_->lib)) throw RenderError("cannot initialise FreeType");
  std::vector<std::string> tried;
  const std::vector<std::string> candidates =
      path.empty() ? std::vector<std::string>{"/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
                                              "/usr/share/fonts/TTF/DejaVuSans.ttf",
                                              "/usr/local/share/fonts/DejaVuSans.ttf"}
                   : std::vector<std::string>{path};
  for (const auto& p : candidates) {
    if (FT_New_Face(impl_->lib, p.c_str(), 0, &impl_->face) == 0) return;
    tried.push_back(p);
  }
  FT_Done_FreeType(impl_->lib);
  throw RenderError(
      fmt::format("no usable font (tried {}); install fonts-dejavu-core", fmt::join(tried, ", ")));
}

Font::~Font() {
  FT_Done_Face(impl_->face);
  FT_Done_FreeType(impl_->lib);
}

int Font::width(const std::string& text, int px) {
  impl_->set_size(px);
  long w = 0;
  for (char32_t cp : decode_utf8(text))
    if (FT_Load_Char(impl_->face, cp, FT_LOAD_DEFAULT) == 0) w += impl_->face->glyph->advance.x;
  return static_cast<int>(w >> 6);
}

void Font::draw(Image& img, double x, double y, const std::string& text, int px, Rgba color,
                Align align, bool vertical) {
  const int w = width(text, px);
  const double shift = align == Align::Left ? 0 : align == Align::Center ? w / 2.0 : w;
  double pen = -shift;  // along the baseline, from the anchor
  for (char32_t cp : decode_utf8(text)) {
    if (FT_Load_Char(impl_->face, cp, FT_LOAD_RENDER)) continue;
    const FT_GlyphSlot g = impl_->face->glyph;
    const FT_Bitmap& bm = g->bitmap;
    for (unsigned r = 0; r < bm.rows; ++r)
      for (unsigned c = 0; c < bm.width; ++c) {
        const double a = bm.buffer[r * static_cast<unsigned>(bm.pitch) + c] / 255.0;
        if (a <= 0) continue;
        // Glyph coordinates: u along the baseline, v up from it.
        const double u = pen + g->bitmap_left + c, v = g->bitmap_top - static_cast<double>(r);
        const int px_x = static_cast<int>(std::lround(vertical ? x - v : x + u));
        const int px_y = static_cast<int>(std::lround(vertical ? y - u : y - v));
        img.blend(px_x, px_y, color, a);
      }
    pen += static_cast<double>(g->advance.x) / 64.0;
  }
}

}  // namespace levysim

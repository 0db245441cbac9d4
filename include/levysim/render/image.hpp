#pragma once
/// @file image.hpp
/// RGBA images, PNG files (libpng), and text drawn with a real font (FreeType).

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace levysim {

struct Rgba {
  std::uint8_t r = 0, g = 0, b = 0, a = 255;
  bool operator==(const Rgba&) const = default;
};

struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgba;  ///< top row first, 4 bytes a pixel

  Image() = default;
  Image(int w, int h, Rgba fill = {255, 255, 255, 255});
  Rgba at(int x, int y) const;
  /// Blends c over the pixel with coverage alpha in [0, 1].
  void blend(int x, int y, Rgba c, double alpha);
};

/// Writes a PNG atomically (temporary file, then rename). Throws RenderError.
void write_png(const std::string& path, const Image& image);
/// Reads a PNG as RGBA. Throws RenderError.
Image read_png(const std::string& path);

enum class Align { Left, Center, Right };

/// Text through FreeType from a TrueType font (DejaVu Sans by default, from
/// fonts-dejavu-core). UTF-8 input.
class Font {
 public:
  /// Empty path: the first DejaVu Sans found in the usual Debian places. Throws
  /// RenderError naming the paths tried.
  explicit Font(const std::string& path = "");
  ~Font();
  Font(const Font&) = delete;
  Font& operator=(const Font&) = delete;

  /// Draws text with its baseline at y; `vertical` turns it 90 degrees counter-clockwise
  /// (reading upwards), with x the baseline and y the anchor along it.
  void draw(Image& image, double x, double y, const std::string& text, int pixel_size, Rgba color,
            Align align = Align::Left, bool vertical = false);
  /// Advance width of the text in pixels.
  int width(const std::string& text, int pixel_size);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace levysim

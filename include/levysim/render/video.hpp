#pragma once
/// @file video.hpp
/// Streams frames into a video file: MP4 (H.264 through FFmpeg's libavcodec and
/// libavformat, yuv420p) or an animated GIF (FFmpeg's GIF encoder, one 256-colour palette
/// for the whole file, chosen from sample frames). Each frame goes to the encoder when it
/// is written, so memory does not grow with the length. The file is written under a
/// temporary name and renamed by finish(): a failed or interrupted animation leaves no
/// file, and a file that exists is complete.
///
/// Output is reproducible: the encoders run bit-exact with a fixed thread count, so the
/// same frames give the same bytes on any machine with the same FFmpeg.

#include <fmt/format.h>

#include <cctype>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "levysim/render/gl_context.hpp"
#include "levysim/render/image.hpp"

namespace levysim {

enum class VideoFormat { Mp4, Gif };

/// By the file's extension (.mp4 or .gif, any case). Throws std::invalid_argument.
/// Inline: the CLI checks --animate before it loads the render module.
/// A file name's extension in lower case (".mp4", ".png").
inline std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

inline VideoFormat video_format_of(const std::string& path) {
  const std::string ext = lower_extension(path);
  if (ext == ".mp4") return VideoFormat::Mp4;
  if (ext == ".gif") return VideoFormat::Gif;
  throw std::invalid_argument(fmt::format(
      "'{}': an animation is written as .mp4 (H.264) or .gif; the name ends in neither", path));
}

class VideoWriter {
 public:
  /// width and height in pixels (even, for MP4's 4:2:0 chroma); fps frames per second.
  /// For a GIF, `palette_samples` are frames whose colours make the palette (the first
  /// and last frame of an animation hold every colour it draws); for an MP4 they are
  /// ignored. Throws RenderError (the encoder cannot be opened, the file not created).
  VideoWriter(const std::string& path, int width, int height, double fps,
              const std::vector<const Image*>& palette_samples = {});
  ~VideoWriter();  ///< without finish(): the partial file is removed
  VideoWriter(const VideoWriter&) = delete;
  VideoWriter& operator=(const VideoWriter&) = delete;

  /// Encodes one frame (width x height, RGBA; alpha ignored). Throws RenderError.
  void write(const Image& frame);
  /// Flushes the encoder, writes the trailer, fsyncs and renames into place.
  void finish();
  std::int64_t frames() const;
  /// The encoder in use: "libx264", "mpeg4" (when FFmpeg has no H.264 encoder) or "gif".
  std::string encoder() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace levysim

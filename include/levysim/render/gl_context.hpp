#pragma once
/// @file gl_context.hpp
/// An off-screen OpenGL context: the one thing the renderer needs from the platform.
/// Today's backend is OSMesa (Mesa's software rasteriser: no display, GPU or window
/// system). Mesa 25.1 removed OSMesa; an EGL-surfaceless backend can be added as
/// another implementation of this interface without touching the scenes.

#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace levysim {

class RenderError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class GlContext {
 public:
  virtual ~GlContext() = default;

  /// Makes the context current on a width x height RGBA target with depth, multisampled
  /// with up to `samples` samples (4 is the most llvmpipe offers; 1: none). samples()
  /// says what was granted. Throws RenderError.
  virtual void begin(int width, int height, int samples = 4) = 0;
  /// Resolves the frame and returns its RGBA pixels, top row first.
  virtual std::vector<std::uint8_t> end() = 0;
  virtual int samples() const = 0;
  /// "OSMesa, GL 4.5 (Compatibility Profile) Mesa 22.3.6, llvmpipe ...".
  virtual std::string description() const = 0;
};

/// The OSMesa backend. Throws RenderError when no context can be made.
std::unique_ptr<GlContext> make_osmesa_context();

}  // namespace levysim

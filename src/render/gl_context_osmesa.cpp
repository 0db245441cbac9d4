// The OSMesa backend of GlContext: a compatibility-profile context drawing into a
// multisampled framebuffer object, resolved into OSMesa's own colour buffer.
#define GL_GLEXT_PROTOTYPES
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>
#include <fmt/format.h>

#include <algorithm>

#include "levysim/render/gl_context.hpp"

namespace levysim {
namespace {

class OsMesaContext final : public GlContext {
 public:
  OsMesaContext() {
    const int attribs[] = {OSMESA_FORMAT,
                           OSMESA_RGBA,
                           OSMESA_DEPTH_BITS,
                           24,
                           OSMESA_PROFILE,
                           OSMESA_COMPAT_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION,
                           3,
                           OSMESA_CONTEXT_MINOR_VERSION,
                           0,
                           0};
    ctx_ = OSMesaCreateContextAttribs(attribs, nullptr);
    if (!ctx_) throw RenderError("cannot create an OSMesa context (is libosmesa6 installed?)");
  }
  ~OsMesaContext() override {
    release_fbo();
    OSMesaDestroyContext(ctx_);
  }

  void begin(int w, int h, int samples) override {
    if (w <= 0 || h <= 0 || w > 16384 || h > 16384)
      throw RenderError(fmt::format("image size {}x{} is out of range (1 to 16384)", w, h));
    if (w != w_ || h != h_ || samples != wanted_) {
      buffer_.assign(static_cast<std::size_t>(w) * h * 4, 0);
      if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, w, h))
        throw RenderError("OSMesaMakeCurrent failed");
      release_fbo();
      w_ = w, h_ = h, wanted_ = samples;
      make_fbo();
    } else if (OSMesaGetCurrentContext() != ctx_) {
      // Another renderer's context was made current since (two Renderers in one process,
      // or one per thread): without this, this frame would be drawn into that context and
      // this one's buffer, still holding its previous frame, read back as the image.
      if (!OSMesaMakeCurrent(ctx_, buffer_.data(), GL_UNSIGNED_BYTE, w_, h_))
        throw RenderError("OSMesaMakeCurrent failed");
    }
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glViewport(0, 0, w, h);
  }

  std::vector<std::uint8_t> end() override {
    if (fbo_) {
      glBindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
      glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
      glBlitFramebuffer(0, 0, w_, h_, 0, 0, w_, h_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
    }
    glFinish();
    // OSMesa's rows run bottom-up.
    std::vector<std::uint8_t> out(buffer_.size());
    const std::size_t row = static_cast<std::size_t>(w_) * 4;
    for (int y = 0; y < h_; ++y)
      std::copy_n(buffer_.data() + static_cast<std::size_t>(h_ - 1 - y) * row, row,
                  out.data() + y * row);
    return out;
  }

  int samples() const override { return samples_; }

  std::string description() const override {
    return fmt::format("OSMesa, GL {}, {}, {}x MSAA",
                       reinterpret_cast<const char*>(glGetString(GL_VERSION)),
                       reinterpret_cast<const char*>(glGetString(GL_RENDERER)), samples_);
  }

 private:
  void make_fbo() {
    GLint max_samples = 0;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    samples_ = std::min(wanted_, static_cast<int>(max_samples));
    if (samples_ < 2) {
      samples_ = 1;
      return;  // draw straight into the OSMesa buffer
    }
    glGenFramebuffers(1, &fbo_);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glGenRenderbuffers(2, rb_);
    glBindRenderbuffer(GL_RENDERBUFFER, rb_[0]);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples_, GL_RGBA8, w_, h_);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, rb_[0]);
    glBindRenderbuffer(GL_RENDERBUFFER, rb_[1]);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples_, GL_DEPTH_COMPONENT24, w_, h_);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, rb_[1]);
    if (glCheckFramebufferStatus(GL_FRAMEBUFFER) != GL_FRAMEBUFFER_COMPLETE) {
      release_fbo();
      samples_ = 1;
    }
  }
  void release_fbo() {
    if (!fbo_) return;
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glDeleteRenderbuffers(2, rb_);
    glDeleteFramebuffers(1, &fbo_);
    fbo_ = 0;
  }

  OSMesaContext ctx_ = nullptr;
  std::vector<std::uint8_t> buffer_;
  int w_ = 0, h_ = 0, samples_ = 1, wanted_ = 4;
  GLuint fbo_ = 0, rb_[2] = {0, 0};
};

}  // namespace

std::unique_ptr<GlContext> make_osmesa_context() {
  return std::make_unique<OsMesaContext>();
}

}  // namespace levysim

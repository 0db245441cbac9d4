// VideoWriter (video.hpp): FFmpeg's encoders and muxers, driven frame by frame.
#include "levysim/render/video.hpp"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/imgutils.h>
#include <libavutil/log.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <fcntl.h>
#include <fmt/format.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>
#include <unordered_map>

#include "levysim/io/durable.hpp"

namespace levysim {

namespace {

std::string av_error(int code) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, buf, sizeof buf);
  return buf;
}

// The GIF palette: the most frequent colours of the sample frames (a figure draws few
// colours: its palette, and anti-aliased edges between them), then a 4x4x4 cube so that
// any colour maps somewhere near.
std::vector<std::uint32_t> gif_palette(const std::vector<const Image*>& samples) {
  std::unordered_map<std::uint32_t, std::uint64_t> count;
  for (const Image* im : samples)
    for (std::size_t i = 0; i + 3 < im->rgba.size(); i += 4)
      ++count[(std::uint32_t{im->rgba[i]} << 16) | (std::uint32_t{im->rgba[i + 1]} << 8) |
              im->rgba[i + 2]];
  std::vector<std::pair<std::uint64_t, std::uint32_t>> by_count;
  for (auto [c, n] : count) by_count.emplace_back(n, c);
  // Most frequent first; ties by colour value, so the palette does not depend on the
  // hash map's order.
  std::sort(by_count.begin(), by_count.end(), [](const auto& a, const auto& b) {
    return a.first != b.first ? a.first > b.first : a.second < b.second;
  });
  std::vector<std::uint32_t> pal;
  for (std::size_t i = 0; i < by_count.size() && pal.size() < 192; ++i)
    pal.push_back(by_count[i].second);
  for (int r = 0; r < 4 && pal.size() < 256; ++r)
    for (int g = 0; g < 4 && pal.size() < 256; ++g)
      for (int b = 0; b < 4 && pal.size() < 256; ++b)
        pal.push_back(static_cast<std::uint32_t>((r * 85 << 16) | (g * 85 << 8) | b * 85));
  while (pal.size() < 256) pal.push_back(0);
  return pal;
}

}  // namespace

struct VideoWriter::Impl {
  std::string path, tmp;
  VideoFormat format{};
  int width = 0, height = 0;
  double fps = 30;
  AVFormatContext* fc = nullptr;
  AVCodecContext* cc = nullptr;
  AVStream* stream = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* packet = nullptr;
  SwsContext* sws = nullptr;
  std::vector<std::uint32_t> palette;  // GIF: 0xAARRGGBB
  std::vector<std::uint16_t> lookup;   // GIF: RGB24 -> palette index + 1; 0: not yet known
  std::int64_t n = 0;
  bool opened = false, finished = false;

  RenderError fail(const std::string& what) const {
    return RenderError(fmt::format("{}: {}", path, what));
  }
  void check(int rc, const char* what) const {
    if (rc < 0) throw fail(fmt::format("{}: {}", what, av_error(rc)));
  }

  std::uint8_t nearest(std::uint32_t rgb) {
    std::uint16_t& slot = lookup[rgb];
    if (slot) return static_cast<std::uint8_t>(slot - 1);
    const int r = rgb >> 16, g = (rgb >> 8) & 255, b = rgb & 255;
    int best = 0;
    long best_d = -1;
    for (int i = 0; i < 256; ++i) {
      const int pr = (palette[i] >> 16) & 255, pg = (palette[i] >> 8) & 255, pb = palette[i] & 255;
      // Weighted towards green, as the eye is.
      const long d = 2L * (r - pr) * (r - pr) + 4L * (g - pg) * (g - pg) + 3L * (b - pb) * (b - pb);
      if (best_d < 0 || d < best_d) best_d = d, best = i;
    }
    slot = static_cast<std::uint16_t>(best + 1);
    return static_cast<std::uint8_t>(best);
  }

  void drain(bool flushing) {
    for (;;) {
      const int rc = avcodec_receive_packet(cc, packet);
      if (rc == AVERROR(EAGAIN) || (flushing && rc == AVERROR_EOF)) return;
      check(rc, "encoding");
      // Each frame lasts one frame period (for a GIF, its delay in 1/100 s): said, not left
      // to the muxer to infer from the next frame.
      if (packet->duration <= 0)
        packet->duration =
            format == VideoFormat::Gif ? std::max<std::int64_t>(2, std::lround(100 / fps)) : 1;
      av_packet_rescale_ts(packet, cc->time_base, stream->time_base);
      packet->stream_index = stream->index;
      check(av_interleaved_write_frame(fc, packet), "writing");
    }
  }

  void release() {
    sws_freeContext(sws), sws = nullptr;
    av_frame_free(&frame);
    av_packet_free(&packet);
    avcodec_free_context(&cc);
    if (fc) {
      if (fc->pb) avio_closep(&fc->pb);
      avformat_free_context(fc), fc = nullptr;
    }
  }
};

VideoWriter::VideoWriter(const std::string& path, int width, int height, double fps,
                         const std::vector<const Image*>& palette_samples)
    : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.path = path, m.width = width, m.height = height, m.fps = fps;
  m.format = video_format_of(path);
  av_log_set_level(AV_LOG_ERROR);  // the encoders' statistics are not the user's business
  const bool gif = m.format == VideoFormat::Gif;
  if (width < 16 || height < 16 || width > 7680 || height > 4320)
    throw m.fail(
        fmt::format("frame size {}x{} is out of range (16x16 to 7680x4320)", width, height));
  if (!gif && (width % 2 || height % 2))
    throw m.fail(fmt::format("an MP4's frame size must be even; {}x{} is not", width, height));
  if (!(fps >= 1 && fps <= (gif ? 50 : 120)))
    throw m.fail(
        fmt::format("{:g} frames per second is out of range (1 to {})", fps, gif ? 50 : 120));
  m.tmp = fmt::format("{}.tmp.{}{}", path, ::getpid(), gif ? ".gif" : ".mp4");
  try {
    m.check(avformat_alloc_output_context2(&m.fc, nullptr, gif ? "gif" : "mp4", m.tmp.c_str()),
            "cannot set up the container");
    const AVCodec* codec = nullptr;
    if (gif)
      codec = avcodec_find_encoder(AV_CODEC_ID_GIF);
    else if (!(codec = avcodec_find_encoder_by_name("libx264")))
      codec = avcodec_find_encoder(AV_CODEC_ID_MPEG4);
    if (!codec) throw m.fail("FFmpeg has no encoder for this format");
    m.stream = avformat_new_stream(m.fc, nullptr);
    m.cc = avcodec_alloc_context3(codec);
    m.frame = av_frame_alloc();
    m.packet = av_packet_alloc();
    if (!m.stream || !m.cc || !m.frame || !m.packet) throw m.fail("out of memory");
    m.cc->width = width, m.cc->height = height;
    // GIF delays are in hundredths of a second; MP4 frames tick at the frame rate.
    // Denominators within 16 bits: MPEG-4 Part 2 (the fallback encoder) refuses more.
    const AVRational rate = av_d2q(fps, 65535);
    m.cc->time_base = gif ? AVRational{1, 100} : av_inv_q(rate);
    m.cc->framerate = rate;
    m.cc->pix_fmt = gif ? AV_PIX_FMT_PAL8 : AV_PIX_FMT_YUV420P;
    m.cc->flags |= AV_CODEC_FLAG_BITEXACT;
    m.cc->thread_count = 1;  // the same bytes on any machine
    if (!gif) {
      m.cc->gop_size = static_cast<int>(std::lround(2 * fps));
      m.cc->color_range = AVCOL_RANGE_MPEG;
      m.cc->colorspace = AVCOL_SPC_SMPTE170M;   // swscale's default matrix (BT.601)
      m.cc->color_primaries = AVCOL_PRI_BT709;  // sRGB's primaries
      m.cc->color_trc = AVCOL_TRC_IEC61966_2_1;
      if (std::string(codec->name) == "libx264") {
        av_opt_set(m.cc->priv_data, "preset", "veryfast", 0);
        av_opt_set(m.cc->priv_data, "crf", "20", 0);
      } else {
        m.cc->bit_rate = 8'000'000;
      }
    }
    if (m.fc->oformat->flags & AVFMT_GLOBALHEADER) m.cc->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
    m.check(avcodec_open2(m.cc, codec, nullptr), "cannot open the encoder");
    m.check(avcodec_parameters_from_context(m.stream->codecpar, m.cc), "encoder parameters");
    m.stream->time_base = m.cc->time_base;
    m.stream->avg_frame_rate = rate;
    m.fc->flags |= AVFMT_FLAG_BITEXACT;  // no library version or time in the file
    m.check(avio_open(&m.fc->pb, m.tmp.c_str(), AVIO_FLAG_WRITE), "cannot open for writing");
    remember_temporary(m.tmp);
    m.opened = true;
    m.check(avformat_write_header(m.fc, nullptr), "cannot write the header");
    m.frame->format = m.cc->pix_fmt, m.frame->width = width, m.frame->height = height;
    m.check(av_frame_get_buffer(m.frame, 0), "frame buffer");
    if (gif) {
      m.palette = gif_palette(palette_samples);
      m.lookup.assign(std::size_t{1} << 24, 0);
    } else {
      m.sws =
          sws_getContext(width, height, AV_PIX_FMT_RGBA, width, height, AV_PIX_FMT_YUV420P,
                         SWS_BICUBIC | SWS_ACCURATE_RND | SWS_BITEXACT, nullptr, nullptr, nullptr);
      if (!m.sws) throw m.fail("cannot set up the colour conversion");
    }
  } catch (...) {
    m.release();
    if (m.opened) {
      std::error_code ec;
      std::filesystem::remove(m.tmp, ec);
      forget_temporary(m.tmp);
    }
    throw;
  }
}

VideoWriter::~VideoWriter() {
  Impl& m = *impl_;
  m.release();
  if (m.opened && !m.finished) {
    std::error_code ec;
    std::filesystem::remove(m.tmp, ec);
    forget_temporary(m.tmp);
  }
}

void VideoWriter::write(const Image& img) {
  Impl& m = *impl_;
  if (m.finished) throw m.fail("write after finish");
  if (img.width != m.width || img.height != m.height)
    throw m.fail(fmt::format("frame {} is {}x{}, the video {}x{}", m.n, img.width, img.height,
                             m.width, m.height));
  m.check(av_frame_make_writable(m.frame), "frame buffer");
  if (m.format == VideoFormat::Gif) {
    for (int y = 0; y < m.height; ++y) {
      const std::uint8_t* src = img.rgba.data() + static_cast<std::size_t>(y) * m.width * 4;
      std::uint8_t* dst = m.frame->data[0] + static_cast<std::ptrdiff_t>(y) * m.frame->linesize[0];
      for (int x = 0; x < m.width; ++x, src += 4)
        dst[x] = m.nearest((std::uint32_t{src[0]} << 16) | (std::uint32_t{src[1]} << 8) | src[2]);
    }
    auto* pal = reinterpret_cast<std::uint32_t*>(m.frame->data[1]);
    for (int i = 0; i < 256; ++i) pal[i] = 0xFF000000u | m.palette[static_cast<std::size_t>(i)];
    m.frame->pts = std::lround(static_cast<double>(m.n) * 100.0 / m.fps);
  } else {
    // Four planes' worth: sws_scale reads four pointers and strides whatever the format.
    const std::uint8_t* src[4] = {img.rgba.data(), nullptr, nullptr, nullptr};
    const int stride[4] = {4 * m.width, 0, 0, 0};
    sws_scale(m.sws, src, stride, 0, m.height, m.frame->data, m.frame->linesize);
    m.frame->pts = m.n;
  }
  m.check(avcodec_send_frame(m.cc, m.frame), "encoding");
  m.drain(false);
  ++m.n;
}

void VideoWriter::finish() {
  Impl& m = *impl_;
  if (m.finished) return;
  if (m.n == 0) throw m.fail("no frames were written");
  m.check(avcodec_send_frame(m.cc, nullptr), "encoding");
  m.drain(true);
  m.check(av_write_trailer(m.fc), "cannot write the trailer");
  m.check(avio_closep(&m.fc->pb), "cannot close the file");
  // On disk before the rename, and the folder after it (durable.hpp).
  const int fd = ::open(m.tmp.c_str(), O_RDONLY);
  const bool synced = fd >= 0 && ::fsync(fd) == 0;
  if (fd >= 0) ::close(fd);
  std::error_code ec;
  if (synced) std::filesystem::rename(m.tmp, m.path, ec);
  if (!synced || ec) throw m.fail("cannot write the file");
  forget_temporary(m.tmp);
  m.finished = true;
  sync_parent_folder(m.path);
}

std::int64_t VideoWriter::frames() const {
  return impl_->n;
}

std::string VideoWriter::encoder() const {
  return impl_->cc ? impl_->cc->codec->name : "";
}

}  // namespace levysim

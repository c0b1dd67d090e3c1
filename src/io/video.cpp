#include "panflow/io/video.hpp"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/error.h>
#include <libavutil/imgutils.h>
#include <libavutil/log.h>
#include <libavutil/opt.h>
#include <libavutil/pixdesc.h>
#include <libswscale/swscale.h>
}

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <mutex>
#include <string_view>
#include <thread>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

#include "panflow/core/error.hpp"
#include "panflow/io/atomic_file.hpp"
#include "panflow/io/provenance.hpp"

namespace panflow::io {

namespace {

void quietLibav() {
  static std::once_flag once;
  std::call_once(once, [] { av_log_set_level(AV_LOG_ERROR); });
}

// av_err2str is a C compound-literal macro; this is its C++ equivalent.
std::string avErr(int err) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
  if (av_strerror(err, buf, sizeof buf) < 0) return "libav error " + std::to_string(err);
  return buf;
}

// libavformat treats "name:" prefixes as protocols; force the file protocol
// so that any local path (even one with a colon) means that file.
std::string fileUrl(const std::string& path) {
  return "file:" + path;
}

constexpr std::array<std::string_view, 10> kPresets = {
    "ultrafast", "superfast", "veryfast", "faster",   "fast",
    "medium",    "slow",      "slower",   "veryslow", "placebo"};

std::string nameOr(const char* name) {
  return name ? name : "unknown";
}

}  // namespace

// ---- validation ----------------------------------------------------------------

void checkVideoSize(int width, int height) {
  const std::string got = std::to_string(width) + "x" + std::to_string(height);
  if (width < 2 || height < 2 || width > 16384 || height > 16384)
    throw Error("video size " + got + " is out of range: width and height must be in 2..16384");
  if (width % 2 != 0 || height % 2 != 0)
    throw Error("video size " + got +
                " is not allowed: H.264 yuv420p needs an even width and height (e.g. " +
                std::to_string(width + width % 2) + "x" + std::to_string(height + height % 2) +
                ")");
}

FrameRate frameRateForFps(double fps) {
  if (!std::isfinite(fps) || fps <= 0 || fps > 1000)
    throw Error("video frame rate " + std::to_string(fps) +
                " is out of range: it must be in (0, 1000] fps");
  for (int k : {24, 30, 48, 60, 120, 240}) {
    if (std::abs(fps - k * 1000.0 / 1001.0) < 0.005) return {k * 1000, 1001};
  }
  FrameRate best{static_cast<int>(std::lround(fps)), 1};
  double best_err = std::abs(best.value() - fps);
  for (int den = 2; den <= 1000 && best_err > 1e-9; ++den) {
    const long num = std::lround(fps * den);
    const double err = std::abs(double(num) / den - fps);
    if (num > 0 && err < best_err - 1e-12) best = {static_cast<int>(num), den}, best_err = err;
  }
  if (best.num <= 0) best = {1, static_cast<int>(std::lround(1.0 / fps))};  // tiny rates
  return best;
}

// ---- RGBA -> YUV 4:2:0 ------------------------------------------------------------

namespace {

// BT.709, limited range, in fixed point with 15 fraction bits, so that the
// coefficients fit the 16-bit lanes of SSE2's multiply-add (their rounding
// error is below 0.02 levels).
constexpr int kFractionBits = 15;
constexpr int fixedPoint(double c) {
  return int(c * (1 << kFractionBits) + (c < 0 ? -0.5 : 0.5));
}
constexpr double kKr = 0.2126, kKb = 0.0722, kKg = 1 - kKr - kKb;
constexpr double kLumaScale = 219.0 / 255.0, kChromaScale = 224.0 / 255.0;
constexpr int kYr = fixedPoint(kKr * kLumaScale), kYg = fixedPoint(kKg * kLumaScale),
              kYb = fixedPoint(kKb * kLumaScale);
constexpr int kUr = fixedPoint(-kKr / (2 * (1 - kKb)) * kChromaScale),
              kUg = fixedPoint(-kKg / (2 * (1 - kKb)) * kChromaScale),
              kUb = fixedPoint(0.5 * kChromaScale);
constexpr int kVr = fixedPoint(0.5 * kChromaScale),
              kVg = fixedPoint(-kKg / (2 * (1 - kKr)) * kChromaScale),
              kVb = fixedPoint(-kKb / (2 * (1 - kKr)) * kChromaScale);
// Offsets with the half for rounding; chroma works on sums of 4 pixels.
constexpr int kYOffset = (16 << kFractionBits) + (1 << (kFractionBits - 1));
constexpr int kChromaOffset = (128 << (kFractionBits + 2)) + (1 << (kFractionBits + 1));

#if defined(__SSE2__)
// The four 32-bit sums of adjacent pairs in (p, q): what _mm_madd_epi16 of
// [R G B A] lanes leaves as (cR R + cG G, cB B) per pixel.
__m128i pairSums(__m128i p, __m128i q) {
  const __m128 fp = _mm_castsi128_ps(p), fq = _mm_castsi128_ps(q);
  return _mm_add_epi32(_mm_castps_si128(_mm_shuffle_ps(fp, fq, _MM_SHUFFLE(2, 0, 2, 0))),
                       _mm_castps_si128(_mm_shuffle_ps(fp, fq, _MM_SHUFFLE(3, 1, 3, 1))));
}

__m128i loadRgba(const std::uint8_t* p) {
  return _mm_loadu_si128(reinterpret_cast<const __m128i*>(p));
}

// Four 32-bit values (offset added) shifted and packed into bytes.
std::uint32_t packBytes(__m128i sums, int shift) {
  const __m128i v = _mm_sra_epi32(sums, _mm_cvtsi32_si128(shift));
  const __m128i words = _mm_packs_epi32(v, v);
  return std::uint32_t(_mm_cvtsi128_si32(_mm_packus_epi16(words, words)));
}
#endif

// The rows' byte order: R, G, B, A (kBgra false) or B, G, R, A (true). The
// coefficients swap places with the channels, so both give the same values.
template <bool kBgra>
void lumaRow(const std::uint8_t* __restrict pixels, int width, std::uint8_t* __restrict y) {
  constexpr int r = kBgra ? 2 : 0, b = 2 - r;
  constexpr int c0 = kBgra ? kYb : kYr, c2 = kBgra ? kYr : kYb;
  int x = 0;
#if defined(__SSE2__)
  const __m128i coef = _mm_setr_epi16(c0, kYg, c2, 0, c0, kYg, c2, 0);
  const __m128i offset = _mm_set1_epi32(kYOffset), zero = _mm_setzero_si128();
  for (; x + 4 <= width; x += 4) {
    const __m128i p = loadRgba(pixels + 4 * x);
    const __m128i sums = pairSums(_mm_madd_epi16(_mm_unpacklo_epi8(p, zero), coef),
                                  _mm_madd_epi16(_mm_unpackhi_epi8(p, zero), coef));
    const std::uint32_t bytes = packBytes(_mm_add_epi32(sums, offset), kFractionBits);
    std::memcpy(y + x, &bytes, 4);
  }
#endif
  for (; x < width; ++x) {
    const std::uint8_t* p = pixels + 4 * x;
    y[x] = std::uint8_t((kYr * p[r] + kYg * p[1] + kYb * p[b] + kYOffset) >> kFractionBits);
  }
}

// Chroma of one pair of rows: sample x from the 2x2 pixels at columns 2x, 2x + 1.
template <bool kBgra>
void chromaRow(const std::uint8_t* __restrict top, const std::uint8_t* __restrict bottom,
               int samples, std::uint8_t* __restrict u, std::uint8_t* __restrict v) {
  constexpr int r = kBgra ? 2 : 0, b = 2 - r;
  constexpr int u0 = kBgra ? kUb : kUr, u2 = kBgra ? kUr : kUb;
  constexpr int v0 = kBgra ? kVb : kVr, v2 = kBgra ? kVr : kVb;
  int x = 0;
#if defined(__SSE2__)
  const __m128i ucoef = _mm_setr_epi16(u0, kUg, u2, 0, u0, kUg, u2, 0);
  const __m128i vcoef = _mm_setr_epi16(v0, kVg, v2, 0, v0, kVg, v2, 0);
  const __m128i offset = _mm_set1_epi32(kChromaOffset), zero = _mm_setzero_si128();
  for (; x + 4 <= samples; x += 4) {  // 8 pixels of each row
    const __m128i t0 = loadRgba(top + 8 * x), t1 = loadRgba(top + 8 * x + 16);
    const __m128i b0 = loadRgba(bottom + 8 * x), b1 = loadRgba(bottom + 8 * x + 16);
    // Columns summed over the two rows, 16-bit [R G B A] per pixel.
    const __m128i c01 = _mm_add_epi16(_mm_unpacklo_epi8(t0, zero), _mm_unpacklo_epi8(b0, zero));
    const __m128i c23 = _mm_add_epi16(_mm_unpackhi_epi8(t0, zero), _mm_unpackhi_epi8(b0, zero));
    const __m128i c45 = _mm_add_epi16(_mm_unpacklo_epi8(t1, zero), _mm_unpacklo_epi8(b1, zero));
    const __m128i c67 = _mm_add_epi16(_mm_unpackhi_epi8(t1, zero), _mm_unpackhi_epi8(b1, zero));
    // Block sums (4 pixels each) of samples x, x + 1 and x + 2, x + 3.
    const __m128i s01 = _mm_add_epi16(_mm_unpacklo_epi64(c01, c23), _mm_unpackhi_epi64(c01, c23));
    const __m128i s23 = _mm_add_epi16(_mm_unpacklo_epi64(c45, c67), _mm_unpackhi_epi64(c45, c67));
    const std::uint32_t ub = packBytes(
        _mm_add_epi32(pairSums(_mm_madd_epi16(s01, ucoef), _mm_madd_epi16(s23, ucoef)), offset),
        kFractionBits + 2);
    const std::uint32_t vb = packBytes(
        _mm_add_epi32(pairSums(_mm_madd_epi16(s01, vcoef), _mm_madd_epi16(s23, vcoef)), offset),
        kFractionBits + 2);
    std::memcpy(u + x, &ub, 4);
    std::memcpy(v + x, &vb, 4);
  }
#endif
  for (; x < samples; ++x) {
    const std::uint8_t* a = top + 8 * x;
    const std::uint8_t* c = bottom + 8 * x;
    const int red = a[r] + a[4 + r] + c[r] + c[4 + r];
    const int green = a[1] + a[5] + c[1] + c[5];
    const int blue = a[b] + a[4 + b] + c[b] + c[4 + b];
    u[x] =
        std::uint8_t((kUr * red + kUg * green + kUb * blue + kChromaOffset) >> (kFractionBits + 2));
    v[x] =
        std::uint8_t((kVr * red + kVg * green + kVb * blue + kChromaOffset) >> (kFractionBits + 2));
  }
}

template <bool kBgra>
void toYuv420(const std::uint8_t* pixels, int stride, int width, int height,
              const Yuv420Planes& out) {
  for (int row = 0; row < height; row += 2) {
    const std::uint8_t* top = pixels + std::ptrdiff_t(row) * stride;
    const std::uint8_t* bottom = top + stride;
    lumaRow<kBgra>(top, width, out.y + std::ptrdiff_t(row) * out.y_stride);
    lumaRow<kBgra>(bottom, width, out.y + std::ptrdiff_t(row + 1) * out.y_stride);
    chromaRow<kBgra>(top, bottom, width / 2, out.u + std::ptrdiff_t(row / 2) * out.u_stride,
                     out.v + std::ptrdiff_t(row / 2) * out.v_stride);
  }
}

}  // namespace

void rgbaToYuv420(const std::uint8_t* rgba, int stride, int width, int height,
                  const Yuv420Planes& out) {
  toYuv420<false>(rgba, stride, width, height, out);
}

void bgraToYuv420(const std::uint8_t* bgra, int stride, int width, int height,
                  const Yuv420Planes& out) {
  toYuv420<true>(bgra, stride, width, height, out);
}

// ---- encoder -------------------------------------------------------------------

struct VideoEncoder::Impl {
  std::string path;
  int width = 0, height = 0;
  FrameRate rate;
  std::unique_ptr<AtomicFile> file;  // owns the temp name (registry, cleanup, rename)
  AVFormatContext* fmt = nullptr;
  AVCodecContext* ctx = nullptr;
  AVStream* stream = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* pkt = nullptr;
  long frames = 0;
  bool finished = false;
  bool failed = false;

  ~Impl() {
    av_packet_free(&pkt);
    av_frame_free(&frame);
    avcodec_free_context(&ctx);
    if (fmt) {
      if (fmt->pb) avio_closep(&fmt->pb);  // no trailer: the file is incomplete and will be removed
      avformat_free_context(fmt);
    }
    // `file` is destroyed after this body: without commit() it unlinks the temp file.
  }

  [[noreturn]] void fail(const std::string& what, int err) {
    failed = true;
    std::string msg = "cannot write video " + path + ": " + what;
    if (err != 0) msg += ": " + avErr(err);
    throw Error(msg);
  }

  // Moves every packet the encoder has ready into the muxer.
  void drain() {
    for (;;) {
      int r = avcodec_receive_packet(ctx, pkt);
      if (r == AVERROR(EAGAIN) || r == AVERROR_EOF) return;
      if (r < 0) fail("encoding failed", r);
      pkt->duration = 1;  // constant frame rate: the codec time base is one frame
      av_packet_rescale_ts(pkt, ctx->time_base, stream->time_base);
      pkt->stream_index = stream->index;
      r = av_interleaved_write_frame(fmt, pkt);  // takes the packet's reference
      if (r < 0) fail("writing a packet failed", r);
    }
  }
};

VideoEncoder::VideoEncoder(const std::string& path, int width, int height, double fps, int crf,
                           const std::string& preset, const std::string& x264_params) {
  quietLibav();
  auto bad = [&](const std::string& why) {
    return Error("cannot write video " + path + ": " + why);
  };
  if (path.empty()) throw Error("cannot write video: empty path");
  try {
    checkVideoSize(width, height);
  } catch (const Error& e) {
    throw bad(e.what());
  }
  FrameRate rate;
  try {
    rate = frameRateForFps(fps);
  } catch (const Error& e) {
    throw bad(e.what());
  }
  if (crf < 0 || crf > 51)
    throw bad("crf " + std::to_string(crf) + " is not in 0..51 (lower is better quality)");
  bool preset_ok = false;
  for (auto p : kPresets) preset_ok = preset_ok || p == preset;
  if (!preset_ok)
    throw bad(
        "unknown x264 preset \"" + preset +
        "\" (valid: ultrafast superfast veryfast faster fast medium slow slower veryslow placebo)");

  const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
  if (!codec) throw bad("this libavcodec has no libx264 encoder");

  auto m = std::make_unique<Impl>();
  m->path = path;
  m->width = width;
  m->height = height;
  m->rate = rate;
  m->file = std::make_unique<AtomicFile>(path);  // throws, naming the path, if it cannot be created
  const std::string url = fileUrl(m->file->tempPath());

  int r = avformat_alloc_output_context2(&m->fmt, nullptr, "mp4", url.c_str());
  if (r < 0 || !m->fmt) m->fail("cannot create the MP4 muxer", r);
  m->stream = avformat_new_stream(m->fmt, nullptr);
  m->ctx = avcodec_alloc_context3(codec);
  m->frame = av_frame_alloc();
  m->pkt = av_packet_alloc();
  if (!m->stream || !m->ctx || !m->frame || !m->pkt) m->fail("out of memory", AVERROR(ENOMEM));

  AVCodecContext* c = m->ctx;
  c->width = width;
  c->height = height;
  c->pix_fmt = AV_PIX_FMT_YUV420P;
  c->time_base = AVRational{rate.den, rate.num};  // one tick per frame
  c->framerate = AVRational{rate.num, rate.den};
  c->sample_aspect_ratio = AVRational{1, 1};
  c->color_range = AVCOL_RANGE_MPEG;
  c->colorspace = AVCOL_SPC_BT709;
  c->color_primaries = AVCOL_PRI_BT709;
  c->color_trc = AVCOL_TRC_BT709;
  c->chroma_sample_location = AVCHROMA_LOC_CENTER;  // rgbaToYuv420's 2x2 means
  if (m->fmt->oformat->flags & AVFMT_GLOBALHEADER) c->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  if ((r = av_opt_set(c->priv_data, "preset", preset.c_str(), 0)) < 0)
    m->fail("cannot set preset " + preset, r);
  if ((r = av_opt_set(c->priv_data, "crf", std::to_string(crf).c_str(), 0)) < 0)
    m->fail("cannot set crf", r);
  // No lookahead and no B-frames: x264 holds every frame of its lookahead
  // and B-frame window (about 6 MB each at 1280x720, frames and half-pixel
  // planes), which was the largest share of a run's memory. Measured on a
  // 91-frame movie of the default scene (docs/benchmarks.md): peak resident
  // 241 -> 186 MB; at the same crf the file is 22 % larger and 0.7 dB better
  // (luma PSNR against a lossless encoding), at equal PSNR about 10 % larger.
  c->max_b_frames = 0;
  if ((r = av_opt_set_int(c->priv_data, "rc-lookahead", 0, 0)) < 0)
    m->fail("cannot set rc-lookahead", r);
  // x264's own threads: the cores beyond the two that the engine and the
  // renderer of a run keep busy (the encoder already has a thread of its
  // own). On two cores that is one: extra frame threads would only take
  // turns with the engine, and each holds frames in flight (about 20 MB at
  // 1280x720).
  const unsigned cores = std::max(1u, std::thread::hardware_concurrency());
  c->thread_count = cores > 3 ? int(cores - 2) : 1;
  if (!x264_params.empty() &&
      (r = av_opt_set(c->priv_data, "x264-params", x264_params.c_str(), 0)) < 0)
    m->fail("cannot set the x264 parameters \"" + x264_params + "\"", r);
  if ((r = avcodec_open2(c, codec, nullptr)) < 0) m->fail("cannot open the libx264 encoder", r);

  if ((r = avcodec_parameters_from_context(m->stream->codecpar, c)) < 0)
    m->fail("cannot set stream parameters", r);
  m->stream->time_base = c->time_base;  // a hint; the muxer picks its own (read back below)
  m->stream->avg_frame_rate = c->framerate;
  m->stream->r_frame_rate = c->framerate;

  if ((r = avio_open(&m->fmt->pb, url.c_str(), AVIO_FLAG_WRITE)) < 0)
    m->fail("cannot open " + m->file->tempPath(), r);
  // Provenance in the container's metadata (MP4 "comment" atom; ffprobe shows it).
  av_dict_set(&m->fmt->metadata, "comment", provenanceLine().c_str(), 0);
  AVDictionary* opts = nullptr;
  av_dict_set(&opts, "movflags", "+faststart", 0);
  r = avformat_write_header(m->fmt, &opts);
  av_dict_free(&opts);
  if (r < 0) m->fail("cannot write the MP4 header", r);

  AVFrame* f = m->frame;
  f->format = AV_PIX_FMT_YUV420P;
  f->width = width;
  f->height = height;
  f->color_range = AVCOL_RANGE_MPEG;
  f->colorspace = AVCOL_SPC_BT709;
  f->color_primaries = AVCOL_PRI_BT709;
  f->color_trc = AVCOL_TRC_BT709;
  f->chroma_location = AVCHROMA_LOC_CENTER;
  if ((r = av_frame_get_buffer(f, 0)) < 0) m->fail("cannot allocate a frame", r);

  impl_ = std::move(m);
}

VideoEncoder::~VideoEncoder() = default;

void VideoEncoder::add(const Image& image) {
  Impl& m = *impl_;
  if (m.finished)
    throw Error("cannot add a frame to video " + m.path + ": finish() was already called");
  if (m.failed)
    throw Error("cannot add a frame to video " + m.path + ": the encoder failed earlier");
  if (image.width != m.width || image.height != m.height ||
      image.pixels.size() != std::size_t(image.width) * image.height * 4)
    throw Error("cannot add a frame to video " + m.path + ": frame is " +
                std::to_string(image.width) + "x" + std::to_string(image.height) +
                ", the video is " + std::to_string(m.width) + "x" + std::to_string(m.height));
  int r = av_frame_make_writable(m.frame);
  if (r < 0) m.fail("cannot get a writable frame", r);
  // Our own conversion rather than sws_scale: a third of the instructions of
  // the encoder's thread went to swscale's general scaler (docs/benchmarks.md).
  const Yuv420Planes planes{m.frame->data[0],     m.frame->data[1],     m.frame->data[2],
                            m.frame->linesize[0], m.frame->linesize[1], m.frame->linesize[2]};
  if (image.layout == PixelLayout::Bgra)
    bgraToYuv420(image.pixels.data(), image.width * 4, image.width, image.height, planes);
  else
    rgbaToYuv420(image.pixels.data(), image.width * 4, image.width, image.height, planes);
  m.frame->pts = m.frames;
  r = avcodec_send_frame(m.ctx, m.frame);
  if (r < 0) m.fail("encoding frame " + std::to_string(m.frames) + " failed", r);
  ++m.frames;
  m.drain();
}

void VideoEncoder::finish() {
  Impl& m = *impl_;
  if (m.finished) throw Error("finish() of video " + m.path + " called twice");
  if (m.failed) throw Error("cannot finish video " + m.path + ": the encoder failed earlier");
  if (m.frames == 0) {
    m.failed = true;
    throw Error("cannot finish video " + m.path + ": no frames were added");
  }
  int r = avcodec_send_frame(m.ctx, nullptr);  // flush
  if (r < 0) m.fail("flushing the encoder failed", r);
  m.drain();
  if ((r = av_write_trailer(m.fmt)) < 0) m.fail("cannot write the MP4 index", r);
  if ((r = avio_closep(&m.fmt->pb)) < 0) m.fail("cannot close " + m.file->tempPath(), r);
  try {
    m.file->commit();  // fsync (same inode as libavformat wrote) + rename onto path
  } catch (...) {
    m.failed = true;
    throw;
  }
  m.finished = true;
}

const std::string& VideoEncoder::path() const {
  return impl_->path;
}
int VideoEncoder::width() const {
  return impl_->width;
}
int VideoEncoder::height() const {
  return impl_->height;
}
FrameRate VideoEncoder::frameRate() const {
  return impl_->rate;
}
long VideoEncoder::frameCount() const {
  return impl_->frames;
}
bool VideoEncoder::finished() const {
  return impl_->finished;
}

// ---- decoder -------------------------------------------------------------------

struct VideoDecoder::Impl {
  std::string path;
  AVFormatContext* fmt = nullptr;
  AVCodecContext* ctx = nullptr;
  AVStream* stream = nullptr;
  SwsContext* sws = nullptr;
  AVFrame* frame = nullptr;
  AVPacket* pkt = nullptr;
  long frames = 0;
  bool flushed = false;  // null packet sent
  bool done = false;

  ~Impl() {
    av_packet_free(&pkt);
    av_frame_free(&frame);
    sws_freeContext(sws);
    avcodec_free_context(&ctx);
    avformat_close_input(&fmt);
  }

  [[noreturn]] void fail(const std::string& what, int err) const {
    std::string msg = "cannot read video " + path + ": " + what;
    if (err != 0) msg += ": " + avErr(err);
    throw InputError(msg);
  }

  // Decodes the next frame into `frame`; false at the end of the stream.
  bool next() {
    if (done) return false;
    for (;;) {
      int r = avcodec_receive_frame(ctx, frame);
      if (r == 0) {
        ++frames;
        return true;
      }
      if (r == AVERROR_EOF) {
        done = true;
        return false;
      }
      if (r != AVERROR(EAGAIN)) fail("decoding failed", r);
      if (flushed) {  // cannot happen per the API; do not spin
        done = true;
        return false;
      }
      r = av_read_frame(fmt, pkt);
      if (r == AVERROR_EOF) {
        if ((r = avcodec_send_packet(ctx, nullptr)) < 0) fail("flushing the decoder failed", r);
        flushed = true;
        continue;
      }
      if (r < 0) fail("reading a packet failed", r);
      if (pkt->stream_index != stream->index) {
        av_packet_unref(pkt);
        continue;
      }
      r = avcodec_send_packet(ctx, pkt);
      av_packet_unref(pkt);
      if (r < 0 && r != AVERROR(EAGAIN)) fail("decoding failed", r);
    }
  }
};

VideoDecoder::VideoDecoder(const std::string& path) {
  quietLibav();
  auto m = std::make_unique<Impl>();
  m->path = path;
  const std::string url = fileUrl(path);
  int r = avformat_open_input(&m->fmt, url.c_str(), nullptr, nullptr);
  if (r < 0) m->fail("cannot open", r);
  if ((r = avformat_find_stream_info(m->fmt, nullptr)) < 0)
    m->fail("cannot read the stream information", r);
  const AVCodec* codec = nullptr;
  r = av_find_best_stream(m->fmt, AVMEDIA_TYPE_VIDEO, -1, -1, &codec, 0);
  if (r == AVERROR_STREAM_NOT_FOUND) m->fail("the file has no video stream", 0);
  if (r == AVERROR_DECODER_NOT_FOUND || (r >= 0 && !codec))
    m->fail("no decoder for the video stream", 0);
  if (r < 0) m->fail("cannot find the video stream", r);
  m->stream = m->fmt->streams[r];
  m->ctx = avcodec_alloc_context3(codec);
  m->frame = av_frame_alloc();
  m->pkt = av_packet_alloc();
  if (!m->ctx || !m->frame || !m->pkt) m->fail("out of memory", AVERROR(ENOMEM));
  if ((r = avcodec_parameters_to_context(m->ctx, m->stream->codecpar)) < 0)
    m->fail("bad stream parameters", r);
  m->ctx->thread_count = 0;  // automatic
  if ((r = avcodec_open2(m->ctx, codec, nullptr)) < 0) m->fail("cannot open the decoder", r);
  impl_ = std::move(m);
}

VideoDecoder::~VideoDecoder() = default;

int VideoDecoder::width() const {
  return impl_->stream->codecpar->width;
}
int VideoDecoder::height() const {
  return impl_->stream->codecpar->height;
}

double VideoDecoder::fps() const {
  AVRational q = impl_->stream->avg_frame_rate;
  if (q.num <= 0 || q.den <= 0) q = impl_->stream->r_frame_rate;
  return (q.num > 0 && q.den > 0) ? av_q2d(q) : 0.0;
}

double VideoDecoder::duration() const {
  const AVStream* s = impl_->stream;
  if (s->duration != AV_NOPTS_VALUE && s->duration > 0)
    return double(s->duration) * av_q2d(s->time_base);
  if (impl_->fmt->duration != AV_NOPTS_VALUE && impl_->fmt->duration > 0)
    return double(impl_->fmt->duration) / AV_TIME_BASE;
  return 0.0;
}

std::string VideoDecoder::codec() const {
  return nameOr(avcodec_get_name(impl_->stream->codecpar->codec_id));
}

std::string VideoDecoder::pixelFormat() const {
  return nameOr(av_get_pix_fmt_name(static_cast<AVPixelFormat>(impl_->stream->codecpar->format)));
}

VideoColour VideoDecoder::colour() const {
  const AVCodecParameters* p = impl_->stream->codecpar;
  return {nameOr(av_color_space_name(p->color_space)),
          nameOr(av_color_primaries_name(p->color_primaries)),
          nameOr(av_color_transfer_name(p->color_trc)),
          nameOr(av_color_range_name(p->color_range))};
}

bool VideoDecoder::read(Image& out) {
  Impl& m = *impl_;
  if (!m.next()) return false;
  const AVFrame* f = m.frame;
  const auto src_fmt = static_cast<AVPixelFormat>(f->format);
  m.sws = sws_getCachedContext(
      m.sws, f->width, f->height, src_fmt, f->width, f->height, AV_PIX_FMT_RGBA,
      SWS_BILINEAR | SWS_ACCURATE_RND | SWS_FULL_CHR_H_INT, nullptr, nullptr, nullptr);
  if (!m.sws)
    m.fail("cannot create a converter from " + nameOr(av_get_pix_fmt_name(src_fmt)) + " to RGBA",
           0);
  int space = SWS_CS_DEFAULT;  // BT.601 when untagged
  switch (f->colorspace) {
    case AVCOL_SPC_BT709:
      space = SWS_CS_ITU709;
      break;
    case AVCOL_SPC_FCC:
      space = SWS_CS_FCC;
      break;
    case AVCOL_SPC_SMPTE240M:
      space = SWS_CS_SMPTE240M;
      break;
    case AVCOL_SPC_BT2020_NCL:
    case AVCOL_SPC_BT2020_CL:
      space = SWS_CS_BT2020;
      break;
    default:
      break;
  }
  const int* coeffs = sws_getCoefficients(space);
  const int src_range = f->color_range == AVCOL_RANGE_JPEG ? 1 : 0;
  sws_setColorspaceDetails(m.sws, coeffs, src_range, coeffs, 1, 0, 1 << 16, 1 << 16);
  if (out.width != f->width || out.height != f->height ||
      out.pixels.size() != std::size_t(f->width) * f->height * 4)
    out = Image(f->width, f->height);
  out.layout = PixelLayout::Rgba;  // a reused image may have held Bgra bytes
  std::uint8_t* dst[1] = {out.pixels.data()};
  const int dst_stride[1] = {f->width * 4};
  sws_scale(m.sws, f->data, f->linesize, 0, f->height, dst, dst_stride);
  return true;
}

bool VideoDecoder::readLuma(std::vector<std::uint8_t>& y) {
  Impl& m = *impl_;
  if (!m.next()) return false;
  const AVFrame* f = m.frame;
  const AVPixFmtDescriptor* d = av_pix_fmt_desc_get(static_cast<AVPixelFormat>(f->format));
  if (!d || (d->flags & (AV_PIX_FMT_FLAG_RGB | AV_PIX_FMT_FLAG_PAL)) || d->comp[0].depth != 8 ||
      d->comp[0].step != 1)
    m.fail("readLuma needs an 8-bit planar YUV stream, not " + nameOr(d ? d->name : nullptr), 0);
  y.resize(std::size_t(f->width) * f->height);
  for (int row = 0; row < f->height; ++row)
    std::memcpy(y.data() + std::size_t(row) * f->width,
                f->data[0] + std::ptrdiff_t(row) * f->linesize[0], std::size_t(f->width));
  return true;
}

long VideoDecoder::countFrames() {
  while (impl_->next()) {
  }
  return impl_->frames;
}

long VideoDecoder::framesRead() const {
  return impl_->frames;
}

}  // namespace panflow::io

// H.264 / MP4 video output (libx264 through libavcodec + libavformat, FFmpeg
// 5.1 API) and a decoder to check what was written.
//
// Output format: H.264 (libx264), yuv420p, limited ("TV") range, BT.709
// matrix, primaries and transfer (tagged in the stream and the container;
// the RGBA -> YUV conversion uses the BT.709 matrix too), constant frame rate,
// MP4 with movflags=+faststart (index in front, for web playback). The alpha
// channel of the frames is ignored.
//
// Sizes: yuv420p needs even width and height. Odd sizes are REJECTED with a
// panflow::Error (no padding, so a decoded frame always has the size of the
// frames that were added); checkVideoSize() lets a caller validate a
// configuration before any work is done.
//
// Atomic output: the MP4 is written to "<path>.tmp.<pid>.<random>", which is held by
// an io::AtomicFile (so it is in the Ctrl-C temp-file registry and
// io::removeAllTempFiles() deletes it), and renamed onto <path> by finish().
// An encoder destroyed without a successful finish() removes the temp file,
// and <path> is never touched.
//
// libav logging is set to AV_LOG_ERROR (process-wide) by the first encoder or
// decoder; errors reach the caller as exceptions naming the path and the
// libav error text.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "panflow/core/image.hpp"

namespace panflow::io {

// Throws panflow::Error (saying what would be valid) unless 2 <= width,
// height <= 16384 and both are even.
void checkVideoSize(int width, int height);

// The exact frame rate a VideoEncoder uses for `fps` (frames per second =
// num / den): rates within 0.005 of an NTSC rate k * 1000/1001 (k = 24, 30,
// 48, 60, 120, 240; e.g. 29.97, 23.976, 59.94) become exactly that, anything
// else the nearest fraction with den <= 1000 (e.g. 12.5 = 25/2). Throws
// panflow::Error unless 0 < fps <= 1000.
struct FrameRate {
  int num = 0, den = 1;
  double value() const { return double(num) / den; }
};
FrameRate frameRateForFps(double fps);

// The encoder's colour conversion: 8-bit RGBA (alpha ignored; rows `stride`
// bytes apart) to limited-range BT.709 YUV 4:2:0 planes, each chroma sample
// from the mean of its 2x2 pixels (centred siting, tagged so in the stream). Y = 16 + 219 (0.2126 R
// + 0.7152 G + 0.0722 B) / 255, Cb = 128 + 224 (B - Y') / (1.8556 * 255), Cr = 128 + 224 (R - Y') /
// (1.5748 * 255) with Y' = 0.2126 R + 0.7152 G + 0.0722 B, rounded to nearest. `width` and `height`
// must be even.
struct Yuv420Planes {
  std::uint8_t *y, *u, *v;
  int y_stride, u_stride, v_stride;
};
void rgbaToYuv420(const std::uint8_t* rgba, int stride, int width, int height,
                  const Yuv420Planes& out);
// The same from B, G, R, A bytes (a Cairo canvas's pixels on a little-endian
// machine): the same values for the same colours.
void bgraToYuv420(const std::uint8_t* bgra, int stride, int width, int height,
                  const Yuv420Planes& out);

// The movie's x264 preset. superfast at crf 21 has the luma PSNR of
// veryfast at crf 20 (about 42.7-43.0 dB against a lossless encoding of a
// movie of the default scene) with 37 % fewer of x264's instructions per
// frame, for a file about 16 % larger at equal PSNR (docs/benchmarks.md,
// "The encoder's CPU per frame"); ultrafast would save more but has no
// deblocking and makes files 60 % larger.
inline constexpr const char* kDefaultPreset = "superfast";

class VideoEncoder {
 public:
  // Validates everything (size as checkVideoSize, fps as frameRateForFps,
  // crf 0..51, preset one of ultrafast superfast veryfast faster fast medium
  // slow slower veryslow placebo) before creating the temp file, then opens
  // the encoder and writes the MP4 header. `x264_params` ("key=value:..."
  // in x264's own option names, applied after the preset and crf and after
  // panflow's settings) is for comparing encoder settings. Throws
  // panflow::Error naming the path (and the libav error text where there is
  // one).
  VideoEncoder(const std::string& path, int width, int height, double fps, int crf,
               const std::string& preset = kDefaultPreset, const std::string& x264_params = "");
  ~VideoEncoder();  // without finish(): removes the temp file
  VideoEncoder(const VideoEncoder&) = delete;
  VideoEncoder& operator=(const VideoEncoder&) = delete;

  // Converts (RGBA or BGRA, as frame.layout says, to YUV 4:2:0, BT.709) and
  // encodes one frame, shown for 1/fps s. The frame must have the encoder's
  // width and height. Throws panflow::Error on a wrong size, after finish(),
  // or on an encoding or write error (the encoder is then failed: only
  // destruction is left).
  void add(const Image& frame);

  // Flushes the encoder, writes the index (moved to the front), syncs and
  // renames the temp file onto path(). N frames at F fps then report a
  // duration of N/F s. Throws panflow::Error (path + libav/system message) on
  // failure, or if there are no frames or it was already called; on failure
  // path() is untouched and the temp file is removed by the destructor.
  void finish();

  const std::string& path() const;
  int width() const;
  int height() const;
  FrameRate frameRate() const;
  long frameCount() const;  // frames added so far
  bool finished() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Colour description of a decoded stream, as libav names it ("bt709", "tv",
// "unknown", ...).
struct VideoColour {
  std::string space, primaries, transfer, range;
};

// Reads a video file (any container/codec libavformat/libavcodec know; meant
// for the MP4s VideoEncoder writes) frame by frame in display order.
class VideoDecoder {
 public:
  // Opens the file and its best video stream. Throws panflow::InputError
  // naming the file (and the libav error text) if it cannot be opened, has
  // no video stream or no decoder for it.
  explicit VideoDecoder(const std::string& path);
  ~VideoDecoder();
  VideoDecoder(const VideoDecoder&) = delete;
  VideoDecoder& operator=(const VideoDecoder&) = delete;

  int width() const;
  int height() const;
  double fps() const;               // the stream's avg_frame_rate (r_frame_rate if unset)
  double duration() const;          // seconds: stream duration, else container duration, else 0
  std::string codec() const;        // e.g. "h264"
  std::string pixelFormat() const;  // e.g. "yuv420p"
  VideoColour colour() const;       // from the stream parameters

  // Decodes the next frame into `frame` as RGBA8 (alpha 255), converting
  // with the stream's own matrix and range (BT.601 if untagged). Returns
  // false at the end of the stream. Throws panflow::InputError on a read or
  // decode error.
  bool read(Image& frame);

  // Decodes the next frame and returns its raw luma plane (width * height
  // bytes, the coded values, e.g. 16..235 for limited range) in `y`, for
  // checking the encoder's colour matrix. False at the end of the stream.
  bool readLuma(std::vector<std::uint8_t>& y);

  // Decodes the rest of the stream without converting it and returns the
  // total number of frames in it (those already read included).
  long countFrames();

  long framesRead() const;  // frames decoded so far

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace panflow::io

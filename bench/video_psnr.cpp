// Luma PSNR of a video against a reference video of the same frames (for
// example a lossless crf 0 encoding), for comparing encoder settings:
//   panflow_video_psnr [--rgb] REFERENCE.mp4 TEST.mp4
// Prints the PSNR of the luma planes over all frames (from the mean squared
// error), the lowest PSNR of a single frame and both file sizes. With --rgb:
// of the decoded RGB frames instead (colour changes too), with the largest
// difference of a channel.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "panflow/io/video.hpp"

int main(int argc, char** argv) {
  const bool rgb = argc == 4 && std::string(argv[1]) == "--rgb";
  if (argc != 3 && !rgb) {
    std::fprintf(stderr, "usage: %s [--rgb] REFERENCE.mp4 TEST.mp4\n", argv[0]);
    return 2;
  }
  if (rgb) ++argv;
  panflow::io::VideoDecoder ref(argv[1]), test(argv[2]);
  if (ref.width() != test.width() || ref.height() != test.height()) {
    std::fprintf(stderr, "the videos differ in size\n");
    return 1;
  }
  std::vector<std::uint8_t> a, b;
  panflow::Image ai, bi;
  // Frame by frame: luma planes, or the RGB bytes of decoded frames (alpha skipped).
  auto next = [&](panflow::io::VideoDecoder& d, std::vector<std::uint8_t>& out,
                  panflow::Image& image) {
    if (!rgb) return d.readLuma(out);
    if (!d.read(image)) return false;
    out.clear();
    for (std::size_t i = 0; i < image.pixels.size(); ++i)
      if (i % 4 != 3) out.push_back(image.pixels[i]);
    return true;
  };
  double total = 0, worst = 1e300;
  int largest = 0;
  long frames = 0;
  auto psnr = [](double mse) { return mse > 0 ? 10 * std::log10(255.0 * 255.0 / mse) : 99.0; };
  while (next(ref, a, ai)) {
    if (!next(test, b, bi)) {
      std::fprintf(stderr, "%s has fewer frames than %s\n", argv[2], argv[1]);
      return 1;
    }
    double sum = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const double d = double(a[i]) - double(b[i]);
      sum += d * d;
      largest = std::max(largest, std::abs(int(a[i]) - int(b[i])));
    }
    const double mse = sum / double(a.size());
    total += mse;
    worst = std::min(worst, psnr(mse));
    ++frames;
  }
  if (frames == 0) return 1;
  if (next(test, b, bi)) {
    std::fprintf(stderr, "%s has more frames than %s\n", argv[2], argv[1]);
    return 1;
  }
  std::printf(
      "%ld frames: %s PSNR %.2f dB (lowest frame %.2f dB, largest difference %d), %s %ju bytes, %s "
      "%ju bytes\n",
      frames, rgb ? "RGB" : "luma", psnr(total / double(frames)), worst, largest, argv[1],
      std::uintmax_t(std::filesystem::file_size(argv[1])), argv[2],
      std::uintmax_t(std::filesystem::file_size(argv[2])));
  return 0;
}

// Luma PSNR of a video against a reference video of the same frames (for
// example a lossless crf 0 encoding), for comparing encoder settings:
//   panflow_video_psnr REFERENCE.mp4 TEST.mp4
// Prints the PSNR of the luma planes over all frames (from the mean squared
// error), the lowest PSNR of a single frame and both file sizes.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

#include "panflow/io/video.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s REFERENCE.mp4 TEST.mp4\n", argv[0]);
    return 2;
  }
  panflow::io::VideoDecoder ref(argv[1]), test(argv[2]);
  if (ref.width() != test.width() || ref.height() != test.height()) {
    std::fprintf(stderr, "the videos differ in size\n");
    return 1;
  }
  std::vector<std::uint8_t> a, b;
  double total = 0, worst = 1e300;
  long frames = 0;
  auto psnr = [](double mse) { return mse > 0 ? 10 * std::log10(255.0 * 255.0 / mse) : 99.0; };
  while (ref.readLuma(a)) {
    if (!test.readLuma(b)) {
      std::fprintf(stderr, "%s has fewer frames than %s\n", argv[2], argv[1]);
      return 1;
    }
    double sum = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
      const double d = double(a[i]) - double(b[i]);
      sum += d * d;
    }
    const double mse = sum / double(a.size());
    total += mse;
    worst = std::min(worst, psnr(mse));
    ++frames;
  }
  if (frames == 0) return 1;
  std::printf("%ld frames: luma PSNR %.2f dB (lowest frame %.2f dB), %s %ju bytes, %s %ju bytes\n",
              frames, psnr(total / double(frames)), worst, argv[1],
              std::uintmax_t(std::filesystem::file_size(argv[1])), argv[2],
              std::uintmax_t(std::filesystem::file_size(argv[2])));
  return 0;
}

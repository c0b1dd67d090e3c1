// Encoder settings against CPU time: decodes the frames of a movie (for
// example a crf 0 movie of `panflow run`) and encodes them again with
// io::VideoEncoder, timing only the encoder's work:
//   panflow_video_encode SOURCE.mp4 OUT.mp4 [--crf N] [--preset P]
//                        [--x264 KEY=VALUE:...] [--frames K]
// Prints the CPU time of VideoEncoder::add() and finish() per frame (this
// thread's CPU clock: with one x264 thread the encoder runs in the caller's
// thread) and the size of OUT.mp4; --frames K stops after K frames (for
// callgrind: --toggle-collect='panflow::io::VideoEncoder::*'). Encode the
// same source with --x264 qp=0 for the lossless reference of
// panflow_video_psnr: both then start from the same YUV frames.
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>

#include "panflow/io/video.hpp"

namespace {

double threadCpuMs() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return 1e3 * double(t.tv_sec) + 1e-6 * double(t.tv_nsec);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) {
    std::fprintf(
        stderr,
        "usage: %s SOURCE.mp4 OUT.mp4 [--crf N] [--preset P] [--x264 KEY=VALUE:...] [--frames K]\n",
        argv[0]);
    return 2;
  }
  int crf = 21;
  long max_frames = 0;
  std::string preset = panflow::io::kDefaultPreset, x264;
  for (int k = 3; k + 1 < argc; k += 2) {
    const std::string key = argv[k];
    if (key == "--crf")
      crf = std::atoi(argv[k + 1]);
    else if (key == "--preset")
      preset = argv[k + 1];
    else if (key == "--frames")
      max_frames = std::atol(argv[k + 1]);
    else if (key == "--x264")
      x264 = argv[k + 1];
    else {
      std::fprintf(stderr, "unknown option %s\n", key.c_str());
      return 2;
    }
  }
  panflow::io::VideoDecoder source(argv[1]);
  panflow::io::VideoEncoder encoder(argv[2], source.width(), source.height(), source.fps(), crf,
                                    preset, x264);
  panflow::Image frame;
  double cpu_ms = 0;
  auto timed = [&](auto&& work) {
    const double t0 = threadCpuMs();
    work();
    cpu_ms += threadCpuMs() - t0;
  };
  while ((max_frames == 0 || encoder.frameCount() < max_frames) && source.read(frame))
    timed([&] { encoder.add(frame); });
  timed([&] { encoder.finish(); });
  const double frames = double(encoder.frameCount());
  std::printf("%ld frames: %.2f ms of CPU per frame (conversion, encoding, muxing), %ju bytes\n",
              encoder.frameCount(), cpu_ms / frames,
              std::uintmax_t(std::filesystem::file_size(argv[2])));
  return 0;
}

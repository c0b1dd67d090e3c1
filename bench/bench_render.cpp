// Rendering and encoding benchmark: milliseconds per frame for the sphere
// view (N = 2175 and 15000, 1280x720 and 1920x1080, with and without the text
// and colour-bar overlays), H.264 encoding and PNG writing. Prints a Markdown
// table. Usage: panflow_bench_render [--frames K]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <vector>

#include "panflow/figures/overlay2d.hpp"
#include "panflow/figures/text.hpp"
#include "panflow/io/png.hpp"
#include "panflow/io/video.hpp"
#include "panflow/render/colour.hpp"
#include "panflow/render/renderer.hpp"
#include "panflow/sim/initial.hpp"

using namespace panflow;
using Clock = std::chrono::steady_clock;

namespace {

double ms(Clock::time_point a, Clock::time_point b) {
  return std::chrono::duration<double, std::milli>(b - a).count();
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

struct Row {
  std::string what;
  double spheres_ms, overlay_ms;
};

Row renderCase(long n, double radius_sigma, int w, int h, int frames) {
  sim::SimConfig config;
  config.particles = n;
  config.pan.radius = radius_sigma * config.material.sigma;
  // A packed bed of the paper's depth (fill fraction 0.5, the densest random bed).
  const sim::ParticleState bed = sim::makeRandomBed(config, 0.5, 1);
  sim::Frame frame;
  frame.position = bed.position;
  frame.velocity = bed.velocity;
  frame.spin = bed.spin;
  render::RenderConfig rc;
  rc.width = w;
  rc.height = h;
  render::Renderer renderer(rc, config);
  render::ParticleColours colours(rc, renderer.kinematics());
  figures::Font font;
  std::vector<double> plain, overlay;
  for (int k = 0; k < frames + 3; ++k) {
    const auto t0 = Clock::now();
    figures::Canvas canvas(renderer.render(frame, colours.colours(frame)));
    const auto t1 = Clock::now();
    figures::drawColourBar(canvas, font, {w - 120, h / 4, 16, h / 2}, colours.mapName(),
                           colours.rangeMin(), colours.rangeMax(), colours.label());
    figures::FrameTextInfo info;
    info.title = "benchmark";
    info.time = 1.0, info.frequency = 25.5, info.alpha_deg = 144, info.frame = k;
    info.omega_t = 0.1, info.omega_r = -0.1;
    figures::drawFrameText(canvas, font, figures::frameTextLines(info));
    const Image composed = canvas.image();
    const auto t2 = Clock::now();
    if (k >= 3) plain.push_back(ms(t0, t1)), overlay.push_back(ms(t1, t2));
  }
  char what[96];
  std::snprintf(what, sizeof what, "N = %ld, R = %.1f sigma, %dx%d", n, radius_sigma, w, h);
  return {what, median(plain), median(overlay)};
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 20;
  for (int k = 1; k < argc; ++k)
    if (std::string(argv[k]) == "--frames" && k + 1 < argc) frames = std::atoi(argv[++k]);
  std::printf("LP_NUM_THREADS=%s, median of %d frames after 3 warm-up frames\n\n",
              std::getenv("LP_NUM_THREADS") ? std::getenv("LP_NUM_THREADS") : "(unset: cores)",
              frames);
  std::printf(
      "| scene | spheres + pan [ms/frame] | text + colour bar [ms/frame] |\n|---|---:|---:|\n");
  Image last;
  for (auto [n, r] : {std::pair<long, double>{2175, 12.5}, {15000, 33.0}})
    for (auto [w, h] : {std::pair<int, int>{1280, 720}, {1920, 1080}}) {
      const Row row = renderCase(n, r, w, h, frames);
      std::printf("| %s | %.1f | %.2f |\n", row.what.c_str(), row.spheres_ms, row.overlay_ms);
      std::fflush(stdout);
    }

  // Encoding and PNG: frames of the default scene's look.
  sim::SimConfig config;
  const sim::ParticleState bed = sim::makeRandomBed(config, 0.5, 1);
  sim::Frame frame;
  frame.position = bed.position, frame.velocity = bed.velocity, frame.spin = bed.spin;
  render::RenderConfig rc;
  render::Renderer renderer(rc, config);
  render::ParticleColours colours(rc, renderer.kinematics());
  const Image image = renderer.render(frame, colours.colours(frame));
  const std::string dir = std::filesystem::temp_directory_path() / "panflow_bench_render";
  std::filesystem::create_directories(dir);
  {
    io::VideoEncoder encoder(dir + "/bench.mp4", image.width, image.height, 30, 20);
    std::vector<double> t;
    for (int k = 0; k < 4 * frames; ++k) {
      const auto t0 = Clock::now();
      encoder.add(image);
      t.push_back(ms(t0, Clock::now()));
    }
    const auto t0 = Clock::now();
    encoder.finish();
    const double flush = ms(t0, Clock::now());
    double sum = flush;
    for (double x : t) sum += x;
    std::printf("\n| output (1280x720) | ms/frame |\n|---|---:|\n");
    std::printf("| H.264 veryfast crf 20, RGBA->YUV + encode + mux (mean incl. flush) | %.1f |\n",
                sum / t.size());
  }
  for (int level : {1, 6}) {
    std::vector<double> t;
    for (int k = 0; k < 5; ++k) {
      const auto t0 = Clock::now();
      io::writePng(dir + "/bench.png", image, level);
      t.push_back(ms(t0, Clock::now()));
    }
    std::printf("| PNG level %d | %.1f |\n", level, median(t));
  }
  std::filesystem::remove_all(dir);
  return 0;
}

// Rendering and encoding benchmark: milliseconds per frame for the sphere
// view (N = 2175 and 15000, 1280x720 and 1920x1080, with and without the text
// and colour-bar overlays), H.264 encoding and PNG writing, and the frames
// per second of drawing plus encoding, in turn on one thread and as the
// two-stage pipeline of `panflow run` (render thread -> encoder thread).
// Prints Markdown tables. Usage: panflow_bench_render [--frames K]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "panflow/core/pipeline.hpp"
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

// Drawing (3D view, colour bar, text) plus H.264 encoding of `frames`
// frames: frames per second of wall time, serial and pipelined.
struct Throughput {
  std::string what;
  double serial_fps, pipelined_fps;
};

Throughput throughputCase(long n, double radius_sigma, int w, int h, int frames,
                          const std::string& dir) {
  sim::SimConfig config;
  config.particles = n;
  config.pan.radius = radius_sigma * config.material.sigma;
  const sim::ParticleState bed = sim::makeRandomBed(config, 0.5, 1);
  render::RenderConfig rc;
  rc.width = w;
  rc.height = h;
  auto drawer = [&, bed](render::Renderer& renderer, render::ParticleColours& colours,
                         figures::Font& font, int k) {
    sim::Frame frame;
    frame.position = bed.position, frame.velocity = bed.velocity, frame.spin = bed.spin;
    frame.time = config.pan.drive_start + 0.002 * k;  // the pan moves between frames
    figures::Canvas canvas(renderer.render(frame, colours.colours(frame)));
    figures::drawColourBar(canvas, font, {w - 120, h / 4, 16, h / 2}, colours.mapName(),
                           colours.rangeMin(), colours.rangeMax(), colours.label());
    figures::FrameTextInfo info;
    info.title = "benchmark";
    info.time = frame.time, info.frequency = 25.5, info.alpha_deg = 144, info.frame = k;
    figures::drawFrameText(canvas, font, figures::frameTextLines(info));
    return canvas.image();
  };
  double serial_fps = 0, pipelined_fps = 0;
  {
    render::Renderer renderer(rc, config);
    render::ParticleColours colours(rc, renderer.kinematics());
    figures::Font font;
    drawer(renderer, colours, font, 0);  // shader JIT
    io::VideoEncoder encoder(dir + "/serial.mp4", w, h, 30, 21);
    const auto t0 = Clock::now();
    for (int k = 0; k < frames; ++k) encoder.add(drawer(renderer, colours, font, k));
    encoder.finish();
    serial_fps = frames / (1e-3 * ms(t0, Clock::now()));
  }
  {
    io::VideoEncoder encoder(dir + "/pipelined.mp4", w, h, 30, 21);
    using Pipeline = TwoStagePipeline<int, Image>;
    Pipeline pipeline(
        [&](Pipeline::WarmUp&) {
          auto renderer = std::make_shared<render::Renderer>(rc, config);
          auto colours = std::make_shared<render::ParticleColours>(rc, renderer->kinematics());
          auto font = std::make_shared<figures::Font>();
          drawer(*renderer, *colours, *font, 0);  // shader JIT
          return Pipeline::FirstStage(
              [=](int& k, auto&) { return drawer(*renderer, *colours, *font, k); });
        },
        [&](Image& image) { encoder.add(image); }, std::size_t(frames), 3);
    const auto t0 = Clock::now();
    for (int k = 0; k < frames; ++k) pipeline.push(k, 1);
    pipeline.finish();
    encoder.finish();
    pipelined_fps = frames / (1e-3 * ms(t0, Clock::now()));
  }
  char what[96];
  std::snprintf(what, sizeof what, "N = %ld, R = %.1f sigma, %dx%d", n, radius_sigma, w, h);
  return {what, serial_fps, pipelined_fps};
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
    io::VideoEncoder encoder(dir + "/bench.mp4", image.width, image.height, 30, 21);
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
    std::printf("| H.264 %s crf 21, RGBA->YUV + encode + mux (mean incl. flush) | %.1f |\n",
                io::kDefaultPreset, sum / t.size());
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

  std::printf(
      "\n| drawing + H.264 encoding (%d frames, oblique camera) | in turn [frames/s] | "
      "render thread -> encoder thread [frames/s] |\n|---|---:|---:|\n",
      4 * frames);
  for (auto [n, r, w, h] : {std::tuple<long, double, int, int>{2175, 12.5, 1280, 720},
                            {2175, 12.5, 1920, 1080},
                            {15000, 33.0, 1280, 720},
                            {15000, 33.0, 1920, 1080}}) {
    const Throughput t = throughputCase(n, r, w, h, 4 * frames, dir);
    std::printf("| %s | %.1f | %.1f |\n", t.what.c_str(), t.serial_fps, t.pipelined_fps);
    std::fflush(stdout);
  }
  std::filesystem::remove_all(dir);
  return 0;
}

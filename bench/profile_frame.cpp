// One rendering case for profiling and pixel comparison: renders the random
// bed of bench_render (fill fraction 0.5) K times after one warm-up frame
// (which compiles the shaders) and can write the last frame as PNG or compare
// it with a PNG written earlier (exact: count, largest and mean difference of
// the colour channels). Under callgrind, only the K measured frames are
// instrumented:
//   LP_NUM_THREADS=0 valgrind --tool=callgrind --instr-atstart=no
//       build/release/bench/panflow_profile_frame --frames 3
// Options: --particles N --radius R (sigma) --size WxH --camera oblique|top|side|cutaway
//   --frames K --no-wall --guides --lid --samples S --arrows (a scene arrow on every
//   16th particle) --arrow-stride K (on every K-th instead) --bottom-arrows (the
//   bottom-arrows overlay's arrows, as the movie draws them: one per occupied cell
//   of the bottom layer) --margins L,T,R,B (pixels kept for the movie's text and
//   colour bar) --bgra (read back in the movie's layout) --new-images (each frame read
//   into a new image instead of the last one's buffer, as before the movie reused
//   them) --png OUT.png --compare REF.png --diff OUT.png
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#if defined(__has_include)
#if __has_include(<valgrind/callgrind.h>)
#include <valgrind/callgrind.h>
#endif
#endif
#ifndef CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_START_INSTRUMENTATION
#define CALLGRIND_STOP_INSTRUMENTATION
#endif

#include "panflow/analysis/fields.hpp"
#include "panflow/analysis/measures.hpp"
#include "panflow/io/png.hpp"
#include "panflow/render/colour.hpp"
#include "panflow/render/renderer.hpp"
#include "panflow/sim/initial.hpp"

using namespace panflow;

int main(int argc, char** argv) {
  long particles = 2175;
  double radius_sigma = 12.5;
  int width = 1280, height = 720, frames = 3;
  std::string camera = "oblique", png, compare, diff;
  bool wall = true, guides = false, lid = false, arrows = false, bottom_arrows = false,
       new_images = false;
  render::FrameMargins margins;
  int samples = 1;
  PixelLayout layout = PixelLayout::Rgba;
  std::size_t arrow_stride = 16;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto next = [&]() -> std::string {
      if (k + 1 >= argc) {
        std::fprintf(stderr, "%s needs a value\n", a.c_str());
        std::exit(2);
      }
      return argv[++k];
    };
    if (a == "--particles")
      particles = std::atol(next().c_str());
    else if (a == "--radius")
      radius_sigma = std::atof(next().c_str());
    else if (a == "--size") {
      if (std::sscanf(next().c_str(), "%dx%d", &width, &height) != 2) return 2;
    } else if (a == "--camera")
      camera = next();
    else if (a == "--frames")
      frames = std::max(1, std::atoi(next().c_str()));
    else if (a == "--no-wall")
      wall = false;
    else if (a == "--guides")
      guides = true;
    else if (a == "--lid")
      lid = true;
    else if (a == "--arrows")
      arrows = true;
    else if (a == "--arrow-stride")
      arrows = true, arrow_stride = std::size_t(std::max(1, std::atoi(next().c_str())));
    else if (a == "--bottom-arrows")
      bottom_arrows = true;
    else if (a == "--margins") {
      if (std::sscanf(next().c_str(), "%d,%d,%d,%d", &margins.left, &margins.top, &margins.right,
                      &margins.bottom) != 4)
        return 2;
    } else if (a == "--bgra")
      layout = PixelLayout::Bgra;
    else if (a == "--new-images")
      new_images = true;
    else if (a == "--samples")
      samples = std::max(1, std::atoi(next().c_str()));
    else if (a == "--png")
      png = next();
    else if (a == "--compare")
      compare = next();
    else if (a == "--diff")
      diff = next();
    else {
      std::fprintf(stderr, "unknown option %s (see the file comment)\n", a.c_str());
      return 2;
    }
  }
  sim::SimConfig config;
  config.particles = particles;
  config.pan.radius = radius_sigma * config.material.sigma;
  sim::Frame frame;
  if (particles > 0) {
    const sim::ParticleState bed = sim::makeRandomBed(config, 0.5, 1);
    frame.position = bed.position, frame.velocity = bed.velocity, frame.spin = bed.spin;
  }
  render::RenderConfig rc;
  rc.width = width, rc.height = height;
  rc.show_wall = wall;
  rc.show_guides = guides;
  rc.show_lid = lid;
  rc.samples = samples;
  rc.margins = margins;
  rc.read_back = layout;
  rc.camera.preset = camera == "top"       ? render::CameraPreset::Top
                     : camera == "side"    ? render::CameraPreset::Side
                     : camera == "cutaway" ? render::CameraPreset::CutAway
                                           : render::CameraPreset::Oblique;
  render::Renderer renderer(rc, config);
  render::ParticleColours colours(rc, renderer.kinematics());
  frame.time = config.pan.drive_start;
  const std::vector<Rgba> c = colours.colours(frame);
  // Arrows along the bed's surface, as the bottom-arrows overlay draws them.
  std::vector<render::SceneArrow> scene_arrows;
  if (arrows)
    for (std::size_t i = 0; i < frame.position.size(); i += arrow_stride)
      scene_arrows.push_back(
          {frame.position[i], frame.position[i] + Vec3(1.5, 0.8, 0.3) * config.material.sigma});
  // The movie's bottom arrows (src/app/movie.cpp): from each occupied cell of
  // the bottom layer, one sigma above the bottom, two cells long at the pan's
  // orbital speed. The random bed barely moves, so the layer is given half the
  // bottom's own velocity there: arrows about a cell long, as in a driven bed.
  if (bottom_arrows) {
    const sim::PanKinematics& kin = renderer.kinematics();
    const auto geometry = analysis::MeasureGeometry::fromConfig(config);
    analysis::BottomVelocityField field(
        kin, analysis::BottomFieldOptions::forGeometry(geometry, config.pan));
    field.add(frame);
    const analysis::VectorField f = field.field();
    const sim::PanPose pose = kin.pose(frame.time);
    const double length = analysis::bottomArrowLengthPerSpeed(f, kin, config.pan);
    for (const auto& anchor : analysis::bottomArrowAnchors(f, kin, pose, config.material.sigma)) {
      Vec3 v = 0.5 * sim::PanKinematics::velocityAt(pose, anchor.tail);
      v -= v.dot(pose.normal) * pose.normal;
      scene_arrows.push_back({anchor.tail, anchor.tail + v * length});
    }
  }
  if (!scene_arrows.empty()) {
    double pixels = 0;
    for (const render::SceneArrow& a : scene_arrows)
      pixels += (renderer.project(a.tip, frame.time) - renderer.project(a.tail, frame.time)).norm();
    std::printf("%zu scene arrows, %.1f px long on average\n", scene_arrows.size(),
                pixels / double(scene_arrows.size()));
  }
  // The first frame compiles the shaders: not measured.
  Image image = renderer.render(frame, c, scene_arrows, layout);

  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  CALLGRIND_START_INSTRUMENTATION;
  for (int k = 0; k < frames; ++k)
    image =
        renderer.render(frame, c, scene_arrows, layout, new_images ? Image() : std::move(image));
  CALLGRIND_STOP_INSTRUMENTATION;
  const double ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
  std::printf("%ld particles (%zu drawn), %dx%d %s: %.2f ms/frame (mean of %d)\n", particles,
              renderer.spheresDrawn(), width, height, camera.c_str(), ms / frames, frames);

  image = withLayout(std::move(image), PixelLayout::Rgba);  // compared byte by byte below
  if (!png.empty()) io::writePng(png, image, 1);
  if (!compare.empty()) {
    const Image ref = io::readPng(compare);
    if (ref.width != image.width || ref.height != image.height) {
      std::printf("size differs from %s\n", compare.c_str());
      return 1;
    }
    long differing = 0;
    int largest = 0;
    double sum = 0;
    Image d = image;
    for (std::size_t i = 0; i < image.pixels.size(); i += 4) {
      int m = 0;
      for (int ch = 0; ch < 3; ++ch) {
        const int e = std::abs(int(image.pixels[i + ch]) - int(ref.pixels[i + ch]));
        m = std::max(m, e);
        sum += e;
      }
      differing += m > 0;
      largest = std::max(largest, m);
      const auto grey = std::uint8_t(255 - std::min(255, 16 * m));
      d.pixels[i] = d.pixels[i + 1] = d.pixels[i + 2] = grey, d.pixels[i + 3] = 255;
    }
    std::printf("against %s: %ld pixels differ, largest channel difference %d, mean %.4f\n",
                compare.c_str(), differing, largest, sum / (image.pixels.size() / 4 * 3));
    if (!diff.empty()) io::writePng(diff, d, 1);
    return differing ? 1 : 0;
  }
  return 0;
}

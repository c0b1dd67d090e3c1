#include "thumbnail.hpp"

#include <algorithm>
#include <cmath>

#include "panflow/analysis/measures.hpp"
#include "panflow/figures/overlay2d.hpp"
#include "panflow/render/colour.hpp"
#include "panflow/render/renderer.hpp"

namespace panflow::app {

namespace {

// Particles within sigma/2 of the vertical plane through the pan centre
// along lab x, at their height above the bottom plane: s across, h up.
Image crossSection(const io::Scene& scene, const sim::Frame& frame,
                   const std::vector<Rgba>& colours, int width) {
  const sim::SimConfig& c = scene.sim;
  const sim::PanKinematics kin(c.pan);
  const double sigma = c.material.sigma;
  const double half = c.pan.radius + c.pan.orbit_radius;
  const double scale = width / (2 * half);  // px per m
  // Up to the lid (gas fills it), at most as tall as wide.
  const double top = std::min(
      c.pan.has_lid ? c.pan.lid_height : 6 * analysis::MeasureGeometry::fromConfig(c).bed_depth,
      2 * half);
  const int height = static_cast<int>(std::ceil(top * scale));
  figures::Canvas canvas(Image(width, height, {236, 236, 240, 255}));
  const sim::PanPose pose = kin.pose(frame.time);
  for (std::size_t i = 0; i < frame.position.size(); ++i) {
    const Vec3 d = frame.position[i] - pose.centre;
    if (std::abs(d.y()) > 0.5 * sigma) continue;
    const double h = pose.normal.dot(frame.position[i]) - kin.bottomOffset();
    const double r = std::sqrt(std::max(0.25 * sigma * sigma - d.y() * d.y(), 0.0));
    figures::fillDisc(canvas, (d.x() + half) * scale, height - h * scale, r * scale, colours[i]);
  }
  // The bottom and the side wall where the section cuts them.
  figures::fillRect(canvas, {0, height - 2, width, 2}, {60, 60, 70, 255});
  for (double side : {-1.0, 1.0}) {
    const int x = static_cast<int>(std::lround((side * c.pan.radius + half) * scale));
    figures::fillRect(canvas, {x - 1, 0, 2, height}, {60, 60, 70, 255});
  }
  return canvas.image();
}

}  // namespace

struct ThumbnailPainter::Impl {
  io::Scene scene;
  render::RenderConfig rc;
  sim::PanKinematics kin;
  render::ParticleColours colours;
  render::Renderer renderer;

  static render::RenderConfig thumbnailConfig(const io::Scene& scene) {
    render::RenderConfig rc = scene.render;
    rc.width = rc.height = kThumbnailSize;
    rc.camera = render::CameraConfig{};
    rc.camera.preset = render::CameraPreset::Top;
    rc.colour = render::ColourMode::TracerRadius;
    rc.colour_map = "";
    rc.show_text = rc.show_colour_bar = rc.show_guides = rc.show_lid = false;
    rc.overlay = render::Overlay::None;
    rc.samples = 1;
    return rc;
  }
  static render::ParticleColours::Options tracerOptions() {
    render::ParticleColours::Options options;
    options.tracer_bands = kThumbnailTracerBands;
    return options;
  }
  static io::Scene withConfig(io::Scene scene, const sim::SimConfig& config) {
    scene.sim = config;
    return scene;
  }
  Impl(const io::Scene& s, const sim::SimConfig& config)
      : scene(withConfig(s, config)),
        rc(thumbnailConfig(scene)),
        kin(scene.sim.pan),
        colours(rc, kin, tracerOptions()),
        renderer(rc, scene.sim) {}
};

ThumbnailPainter::ThumbnailPainter(const io::Scene& scene, const sim::SimConfig& config)
    : impl_(std::make_unique<Impl>(scene, config)) {}
ThumbnailPainter::~ThumbnailPainter() = default;

void ThumbnailPainter::fixBands(const sim::Frame& frame) {
  impl_->colours.colours(frame);
}

Image ThumbnailPainter::draw(const sim::Frame& frame) {
  const std::vector<Rgba> c = impl_->colours.colours(frame);
  const Image top = impl_->renderer.render(frame, c);
  const Image section = crossSection(impl_->scene, frame, c, kThumbnailSize);

  const int gap = 4;
  Image out(2 * kThumbnailSize + gap, std::max(kThumbnailSize, section.height),
            {255, 255, 255, 255});
  auto paste = [&](const Image& src, int ox, int oy) {
    for (int y = 0; y < src.height; ++y)
      for (int x = 0; x < src.width; ++x)
        if (out.contains(ox + x, oy + y)) out.set(ox + x, oy + y, src.at(x, y));
  };
  paste(top, 0, (out.height - top.height) / 2);
  paste(section, kThumbnailSize + gap, (out.height - section.height) / 2);
  return out;
}

Image stateThumbnail(const io::Scene& scene, const sim::Frame& first, const sim::Frame& last) {
  ThumbnailPainter painter(scene, scene.sim);
  painter.fixBands(first);
  return painter.draw(last);
}

}  // namespace panflow::app

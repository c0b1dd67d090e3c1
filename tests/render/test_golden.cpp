// Golden image: a small fixed snapshot rendered in each camera preset is
// compared with a reference PNG within a tolerance, so that any change in how
// a frame looks is noticed. After an intended change of the look, refresh the
// references (and look at them) with:
//   PANFLOW_UPDATE_GOLDEN=1 build/release/tests/test_render --gtest_filter='Golden*'
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <string>

#include "panflow/io/png.hpp"
#include "panflow/render/colour.hpp"
#include "panflow/render/renderer.hpp"
#include "panflow/sim/kinematics.hpp"

namespace {

using panflow::Image;
using panflow::Vec3;
namespace render = panflow::render;
namespace sim = panflow::sim;

// 3 rings of particles resting on the bottom plus a few above, at the pan's
// pose of drive time 0, with speeds rising with the ring index.
sim::Frame fixedFrame(const sim::SimConfig& config) {
  const sim::PanKinematics kin(config.pan);
  const sim::PanPose pose = kin.pose(0);
  const double s = config.material.sigma;
  sim::Frame f;
  for (int ring = 0; ring < 3; ++ring) {
    const double r = (3 + 3.5 * ring) * s;
    const int count = 8 + 8 * ring;
    for (int k = 0; k < count; ++k) {
      const double a = 2 * panflow::kPi * k / count;
      const double z = 0.5 * s + (k % 4 == 0 ? s : 0.0);
      f.position.push_back(kin.toLab(pose, Vec3(r * std::cos(a), r * std::sin(a), z)));
      f.velocity.push_back(Vec3(-std::sin(a), std::cos(a), 0) * (0.2 + 0.3 * ring));
      f.spin.push_back(Vec3::Zero());
    }
  }
  return f;
}

double meanAbsoluteError(const Image& a, const Image& b) {
  double sum = 0;
  for (std::size_t i = 0; i < a.pixels.size(); i += 4)
    for (int c = 0; c < 3; ++c) sum += std::abs(int(a.pixels[i + c]) - int(b.pixels[i + c]));
  return sum / (a.pixels.size() / 4 * 3);
}

void checkGolden(render::CameraPreset preset, const std::string& name) {
  sim::SimConfig config;
  render::RenderConfig rc;
  rc.width = 320;
  rc.height = 180;
  rc.camera.preset = preset;
  rc.colour = render::ColourMode::Speed;
  rc.colour_min = 0;
  rc.colour_max = 1;
  const sim::Frame frame = fixedFrame(config);
  config.particles = static_cast<long>(frame.position.size());
  render::Renderer renderer(rc, config);
  render::ParticleColours colours(rc, renderer.kinematics());
  const Image image = renderer.render(frame, colours.colours(frame));
  const std::string path = std::string(PANFLOW_SOURCE_DIR) + "/tests/data/golden_" + name + ".png";
  if (std::getenv("PANFLOW_UPDATE_GOLDEN")) {
    panflow::io::writePng(path, image, 9);
    GTEST_SKIP() << "wrote " << path;
  }
  ASSERT_TRUE(std::filesystem::exists(path)) << path << " is missing (see the file comment)";
  const Image golden = panflow::io::readPng(path);
  ASSERT_EQ(golden.width, image.width);
  ASSERT_EQ(golden.height, image.height);
  // Tolerance: rasterisation may differ at a few edge pixels between Mesa
  // builds; anything that changes the picture moves the mean far more.
  long far = 0;
  for (std::size_t i = 0; i < image.pixels.size(); i += 4)
    for (int c = 0; c < 3; ++c)
      if (std::abs(int(image.pixels[i + c]) - int(golden.pixels[i + c])) > 48) {
        ++far;
        break;
      }
  EXPECT_LT(meanAbsoluteError(image, golden), 1.0) << name;
  EXPECT_LT(far, image.width * image.height / 200) << name;
}

}  // namespace

TEST(Golden, Oblique) {
  checkGolden(render::CameraPreset::Oblique, "oblique");
}
TEST(Golden, Top) {
  checkGolden(render::CameraPreset::Top, "top");
}
TEST(Golden, Side) {
  checkGolden(render::CameraPreset::Side, "side");
}

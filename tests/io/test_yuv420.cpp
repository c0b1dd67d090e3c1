// The encoder's RGBA and BGRA -> YUV 4:2:0 conversions (io::rgbaToYuv420,
// io::bgraToYuv420): against the BT.709 limited-range formulas in closed
// form, against libswscale, and against each other.
#include <gtest/gtest.h>

extern "C" {
#include <libswscale/swscale.h>
}

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <random>
#include <vector>

#include "panflow/core/image.hpp"
#include "panflow/io/video.hpp"

using namespace panflow;

namespace {

struct Planes {
  int width, height;
  std::vector<std::uint8_t> y, u, v;
  Planes(int w, int h)
      : width(w),
        height(h),
        y(std::size_t(w) * h),
        u(std::size_t(w / 2) * (h / 2)),
        v(std::size_t(w / 2) * (h / 2)) {}
  io::Yuv420Planes view() { return {y.data(), u.data(), v.data(), width, width / 2, width / 2}; }
};

// The conversion of an image's own layout.
void toYuv420(const Image& image, const std::uint8_t* pixels, int stride,
              const io::Yuv420Planes& out) {
  if (image.layout == PixelLayout::Bgra)
    io::bgraToYuv420(pixels, stride, image.width, image.height, out);
  else
    io::rgbaToYuv420(pixels, stride, image.width, image.height, out);
}

Planes convert(const Image& image) {
  Planes out(image.width, image.height);
  toYuv420(image, image.pixels.data(), image.width * 4, out.view());
  return out;
}

// Every test runs on both layouts.
class ToYuv420 : public ::testing::TestWithParam<PixelLayout> {
 protected:
  PixelLayout layout() const { return GetParam(); }
};

// The BT.709 limited-range formulas in floating point, unrounded.
struct Yuv {
  double y, u, v;
};
Yuv bt709(double r, double g, double b) {
  const double luma = 0.2126 * r + 0.7152 * g + 0.0722 * b;
  return {16 + 219 * luma / 255, 128 + 224 * (b - luma) / (1.8556 * 255),
          128 + 224 * (r - luma) / (1.5748 * 255)};
}

}  // namespace

TEST_P(ToYuv420, KnownColours) {
  struct Case {
    Rgba rgb;
    int y, u, v;
  };
  // Rounded by hand from the formulas (e.g. red: Y = 16 + 219 * 0.2126 = 62.56).
  const Case cases[] = {{{0, 0, 0, 255}, 16, 128, 128},    {{255, 255, 255, 255}, 235, 128, 128},
                        {{255, 0, 0, 255}, 63, 102, 240},  {{0, 255, 0, 255}, 173, 42, 26},
                        {{0, 0, 255, 255}, 32, 240, 118},  {{128, 128, 128, 255}, 126, 128, 128},
                        {{255, 255, 0, 255}, 219, 16, 138}};
  for (const Case& c : cases) {
    Rgba transparent = c.rgb;
    transparent.a = 0;  // alpha is ignored
    for (Rgba colour : {c.rgb, transparent}) {
      const Planes p = convert(Image(6, 4, colour, layout()));
      for (auto y : p.y)
        ASSERT_EQ(y, c.y) << int(c.rgb.r) << " " << int(c.rgb.g) << " " << int(c.rgb.b);
      for (auto u : p.u)
        ASSERT_EQ(u, c.u) << int(c.rgb.r) << " " << int(c.rgb.g) << " " << int(c.rgb.b);
      for (auto v : p.v)
        ASSERT_EQ(v, c.v) << int(c.rgb.r) << " " << int(c.rgb.g) << " " << int(c.rgb.b);
    }
  }
}

TEST_P(ToYuv420, EveryPixelAndEveryBlockMeanFollowTheFormulas) {
  constexpr int W = 70, H = 48;  // vector loops and their scalar tails
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> byte(0, 255);
  Image image(W, H, {}, layout());  // at() reads the colours in either layout
  for (auto& b : image.pixels) b = std::uint8_t(byte(rng));
  const Planes p = convert(image);
  // Exact rounding, except within 0.03 of a half (fixed-point coefficients).
  auto check = [](double exact, int got, const char* what, int x, int y) {
    const double frac = exact - std::floor(exact);
    if (std::abs(frac - 0.5) < 0.03)
      EXPECT_LE(std::abs(got - exact), 0.51) << what << " at " << x << "," << y;
    else
      EXPECT_EQ(got, int(std::lround(exact))) << what << " at " << x << "," << y;
  };
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      const Rgba c = image.at(x, y);
      check(bt709(c.r, c.g, c.b).y, p.y[std::size_t(y) * W + x], "Y", x, y);
    }
  for (int y = 0; y < H / 2; ++y)
    for (int x = 0; x < W / 2; ++x) {
      double r = 0, g = 0, b = 0;
      for (int dy = 0; dy < 2; ++dy)
        for (int dx = 0; dx < 2; ++dx) {
          const Rgba c = image.at(2 * x + dx, 2 * y + dy);
          r += c.r / 4.0, g += c.g / 4.0, b += c.b / 4.0;
        }
      check(bt709(r, g, b).u, p.u[std::size_t(y) * (W / 2) + x], "Cb", x, y);
      check(bt709(r, g, b).v, p.v[std::size_t(y) * (W / 2) + x], "Cr", x, y);
    }
}

TEST_P(ToYuv420, HonoursStrides) {
  constexpr int W = 8, H = 4, kPad = 12;
  Image image(W, H, Rgba{255, 0, 0, 255}, layout());
  // The same red frame with padding after each row, written into padded planes.
  std::vector<std::uint8_t> padded(std::size_t(W * 4 + kPad) * H, 0);
  for (int y = 0; y < H; ++y)
    std::copy_n(&image.pixels[std::size_t(y) * W * 4], W * 4,
                &padded[std::size_t(y) * (W * 4 + kPad)]);
  std::vector<std::uint8_t> y(std::size_t(W + 3) * H, 0), u(std::size_t(W / 2 + 5) * H / 2, 0),
      v(std::size_t(W / 2 + 5) * H / 2, 0);
  toYuv420(image, padded.data(), W * 4 + kPad,
           {y.data(), u.data(), v.data(), W + 3, W / 2 + 5, W / 2 + 5});
  for (int row = 0; row < H; ++row)
    for (int x = 0; x < W + 3; ++x) EXPECT_EQ(y[std::size_t(row) * (W + 3) + x], x < W ? 63 : 0);
  for (int row = 0; row < H / 2; ++row)
    for (int x = 0; x < W / 2 + 5; ++x) {
      EXPECT_EQ(u[std::size_t(row) * (W / 2 + 5) + x], x < W / 2 ? 102 : 0);
      EXPECT_EQ(v[std::size_t(row) * (W / 2 + 5) + x], x < W / 2 ? 240 : 0);
    }
}

// libswscale's conversion as the encoder used it before (bilinear, accurate
// rounding, BT.709 limited range): luma within one level everywhere; chroma,
// where swscale filters over neighbouring blocks, within one level where the
// colour is constant around a block (away from edges).
TEST_P(ToYuv420, AgreesWithSwscale) {
  constexpr int W = 96, H = 64;
  // Smooth gradients, with squares of flat colour (edges) in them.
  Image image(W, H, {}, layout());
  for (int y = 0; y < H; ++y)
    for (int x = 0; x < W; ++x) {
      Rgba c{std::uint8_t(x * 255 / (W - 1)), std::uint8_t(y * 255 / (H - 1)),
             std::uint8_t((x + y) * 255 / (W + H - 2)), 255};
      if ((x / 16 + y / 16) % 3 == 0)
        c = Rgba{std::uint8_t(40 * (x / 16)), 200, std::uint8_t(60 * (y / 16)), 255};
      image.set(x, y, c);
    }
  const Planes ours = convert(image);

  Planes theirs(W, H);
  const AVPixelFormat source = layout() == PixelLayout::Bgra ? AV_PIX_FMT_BGRA : AV_PIX_FMT_RGBA;
  SwsContext* sws = sws_getContext(W, H, source, W, H, AV_PIX_FMT_YUV420P,
                                   SWS_BILINEAR | SWS_ACCURATE_RND, nullptr, nullptr, nullptr);
  ASSERT_NE(sws, nullptr);
  const int* bt709 = sws_getCoefficients(SWS_CS_ITU709);
  ASSERT_GE(sws_setColorspaceDetails(sws, bt709, 1, bt709, 0, 0, 1 << 16, 1 << 16), 0);
  const std::uint8_t* src[1] = {image.pixels.data()};
  const int src_stride[1] = {W * 4};
  std::uint8_t* dst[3] = {theirs.y.data(), theirs.u.data(), theirs.v.data()};
  const int dst_stride[3] = {W, W / 2, W / 2};
  sws_scale(sws, src, src_stride, 0, H, dst, dst_stride);
  sws_freeContext(sws);

  for (std::size_t i = 0; i < ours.y.size(); ++i)
    ASSERT_LE(std::abs(int(ours.y[i]) - int(theirs.y[i])), 1) << "Y at " << i % W << "," << i / W;
  // A block is "flat" when its 4x4 neighbourhood (the blocks around it) is one colour.
  auto flat = [&](int bx, int by) {
    const Rgba c = image.at(2 * bx, 2 * by);
    for (int y = 2 * by - 1; y <= 2 * by + 2; ++y)
      for (int x = 2 * bx - 1; x <= 2 * bx + 2; ++x)
        if (!image.contains(x, y) || image.at(x, y) != c) return false;
    return true;
  };
  int flat_blocks = 0, gradient_worst = 0;
  for (int by = 0; by < H / 2; ++by)
    for (int bx = 0; bx < W / 2; ++bx) {
      const std::size_t i = std::size_t(by) * (W / 2) + bx;
      const int du = std::abs(int(ours.u[i]) - int(theirs.u[i]));
      const int dv = std::abs(int(ours.v[i]) - int(theirs.v[i]));
      if (flat(bx, by)) {
        ++flat_blocks;
        EXPECT_LE(std::max(du, dv), 1) << "flat block " << bx << "," << by;
      } else {
        gradient_worst = std::max({gradient_worst, du, dv});
      }
    }
  EXPECT_GT(flat_blocks, 50);
  std::printf(
      "[ info ] chroma against swscale elsewhere (gradients, edges): largest difference %d\n",
      gradient_worst);
}

INSTANTIATE_TEST_SUITE_P(Layouts, ToYuv420, ::testing::Values(PixelLayout::Rgba, PixelLayout::Bgra),
                         [](const ::testing::TestParamInfo<PixelLayout>& info) {
                           return info.param == PixelLayout::Bgra ? "Bgra" : "Rgba";
                         });

// The movie hands the encoder BGRA frames where it handed it RGBA ones: the
// same colours give the same planes, bit for bit (odd sizes of the vector
// loops' tails included).
TEST(ToYuv420Layouts, BgraGivesThePlanesOfRgba) {
  for (int w : {2, 6, 16, 70}) {
    constexpr int H = 6;
    std::mt19937 rng(11 + w);
    std::uniform_int_distribution<int> byte(0, 255);
    Image rgba(w, H);
    for (auto& b : rgba.pixels) b = std::uint8_t(byte(rng));
    const Image bgra = withLayout(rgba, PixelLayout::Bgra);
    ASSERT_NE(bgra.pixels, rgba.pixels);
    const Planes a = convert(rgba), b = convert(bgra);
    EXPECT_EQ(a.y, b.y) << w;
    EXPECT_EQ(a.u, b.u) << w;
    EXPECT_EQ(a.v, b.v) << w;
  }
}

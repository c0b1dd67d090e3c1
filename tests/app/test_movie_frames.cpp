// What the movie's frames show besides the bed: the tracer bands' key, the
// pan's sense of rotation, the text panel clear of the pan. Checked on the
// poster (the movie's last frame) of small runs, against the same run with
// the overlay turned off.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "cli_helpers.hpp"
#include "panflow/analysis/colour_maps.hpp"
#include "panflow/io/png.hpp"

using namespace cli_test;

namespace {

// 300 particles, one frame of 480x270 at drive time 0.1 s, no movie file.
const std::string kPoster =
    " run -q --set physics.particles=300 --set 'physics.pan_radius=\"6 sigma\"' --duration 0.15"
    " --set run.settle_time=0.05 --set render.start=0.1 --set render.length=0.001"
    " --set render.width=480 --set render.height=270 --set output.measures=false"
    " --set render.movie=false";

panflow::Image poster(const std::string& name, const std::string& settings) {
  const fs::path out = freshDir(name);
  const Result r =
      run(std::string(PANFLOW_BINARY) + kPoster + " " + settings + " --out " + out.string());
  EXPECT_EQ(r.status, 0) << r.output;
  panflow::Image image;
  if (fs::exists(out / "poster.png")) image = panflow::io::readPng((out / "poster.png").string());
  fs::remove_all(out);
  return image;
}

// Tracer colours get a key where the colour bar would be: with it, every
// band's exact colour fills a swatch of pixels that differ from the frame
// without it (particles are shaded, so their pixels are rarely exact).
TEST(MovieFrames, TracerBandsHaveAKey) {
  for (const char* mode : {"tracer-height", "tracer-radius"}) {
    const std::string colour =
        std::string("--set render.show_text=false --set render.colour=") + mode;
    const panflow::Image with = poster("key_on", colour);
    const panflow::Image without =
        poster("key_off", colour + " --set render.show_colour_bar=false");
    ASSERT_EQ(with.width, 480);
    ASSERT_EQ(without.width, 480);
    for (int band = 0; band < 5; ++band) {
      long swatch = 0;
      for (int y = 0; y < with.height; ++y)
        for (int x = 0; x < with.width; ++x)
          if (with.at(x, y) == panflow::analysis::bandColour(band) &&
              !(without.at(x, y) == with.at(x, y)))
            ++swatch;
      EXPECT_GE(swatch, 64) << mode << ": band " << band << " has no swatch";
    }
  }
}

}  // namespace

namespace {

// The arrow for the pan's sense of rotation on a movie frame: with it on,
// pixels of its ink appear below the pan, and its head (the most ink per
// column) is at the right end: the front of a counter-clockwise orbit
// (model.md M1) seen from the oblique camera runs left to right.
TEST(MovieFrames, RotationArrowShowsTheSense) {
  const panflow::Image with = poster("rotation_on", "--set render.show_text=false");
  const panflow::Image without =
      poster("rotation_off", "--set render.show_text=false --set render.show_rotation=false");
  ASSERT_EQ(with.width, 480);
  ASSERT_EQ(without.width, 480);
  std::vector<int> column(with.width, 0);
  std::vector<double> row_sum(with.width, 0);
  int x0 = with.width, x1 = -1, y0 = with.height;
  for (int y = 0; y < with.height; ++y)
    for (int x = 0; x < with.width; ++x) {
      const panflow::Rgba c = with.at(x, y);
      // The arrow's red ink, blended at its edges: clearly redder than grey.
      if (c.r - c.g > 50 && c.r - c.b > 50 && !(without.at(x, y) == c)) {
        ++column[x];
        row_sum[x] += y;
        x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y);
      }
    }
  EXPECT_GT(y0, with.height / 2) << "the arrow belongs under the pan";
  // The arc is the longest run of columns with ink (the label stands apart,
  // beside the head). Its last fifth (the head) holds more ink per column
  // than its first (the tail).
  int best_start = 0, best_length = 0;
  for (int x = 0; x < with.width;) {
    if (column[x] == 0) {
      ++x;
      continue;
    }
    const int start = x;
    while (x < with.width && column[x] > 0) ++x;
    if (x - start > best_length) best_start = start, best_length = x - start;
  }
  ASSERT_GT(best_length, 60) << "no arrow";
  EXPECT_LE(x0, best_start);
  EXPECT_GE(x1, best_start + best_length - 1);
  // Thickness across the arc: ink per column times the cosine of its slope.
  auto thickness = [&](int x) {
    const int a = std::max(best_start, x - 2), b = std::min(best_start + best_length - 1, x + 2);
    const double slope = (row_sum[b] / column[b] - row_sum[a] / column[a]) / std::max(1, b - a);
    return column[x] / std::sqrt(1 + slope * slope);
  };
  const int fifth = best_length / 5;
  double tail = 0, head = 0;
  for (int x = best_start; x < best_start + fifth; ++x) tail = std::max(tail, thickness(x));
  for (int x = best_start + best_length - fifth; x < best_start + best_length; ++x)
    head = std::max(head, thickness(x));
  EXPECT_GT(head, 1.8 * tail) << "the head belongs at the right end";
}

}  // namespace

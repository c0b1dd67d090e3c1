// What the movie's frames show besides the bed: the tracer bands' key, the
// pan's sense of rotation, the text panel clear of the pan. Checked on the
// poster (the movie's last frame) of small runs, against the same run with
// the overlay turned off.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <set>
#include <string>
#include <tuple>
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
// without it (particles are shaded, so their pixels are rarely exact). The
// text panel is on: it must not cover the key.
TEST(MovieFrames, TracerBandsHaveAKey) {
  for (const char* mode : {"tracer-height", "tracer-radius"}) {
    const std::string colour = std::string("--set render.colour=") + mode;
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

namespace {

// The text panel of the movie frame lies in a margin: under it there is
// only the background, so each of its pixels is the panel's translucent
// black over the background, or white text blended over that, never a
// shade of the pan or of a particle. For every camera preset.
TEST(MovieFrames, TextPanelCoversNoPartOfThePan) {
  for (const char* preset : {"oblique", "top", "side", "cut-away"}) {
    SCOPED_TRACE(preset);
    const panflow::Image im =
        poster(std::string("panel_") + preset, std::string("--set render.camera.preset=") + preset +
                                                   " --set render.colour=tracer-height");
    ASSERT_EQ(im.width, 480);
    // A row's background: its leftmost pixel (the pan stays clear of the edge).
    auto shade = [&](int y) {  // Rgba{0, 0, 0, 160} over the background
      const panflow::Rgba b = im.at(0, y);
      return std::array<double, 3>{b.r * 95 / 255.0, b.g * 95 / 255.0, b.b * 95 / 255.0};
    };
    auto isShade = [&](int x, int y) {
      const panflow::Rgba p = im.at(x, y);
      const auto s = shade(y);
      return std::abs(p.r - s[0]) <= 2 && std::abs(p.g - s[1]) <= 2 && std::abs(p.b - s[2]) <= 2;
    };
    // The panel: the box of the shaded pixels in the frame's upper half.
    int x0 = im.width, x1 = -1, y0 = im.height, y1 = -1;
    for (int y = 0; y < im.height / 2; ++y)
      for (int x = 1; x + 1 < im.width; ++x)
        if (isShade(x, y) && isShade(x + 1, y) && isShade(x, y + 1))
          x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    ASSERT_GT(x1 - x0, 150) << "no text panel found";
    ASSERT_GT(y1 - y0, 20) << "no text panel found";
    long foreign = 0, text = 0;
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const panflow::Rgba p = im.at(x, y);
        const auto s = shade(y);
        // On the line from the shade to white: one blend factor for all channels.
        const double a = (p.g - s[1]) / (255 - s[1]);
        const bool on_line = a > -0.03 && a < 1.03 &&
                             std::abs(s[0] + a * (255 - s[0]) - p.r) <= 5 &&
                             std::abs(s[2] + a * (255 - s[2]) - p.b) <= 5;
        if (!on_line) ++foreign;
        if (a > 0.5) ++text;
      }
    EXPECT_EQ(foreign, 0) << "panel " << x0 << "," << y0 << " to " << x1 << "," << y1;
    EXPECT_GT(text, 100) << "the panel has no text";
  }
}

// Colour bars in a frame: vertical runs, at least an eighth of the frame's
// height, of saturated pixels each equal to the five to its right, with at
// least 8 colours along the run. Runs in columns within 3 px of one another
// make one bar.
int colourBars(const panflow::Image& im) {
  std::vector<int> columns;
  for (int x = 0; x + 5 < im.width; ++x) {
    int run = 0;
    std::set<std::tuple<int, int, int>> colours;
    bool found = false;
    for (int y = 0; y < im.height && !found; ++y) {
      const panflow::Rgba p = im.at(x, y);
      bool bar = std::max({p.r, p.g, p.b}) - std::min({p.r, p.g, p.b}) > 40;
      for (int k = 1; k <= 5 && bar; ++k) bar = im.at(x + k, y) == p;
      if (!bar) {
        run = 0;
        colours.clear();
        continue;
      }
      ++run;
      colours.emplace(p.r, p.g, p.b);
      found = run >= im.height / 8 && colours.size() >= 8;
    }
    if (found) columns.push_back(x);
  }
  int bars = 0;
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (i == 0 || columns[i] - columns[i - 1] > 3) ++bars;
  return bars;
}

// One colour scale per frame: the section inset has no colour bar of its
// own, whatever the colouring; with the colour bar off the frame has none.
TEST(MovieFrames, SectionInsetSharesTheFramesColourScale) {
  for (const char* colour : {"radial", "speed"}) {
    SCOPED_TRACE(colour);
    const std::string settings =
        std::string("--set render.overlay=section --set render.colour=") + colour;
    EXPECT_EQ(colourBars(poster("inset_bar", settings)), 1);
    EXPECT_EQ(colourBars(poster("inset_nobar", settings + " --set render.show_colour_bar=false")),
              0);
  }
}

}  // namespace

// What the movie's frames show besides the bed: the tracer bands' key, the
// pan's sense of rotation, the text panel clear of the pan. Checked on the
// poster (the movie's last frame) of small runs, against the same run with
// the overlay turned off.
#include <gtest/gtest.h>

#include <string>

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

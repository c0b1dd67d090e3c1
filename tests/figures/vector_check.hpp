// Checks that a figure's SVG and PDF parse (rasterised by rsvg-convert from
// librsvg2-bin and pdftoppm from poppler-utils, both in scripts/setup) and
// look like its PNG at low resolution.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "panflow/figures/canvas.hpp"
#include "panflow/io/png.hpp"

namespace panflow::figures::testing {

// `image` shrunk by an integer factor (box filter), composited on white.
inline Image shrunk(const Image& image, int factor) {
  Image out(image.width / factor, image.height / factor);
  for (int y = 0; y < out.height; ++y)
    for (int x = 0; x < out.width; ++x) {
      double sum[3] = {0, 0, 0};
      for (int j = 0; j < factor; ++j)
        for (int i = 0; i < factor; ++i) {
          const Rgba c = image.at(x * factor + i, y * factor + j);
          const double a = c.a / 255.0;
          sum[0] += c.r * a + 255 * (1 - a), sum[1] += c.g * a + 255 * (1 - a);
          sum[2] += c.b * a + 255 * (1 - a);
        }
      const double n = factor * factor;
      out.set(x, y,
              {std::uint8_t(sum[0] / n + 0.5), std::uint8_t(sum[1] / n + 0.5),
               std::uint8_t(sum[2] / n + 0.5), 255});
    }
  return out;
}

// Mean absolute difference per channel (both composited on white).
inline double meanDifference(const Image& a, const Image& b) {
  double sum = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const Rgba p = a.at(x, y), q = b.at(x, y);
      const double pa = p.a / 255.0, qa = q.a / 255.0;
      sum += std::abs((p.r * pa + 255 * (1 - pa)) - (q.r * qa + 255 * (1 - qa)));
      sum += std::abs((p.g * pa + 255 * (1 - pa)) - (q.g * qa + 255 * (1 - qa)));
      sum += std::abs((p.b * pa + 255 * (1 - pa)) - (q.b * qa + 255 * (1 - qa)));
    }
  return sum / (3.0 * a.width * a.height);
}

// Writes the SVG and the PDF of `canvas`, rasterises each with the Debian
// tools and compares them with the PNG, all shrunk by `factor`.
inline void expectVectorFormatsMatchPng(const Canvas& canvas, const std::string& name,
                                        int factor = 6) {
  namespace fs = std::filesystem;
  const fs::path dir =
      fs::temp_directory_path() / ("panflow_vector_" + std::to_string(::getpid()) + "_" + name);
  fs::create_directories(dir);
  const std::string svg = canvas.encode(FigureFormat::Svg);
  const std::string pdf = canvas.encode(FigureFormat::Pdf);
  ASSERT_EQ(svg.rfind("<?xml", 0), 0u) << name;
  ASSERT_NE(svg.find("<svg"), std::string::npos) << name;
  ASSERT_EQ(pdf.rfind("%PDF-", 0), 0u) << name;
  std::ofstream(dir / "f.svg", std::ios::binary) << svg;
  std::ofstream(dir / "f.pdf", std::ios::binary) << pdf;
  // Rasterised at full size by the tools, then both shrunk alike: the check
  // compares pictures, not how each rasteriser thins hairlines.
  const Image want = shrunk(canvas.image(), factor);
  const std::string w = std::to_string(canvas.width()), h = std::to_string(canvas.height());
  const std::string svg_cmd = "rsvg-convert -w " + w + " -h " + h + " -o '" +
                              (dir / "svg.png").string() + "' '" + (dir / "f.svg").string() + "'";
  const std::string pdf_cmd = "pdftoppm -png -singlefile -scale-to-x " + w + " -scale-to-y " + h +
                              " '" + (dir / "f.pdf").string() + "' '" + (dir / "pdf").string() +
                              "'";
  ASSERT_EQ(std::system(svg_cmd.c_str()), 0)
      << name << ": rsvg-convert failed (Debian package librsvg2-bin, in scripts/setup)";
  ASSERT_EQ(std::system(pdf_cmd.c_str()), 0)
      << name << ": pdftoppm failed (Debian package poppler-utils, in scripts/setup)";
  for (const char* raster : {"svg.png", "pdf.png"}) {
    const Image full = io::readPng((dir / raster).string());
    ASSERT_EQ(full.width, canvas.width()) << name << " " << raster;
    const Image got = shrunk(full, factor);
    ASSERT_EQ(got.width, want.width) << name << " " << raster;
    ASSERT_EQ(got.height, want.height) << name << " " << raster;
    // Same picture: small differences come from antialiasing and font
    // hinting; a missing layer or a shifted one moves the mean towards that
    // of a blank page.
    const double blank = meanDifference(
        shrunk(Image(want.width * factor, want.height * factor, Rgba{255, 255, 255, 255}), factor),
        want);
    const double diff = meanDifference(got, want);
    EXPECT_LT(diff, 0.5 * blank) << name << " " << raster << " (blank page: " << blank << ")";
  }
  if (!::testing::Test::HasFailure())
    fs::remove_all(dir);
  else
    io::writePng((dir / "png.png").string(), want);
}

}  // namespace panflow::figures::testing

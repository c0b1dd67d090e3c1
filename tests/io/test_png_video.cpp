// PNG (writePng / readPng) and H.264 MP4 (VideoEncoder / VideoDecoder).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "panflow/core/error.hpp"
#include "panflow/core/image.hpp"
#include "panflow/io/atomic_file.hpp"
#include "panflow/io/png.hpp"
#include "panflow/io/video.hpp"
#include "scratch_dir.hpp"

namespace fs = std::filesystem;
using namespace panflow;
using namespace panflow::io;

namespace {

class PngVideoTest : public panflow::io::testing::ScratchDirTest {
 protected:
  // Everything in the test directory (to check that nothing is left behind).
  std::vector<std::string> listing() const {
    std::vector<std::string> names;
    for (const auto& e : fs::directory_iterator(dir_))
      names.push_back(e.path().filename().string());
    return names;
  }
};

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void spit(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary);
  out << bytes;
}

Image randomImage(int w, int h, bool random_alpha, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> byte(0, 255);
  Image im(w, h);
  for (std::size_t i = 0; i < im.pixels.size(); i += 4) {
    im.pixels[i] = std::uint8_t(byte(rng));
    im.pixels[i + 1] = std::uint8_t(byte(rng));
    im.pixels[i + 2] = std::uint8_t(byte(rng));
    im.pixels[i + 3] = random_alpha ? std::uint8_t(byte(rng)) : 255;
  }
  return im;
}

// ---- a tiny PNG writer independent of libpng (stored deflate blocks) ----------

std::uint32_t crc32(const std::string& data) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (unsigned char ch : data) {
    c ^= ch;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return c ^ 0xFFFFFFFFu;
}

void be32(std::string& s, std::uint32_t v) {
  for (int sh = 24; sh >= 0; sh -= 8) s.push_back(char((v >> sh) & 0xFF));
}

std::string chunk(const std::string& type, const std::string& data) {
  std::string out;
  be32(out, std::uint32_t(data.size()));
  std::string body = type + data;
  out += body;
  be32(out, crc32(body));
  return out;
}

// `raw` = the filtered scanlines (each starting with its filter byte).
std::string handMadePng(int w, int h, int depth, int colour, const std::string& raw,
                        const std::string& extra_chunks = "") {
  std::string ihdr;
  be32(ihdr, std::uint32_t(w));
  be32(ihdr, std::uint32_t(h));
  ihdr += char(depth);
  ihdr += char(colour);
  ihdr += '\0';  // compression
  ihdr += '\0';  // filter
  ihdr += '\0';  // no interlace
  std::string z = "\x78\x01";
  z += char(1);  // final stored block (raw must be < 64 KiB)
  const std::uint16_t len = std::uint16_t(raw.size());
  z += char(len & 0xFF), z += char(len >> 8), z += char(~len & 0xFF), z += char((~len >> 8) & 0xFF);
  z += raw;
  std::uint32_t a = 1, b = 0;
  for (unsigned char ch : raw) a = (a + ch) % 65521, b = (b + a) % 65521;
  be32(z, (b << 16) | a);
  return std::string("\x89PNG\r\n\x1a\n", 8) + chunk("IHDR", ihdr) + extra_chunks +
         chunk("IDAT", z) + chunk("IEND", "");
}

// PNG colour type byte (IHDR offset 25).
int pngColourType(const std::string& bytes) {
  return bytes.size() > 25 ? static_cast<unsigned char>(bytes[25]) : -1;
}

// ---- video test pattern ------------------------------------------------------

constexpr int kSquare = 32;
int squareX(int i) {
  return 10 + 5 * i;
}
int squareY(int i) {
  return 40 + 3 * i;
}

// Smooth gradient (blue low, drifting slowly) with a blue square moving right
// and down.
Image patternFrame(int w, int h, int i) {
  Image im(w, h);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      im.set(x, y,
             {std::uint8_t(40 + 160 * x / (w - 1)), std::uint8_t(30 + 170 * y / (h - 1)),
              std::uint8_t(50 + 40 * (x + y + 2 * i) / (w + h + 90)), 255});
  for (int y = squareY(i); y < squareY(i) + kSquare; ++y)
    for (int x = squareX(i); x < squareX(i) + kSquare; ++x)
      if (im.contains(x, y)) im.set(x, y, {20, 20, 235, 255});
  return im;
}

std::array<double, 3> meanAbsError(const Image& a, const Image& b) {
  std::array<double, 3> e{0, 0, 0};
  for (std::size_t i = 0; i < a.pixels.size(); i += 4)
    for (int c = 0; c < 3; ++c) e[c] += std::abs(int(a.pixels[i + c]) - int(b.pixels[i + c]));
  const double n = double(a.width) * a.height;
  for (double& v : e) v /= n;
  return e;
}

// Centroid of the "square" pixels (strong blue, weak red): a position check
// independent of the exact codec error.
std::array<double, 2> squareCentroid(const Image& im) {
  double sx = 0, sy = 0, n = 0;
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x) {
      Rgba p = im.at(x, y);
      if (p.b > 150 && p.r < 100) sx += x, sy += y, n += 1;
    }
  if (n == 0) return {-1, -1};
  return {sx / n, sy / n};
}

}  // namespace

// ---- PNG ---------------------------------------------------------------------

TEST_F(PngVideoTest, PngRoundTripRgbExactAndStoredAsRgb) {
  const Image im = randomImage(123, 77, false, 1);
  for (int level : {0, 1, 6, 9}) {
    const std::string path = file("rgb" + std::to_string(level) + ".png");
    writePng(path, im, level);
    EXPECT_EQ(pngColourType(slurp(path)), 2) << "opaque image should be stored as RGB";
    const Image back = readPng(path);
    ASSERT_EQ(back.width, im.width);
    ASSERT_EQ(back.height, im.height);
    EXPECT_TRUE(back.pixels == im.pixels) << "level " << level;
  }
  EXPECT_FALSE(fs::exists(tempOf(file("rgb1.png"))));
}

// The chunks of a PNG file, type -> data, in file order (the CRC checked).
static std::vector<std::pair<std::string, std::string>> pngChunks(const std::string& bytes) {
  std::vector<std::pair<std::string, std::string>> chunks;
  auto u32 = [&](std::size_t at) {
    std::uint32_t v = 0;
    for (int i = 0; i < 4; ++i) v = v << 8 | static_cast<unsigned char>(bytes[at + i]);
    return v;
  };
  for (std::size_t at = 8; at + 12 <= bytes.size();) {
    const std::uint32_t length = u32(at);
    if (at + 12 + length > bytes.size()) break;
    const std::string type = bytes.substr(at + 4, 4), data = bytes.substr(at + 8, length);
    EXPECT_EQ(crc32(type + data), u32(at + 8 + length)) << type;
    chunks.emplace_back(type, data);
    at += 12 + length;
  }
  return chunks;
}

TEST_F(PngVideoTest, PngCarriesPhysAt72DpiBeforeTheImageData) {
  for (bool alpha : {false, true}) {
    const std::string path = file(alpha ? "rgba.png" : "rgb.png");
    writePng(path, randomImage(9, 4, alpha, 3));
    const auto chunks = pngChunks(slurp(path));
    std::string phys;
    bool before_idat = false;
    for (const auto& [type, data] : chunks) {
      if (type == "IDAT") break;
      if (type == "pHYs") phys = data, before_idat = true;
    }
    ASSERT_TRUE(before_idat) << "no pHYs chunk before IDAT";
    // 2835 px/m in x and y (0x00000b13), unit 1 = metre.
    EXPECT_EQ(phys, std::string("\0\0\x0b\x13\0\0\x0b\x13\x01", 9));
  }
}

TEST_F(PngVideoTest, PngRoundTripRgbaExactWithTranslucentAlpha) {
  Image im = randomImage(64, 50, true, 2);
  im.pixels[3] = 0;    // fully transparent pixel
  im.pixels[7] = 255;  // and an opaque one
  const std::string path = file("rgba.png");
  writePng(path, im);
  EXPECT_EQ(pngColourType(slurp(path)), 6);
  const Image back = readPng(path);
  ASSERT_EQ(back.width, 64);
  ASSERT_EQ(back.height, 50);
  EXPECT_TRUE(back.pixels == im.pixels);
  EXPECT_EQ(back.at(0, 0), im.at(0, 0));
}

// A movie's poster is its last frame in the Bgra layout: the PNG holds the
// same colours as the frame in RGBA would give, opaque (RGB) or not (RGBA).
TEST_F(PngVideoTest, PngOfABgraImageHoldsItsColours) {
  for (bool translucent : {false, true}) {
    const Image rgba = randomImage(61, 23, translucent, 3);
    const Image bgra = withLayout(rgba, PixelLayout::Bgra);
    ASSERT_NE(bgra.pixels, rgba.pixels);
    const std::string path = file(translucent ? "bgra_alpha.png" : "bgra.png");
    writePng(path, bgra);
    EXPECT_EQ(pngColourType(slurp(path)), translucent ? 6 : 2);
    const Image back = readPng(path);
    EXPECT_EQ(back.layout, PixelLayout::Rgba);
    EXPECT_TRUE(back.pixels == rgba.pixels) << (translucent ? "RGBA" : "RGB");
  }
}

TEST_F(PngVideoTest, PngRowZeroIsTheTopRow) {
  Image im(4, 3, {0, 0, 0, 255});
  im.set(1, 0, {255, 0, 0, 255});  // top row
  im.set(2, 2, {0, 255, 0, 255});  // bottom row
  const std::string path = file("orient.png");
  writePng(path, im);
  const Image back = readPng(path);
  EXPECT_EQ(back.at(1, 0), (Rgba{255, 0, 0, 255}));
  EXPECT_EQ(back.at(2, 2), (Rgba{0, 255, 0, 255}));
}

TEST_F(PngVideoTest, PngWriteToUnwritablePathThrowsAndLeavesNothing) {
  const std::string path = file("no_such_dir/out.png");
  const int before = registeredTempFileCount();
  try {
    writePng(path, randomImage(8, 8, false, 3));
    FAIL() << "expected panflow::Error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(tempOf(path)));
  EXPECT_TRUE(listing().empty());
  EXPECT_EQ(registeredTempFileCount(), before);
}

TEST_F(PngVideoTest, PngWriteFailsOnAPathThatIsADirectoryAndKeepsNothing) {
  // The temp file can be created, the final rename cannot (path is a directory).
  const std::string path = file("adir");
  fs::create_directories(path);
  EXPECT_THROW(writePng(path, randomImage(8, 8, false, 4)), Error);
  EXPECT_FALSE(fs::exists(tempOf(path)));
  EXPECT_TRUE(fs::is_directory(path));
}

TEST_F(PngVideoTest, PngWriteRejectsBadImagesAndLevels) {
  const std::string path = file("bad.png");
  EXPECT_THROW(writePng(path, Image()), Error);
  Image broken(4, 4);
  broken.pixels.resize(10);
  EXPECT_THROW(writePng(path, broken), Error);
  EXPECT_THROW(writePng(path, Image(4, 4), 10), Error);
  EXPECT_THROW(writePng(path, Image(4, 4), -1), Error);
  EXPECT_TRUE(listing().empty());
}

TEST_F(PngVideoTest, PngReadConvertsOtherFormatsToRgba) {
  // 8-bit grey, 2x2.
  {
    const std::string path = file("grey.png");
    spit(path,
         handMadePng(2, 2, 8, 0, std::string("\0\x10\x80", 3) + std::string("\0\xff\x00", 3)));
    const Image im = readPng(path);
    ASSERT_EQ(im.width, 2);
    ASSERT_EQ(im.height, 2);
    EXPECT_EQ(im.at(0, 0), (Rgba{0x10, 0x10, 0x10, 255}));
    EXPECT_EQ(im.at(1, 0), (Rgba{0x80, 0x80, 0x80, 255}));
    EXPECT_EQ(im.at(0, 1), (Rgba{255, 255, 255, 255}));
    EXPECT_EQ(im.at(1, 1), (Rgba{0, 0, 0, 255}));
  }
  // 2-bit palette with tRNS (entry 1 half transparent), 3x1.
  {
    const std::string path = file("palette.png");
    const std::string plte("\xff\x00\x00\x00\xff\x00\x00\x00\xff", 9);
    const std::string trns("\xff\x80", 2);
    // indices 0,1,2 in 2-bit: 00 01 10 xx -> 0b00011000
    spit(path, handMadePng(3, 1, 2, 3, std::string("\0\x18", 2),
                           chunk("PLTE", plte) + chunk("tRNS", trns)));
    const Image im = readPng(path);
    ASSERT_EQ(im.width, 3);
    EXPECT_EQ(im.at(0, 0), (Rgba{255, 0, 0, 255}));
    EXPECT_EQ(im.at(1, 0), (Rgba{0, 255, 0, 0x80}));
    EXPECT_EQ(im.at(2, 0), (Rgba{0, 0, 255, 255}));  // beyond tRNS: opaque
  }
  // 16-bit RGBA, 1x1: samples v*257 scale back to v exactly.
  {
    const std::string path = file("rgba16.png");
    spit(path, handMadePng(1, 1, 16, 6, std::string("\0\x12\x12\x34\x34\x56\x56\x78\x78", 9)));
    const Image im = readPng(path);
    EXPECT_EQ(im.at(0, 0), (Rgba{0x12, 0x34, 0x56, 0x78}));
  }
  // Grey + alpha 8-bit, 1x1.
  {
    const std::string path = file("greyalpha.png");
    spit(path, handMadePng(1, 1, 8, 4, std::string("\0\x40\x20", 3)));
    EXPECT_EQ(readPng(path).at(0, 0), (Rgba{0x40, 0x40, 0x40, 0x20}));
  }
}

TEST_F(PngVideoTest, PngReadErrorsAreInputErrorsNamingTheFile) {
  const std::string missing = file("missing.png");
  try {
    readPng(missing);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  const std::string text = file("text.png");
  spit(text, "this is not a png file at all");
  try {
    readPng(text);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(text), std::string::npos) << e.what();
  }
  // A real PNG cut in half.
  const std::string good = file("good.png");
  writePng(good, randomImage(40, 40, false, 5));
  const std::string bytes = slurp(good);
  const std::string cut = file("cut.png");
  spit(cut, bytes.substr(0, bytes.size() / 2));
  try {
    readPng(cut);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(cut), std::string::npos) << e.what();
  }
  // A corrupted CRC.
  std::string bad = bytes;
  bad[30] ^= 0x5A;
  const std::string crc = file("crc.png");
  spit(crc, bad);
  EXPECT_THROW(readPng(crc), InputError);
}

// ---- video -------------------------------------------------------------------

TEST_F(PngVideoTest, VideoRoundTrip) {
  const std::string path = file("clip.mp4");
  constexpr int W = 320, H = 240, N = 45;
  std::vector<Image> frames;
  {
    VideoEncoder enc(path, W, H, 30.0, 18);
    EXPECT_EQ(enc.frameRate().num, 30);
    EXPECT_EQ(enc.frameRate().den, 1);
    for (int i = 0; i < N; ++i) {
      frames.push_back(patternFrame(W, H, i));
      enc.add(frames.back());
      if (i == 0) {
        EXPECT_FALSE(fs::exists(path));
        EXPECT_TRUE(fs::exists(tempOf(path)));
      }
    }
    enc.finish();
    EXPECT_TRUE(enc.finished());
    EXPECT_EQ(enc.frameCount(), N);
  }
  ASSERT_TRUE(fs::exists(path));
  EXPECT_FALSE(fs::exists(tempOf(path)));

  // faststart: the index (moov) precedes the media data (mdat).
  const std::string bytes = slurp(path);
  const auto moov = bytes.find("moov"), mdat = bytes.find("mdat");
  ASSERT_NE(moov, std::string::npos);
  ASSERT_NE(mdat, std::string::npos);
  EXPECT_LT(moov, mdat);

  {
    VideoDecoder dec(path);
    EXPECT_EQ(dec.width(), W);
    EXPECT_EQ(dec.height(), H);
    EXPECT_EQ(dec.codec(), "h264");
    EXPECT_EQ(dec.pixelFormat(), "yuv420p");
    EXPECT_NEAR(dec.fps(), 30.0, 1e-6);
    EXPECT_NEAR(dec.duration(), 1.5, 0.5 / 30);  // brief: ±1 frame; measured exact
    const VideoColour c = dec.colour();
    EXPECT_EQ(c.space, "bt709");
    EXPECT_EQ(c.primaries, "bt709");
    EXPECT_EQ(c.transfer, "bt709");
    EXPECT_EQ(c.range, "tv");
    EXPECT_EQ(dec.countFrames(), N);
  }

  VideoDecoder dec(path);
  Image got;
  int i = 0;
  double worst = 0;
  while (dec.read(got)) {
    ASSERT_LT(i, N);
    ASSERT_EQ(got.width, W);
    ASSERT_EQ(got.height, H);
    const auto mae = meanAbsError(got, frames[i]);
    for (double v : mae) worst = std::max(worst, v);
    if (i == 0 || i == N - 1 || i == N / 2) {
      for (int ch = 0; ch < 3; ++ch) EXPECT_LT(mae[ch], 4.0) << "frame " << i << " channel " << ch;
      const auto centre = squareCentroid(got);
      EXPECT_NEAR(centre[0], squareX(i) + (kSquare - 1) / 2.0, 1.0) << "frame " << i;
      EXPECT_NEAR(centre[1], squareY(i) + (kSquare - 1) / 2.0, 1.0) << "frame " << i;
    }
    ++i;
  }
  EXPECT_EQ(i, N);
  EXPECT_EQ(dec.framesRead(), N);
  EXPECT_LT(worst, 4.0);
  std::printf("[ info ] video round trip: worst per-channel mean abs error %.2f, file %zu bytes\n",
              worst, bytes.size());
}

// The movie hands the encoder Bgra frames: the stream decodes to exactly the
// frames that the same pictures in RGBA give.
TEST_F(PngVideoTest, VideoOfBgraFramesDecodesToTheFramesOfRgba) {
  constexpr int W = 160, H = 96, N = 6;
  const std::string from_rgba = file("rgba.mp4"), from_bgra = file("bgra.mp4");
  {
    VideoEncoder a(from_rgba, W, H, 30.0, 18), b(from_bgra, W, H, 30.0, 18);
    for (int i = 0; i < N; ++i) {
      const Image frame = patternFrame(W, H, i);
      a.add(frame);
      b.add(withLayout(frame, PixelLayout::Bgra));
    }
    a.finish();
    b.finish();
  }
  VideoDecoder da(from_rgba), db(from_bgra);
  // fb starts as a Bgra image of the frames' size: read() reuses its
  // buffer, and the decoded bytes are RGBA.
  Image fa, fb(W, H, {}, PixelLayout::Bgra);
  int frames = 0;
  while (da.read(fa)) {
    ASSERT_TRUE(db.read(fb));
    ASSERT_EQ(fb.layout, PixelLayout::Rgba) << "frame " << frames;
    ASSERT_TRUE(fa.pixels == fb.pixels) << "frame " << frames;
    ++frames;
  }
  EXPECT_FALSE(db.read(fb));
  EXPECT_EQ(frames, N);
}

TEST_F(PngVideoTest, VideoUsesTheBt709Matrix) {
  // Solid primaries: limited-range luma differs clearly between BT.709
  // (red 63, green 173, blue 32) and BT.601 (81, 145, 41).
  const std::string path = file("bars.mp4");
  const std::array<Rgba, 3> colours = {Rgba{255, 0, 0, 255}, Rgba{0, 255, 0, 255},
                                       Rgba{0, 0, 255, 255}};
  const std::array<double, 3> y709 = {16 + 219 * 0.2126, 16 + 219 * 0.7152, 16 + 219 * 0.0722};
  {
    VideoEncoder enc(path, 64, 64, 25.0, 10, "ultrafast");
    for (const Rgba& c : colours) enc.add(Image(64, 64, c));
    enc.finish();
  }
  {
    VideoDecoder dec(path);
    std::vector<std::uint8_t> y;
    for (std::size_t k = 0; k < colours.size(); ++k) {
      ASSERT_TRUE(dec.readLuma(y));
      ASSERT_EQ(y.size(), 64u * 64u);
      double mean = 0;
      for (auto v : y) mean += v;
      mean /= double(y.size());
      EXPECT_NEAR(mean, y709[k], 2.0) << "colour " << k;
    }
    EXPECT_FALSE(dec.readLuma(y));
  }
  VideoDecoder dec(path);
  Image im;
  for (const Rgba& c : colours) {
    ASSERT_TRUE(dec.read(im));
    const Rgba p = im.at(32, 32);
    EXPECT_NEAR(p.r, c.r, 6);
    EXPECT_NEAR(p.g, c.g, 6);
    EXPECT_NEAR(p.b, c.b, 6);
    EXPECT_EQ(p.a, 255);
  }
}

TEST_F(PngVideoTest, VideoFractionalFrameRate) {
  const std::string path = file("ntsc.mp4");
  const FrameRate r = frameRateForFps(29.97);
  EXPECT_EQ(r.num, 30000);
  EXPECT_EQ(r.den, 1001);
  EXPECT_EQ(frameRateForFps(12.5).num, 25);
  EXPECT_EQ(frameRateForFps(12.5).den, 2);
  EXPECT_EQ(frameRateForFps(24).num, 24);
  EXPECT_EQ(frameRateForFps(24).den, 1);
  constexpr int N = 30;
  {
    VideoEncoder enc(path, 64, 48, 29.97, 23, "ultrafast");
    for (int i = 0; i < N; ++i) enc.add(patternFrame(64, 48, i % 3));
    enc.finish();
  }
  VideoDecoder dec(path);
  EXPECT_NEAR(dec.fps(), 30000.0 / 1001.0, 1e-3);
  EXPECT_NEAR(dec.duration(), N * 1001.0 / 30000.0, 1e-3);
  EXPECT_EQ(dec.countFrames(), N);
}

TEST_F(PngVideoTest, VideoEncoderDestroyedWithoutFinishLeavesNoFile) {
  const std::string path = file("abandoned.mp4");
  const int before = registeredTempFileCount();
  {
    VideoEncoder enc(path, 64, 48, 30.0, 23, "ultrafast");
    EXPECT_EQ(registeredTempFileCount(), before + 1) << "temp file must be in the Ctrl-C registry";
    for (int i = 0; i < 10; ++i) enc.add(patternFrame(64, 48, i));
    EXPECT_TRUE(fs::exists(tempOf(path)));
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(tempOf(path)));
  EXPECT_TRUE(listing().empty());
  EXPECT_EQ(registeredTempFileCount(), before);

  // An exception between frames (the usual way this happens) behaves the same.
  try {
    VideoEncoder enc(path, 64, 48, 30.0, 23, "ultrafast");
    enc.add(patternFrame(64, 48, 0));
    enc.add(Image(32, 32));  // wrong size: throws
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_TRUE(listing().empty());
}

TEST_F(PngVideoTest, VideoRemoveAllTempFilesCoversTheEncoder) {
  const std::string path = file("interrupted.mp4");
  VideoEncoder enc(path, 64, 48, 30.0, 23, "ultrafast");
  enc.add(patternFrame(64, 48, 0));
  ASSERT_TRUE(fs::exists(tempOf(path)));
  removeAllTempFiles();  // what the SIGINT handler does
  EXPECT_FALSE(fs::exists(tempOf(path)));
}

TEST_F(PngVideoTest, VideoOddDimensionsAreRejected) {
  const std::string path = file("odd.mp4");
  for (auto [w, h] :
       {std::pair{321, 240}, std::pair{320, 241}, std::pair{0, 240}, std::pair{-2, 2}}) {
    try {
      VideoEncoder enc(path, w, h, 30.0, 20);
      FAIL() << w << "x" << h;
    } catch (const Error& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(path), std::string::npos) << msg;
      if (w > 0 && h > 0) {
        EXPECT_NE(msg.find("even"), std::string::npos) << msg;
      }
    }
  }
  EXPECT_THROW(checkVideoSize(321, 240), Error);
  EXPECT_NO_THROW(checkVideoSize(322, 240));
  EXPECT_TRUE(listing().empty());
}

TEST_F(PngVideoTest, VideoRejectsBadSettingsAndMisuse) {
  const std::string path = file("bad.mp4");
  EXPECT_THROW(VideoEncoder(path, 64, 48, 0.0, 20), Error);
  EXPECT_THROW(VideoEncoder(path, 64, 48, std::nan(""), 20), Error);
  EXPECT_THROW(VideoEncoder(path, 64, 48, 30.0, 52), Error);
  EXPECT_THROW(VideoEncoder(path, 64, 48, 30.0, 20, "warpspeed"), Error);
  EXPECT_THROW(VideoEncoder(file("no_dir/x.mp4"), 64, 48, 30.0, 20), Error);
  EXPECT_TRUE(listing().empty());
  {
    VideoEncoder enc(path, 64, 48, 30.0, 20, "ultrafast");
    EXPECT_THROW(enc.finish(), Error);  // no frames
  }
  EXPECT_TRUE(listing().empty());
  {
    VideoEncoder enc(path, 64, 48, 30.0, 20, "ultrafast");
    enc.add(Image(64, 48));
    enc.finish();
    EXPECT_THROW(enc.add(Image(64, 48)), Error);
    EXPECT_THROW(enc.finish(), Error);
  }
  EXPECT_TRUE(fs::exists(path));
  VideoDecoder dec(path);
  EXPECT_EQ(dec.countFrames(), 1);
}

TEST_F(PngVideoTest, VideoDecoderErrorsAreInputErrors) {
  const std::string missing = file("missing.mp4");
  try {
    VideoDecoder dec(missing);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(missing), std::string::npos) << e.what();
  }
  const std::string junk = file("junk.mp4");
  spit(junk, std::string(1000, 'x'));
  EXPECT_THROW(VideoDecoder dec(junk), InputError);
}

// Measurements for the report (no assertions on time). Set PANFLOW_AV_BENCH=1.
// Prints wall time and process CPU time (all threads): on a loaded machine
// the CPU time is the meaningful number.
TEST_F(PngVideoTest, Timing) {
  if (!std::getenv("PANFLOW_AV_BENCH")) GTEST_SKIP() << "set PANFLOW_AV_BENCH=1 to measure";
  using clock = std::chrono::steady_clock;
  auto cpuMs = [] {
    timespec t{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
    return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
  };
  constexpr int W = 1280, H = 720;
  // Render-like frames: dark gradient with ~1500 shaded discs, drifting.
  auto scene = [](int f) {
    Image im(W, H);
    for (int y = 0; y < H; ++y)
      for (int x = 0; x < W; ++x)
        im.set(x, y,
               {std::uint8_t(30 + y * 40 / H), std::uint8_t(35 + y * 40 / H),
                std::uint8_t(50 + y * 60 / H), 255});
    std::mt19937 rng(1);
    for (int k = 0; k < 1500; ++k) {
      const double cx = rng() % W + f * 1.5, cy = rng() % H, r = 8 + rng() % 10;
      const double base[3] = {double(rng() % 200 + 55), double(rng() % 200 + 55),
                              double(rng() % 200 + 55)};
      for (int y = int(cy - r); y <= int(cy + r); ++y)
        for (int x = int(cx - r); x <= int(cx + r); ++x) {
          const double dx = (x - cx) / r, dy = (y - cy) / r, d2 = dx * dx + dy * dy;
          if (!im.contains(x, y) || d2 > 1) continue;
          const double sh = 0.35 + 0.65 * std::sqrt(1 - d2) * (0.7 + 0.3 * (-dx - dy) / 1.4);
          im.set(x, y,
                 {std::uint8_t(std::min(255.0, base[0] * sh)),
                  std::uint8_t(std::min(255.0, base[1] * sh)),
                  std::uint8_t(std::min(255.0, base[2] * sh)), 255});
        }
    }
    return im;
  };
  std::vector<Image> frames;
  for (int i = 0; i < 30; ++i) frames.push_back(scene(i));
  {
    const std::string path = file("bench.mp4");
    constexpr int N = 150;
    const double c0 = cpuMs();
    const auto t0 = clock::now();
    VideoEncoder enc(path, W, H, 30.0, 20, "veryfast");
    for (int i = 0; i < N; ++i) enc.add(frames[i % frames.size()]);
    enc.finish();
    const double ms = std::chrono::duration<double, std::milli>(clock::now() - t0).count();
    std::printf(
        "[ info ] H.264 1280x720 veryfast crf 20: %.2f ms/frame wall, %.2f ms/frame CPU "
        "(RGBA->YUV + encode + mux, %d frames), %ju bytes\n",
        ms / N, (cpuMs() - c0) / N, N, std::uintmax_t(fs::file_size(path)));
  }
  for (int level : {1, 6}) {
    std::vector<double> wall, cpu;
    for (int k = 0; k < 9; ++k) {
      const double c0 = cpuMs();
      const auto t0 = clock::now();
      writePng(file("bench.png"), frames[3], level);
      wall.push_back(std::chrono::duration<double, std::milli>(clock::now() - t0).count());
      cpu.push_back(cpuMs() - c0);
    }
    std::sort(wall.begin(), wall.end());
    std::sort(cpu.begin(), cpu.end());
    std::printf("[ info ] PNG 1280x720 RGB level %d: median %.1f ms wall, %.1f ms CPU, %ju bytes\n",
                level, wall[wall.size() / 2], cpu[cpu.size() / 2],
                std::uintmax_t(fs::file_size(file("bench.png"))));
  }
}

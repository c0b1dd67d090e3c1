// Snapshot (.pfs) files: bit-exact round trip, random access, and clear
// errors for every way a file can be broken.
#include <gtest/gtest.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include "panflow/core/error.hpp"
#include "panflow/io/snapshot.hpp"

namespace fs = std::filesystem;
using namespace panflow;
using panflow::io::SnapshotHeader;
using panflow::io::SnapshotReader;
using panflow::io::SnapshotWriter;

namespace {

class SnapshotTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("panflow_snap_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

SnapshotHeader makeHeader(std::uint64_t n) {
  SnapshotHeader h;
  h.particle_count = n;
  h.sigma = 0.0115;
  h.mass = 0.9e-3;
  h.frequency = 25.5;
  h.phase_shift = 144.0 * kPi / 180.0;
  h.tilt = 1.5 * kPi / 180.0;
  h.orbit_radius = 0.5 * 0.0115;
  h.pan_radius = 12.5 * 0.0115;
  h.scene_text = "[pan]\nfrequency = 25.5\n# äöü ✓ UTF-8\n";
  return h;
}

sim::Frame randomFrame(std::size_t n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  sim::Frame f;
  f.time = u(rng) * 10;
  f.drive_time = u(rng);
  f.pan_phase = std::abs(u(rng)) * 2 * kPi;
  for (auto& c : f.counts.by_kind) c = rng() % 100000;
  for (auto* arr : {&f.position, &f.velocity, &f.spin}) {
    arr->resize(n);
    for (auto& v : *arr) v = Vec3(u(rng), u(rng) * 1e-7, u(rng) * 1e30);
  }
  // Values whose bits are easy to lose in a careless conversion.
  f.position[0] = Vec3(-0.0, std::numeric_limits<double>::denorm_min(), std::nextafter(1.0, 2.0));
  f.velocity[0] = Vec3(std::numeric_limits<double>::max(), -std::numeric_limits<double>::infinity(),
                       std::bit_cast<double>(0x7ff8000000001234ULL));  // NaN with payload
  return f;
}

void expectBitsEqual(const std::vector<Vec3>& a, const std::vector<Vec3>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i)
    for (int k = 0; k < 3; ++k)
      ASSERT_EQ(std::bit_cast<std::uint64_t>(a[i][k]), std::bit_cast<std::uint64_t>(b[i][k]))
          << what << " particle " << i << " component " << k;
}

void expectFrameEqual(const sim::Frame& a, const sim::Frame& b) {
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.time), std::bit_cast<std::uint64_t>(b.time));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.drive_time), std::bit_cast<std::uint64_t>(b.drive_time));
  EXPECT_EQ(std::bit_cast<std::uint64_t>(a.pan_phase), std::bit_cast<std::uint64_t>(b.pan_phase));
  expectBitsEqual(a.position, b.position, "position");
  expectBitsEqual(a.velocity, b.velocity, "velocity");
  expectBitsEqual(a.spin, b.spin, "spin");
}

// Writes `frames` random frames of n particles and returns them.
std::vector<sim::Frame> writeFile(const std::string& path, std::size_t n, int frames,
                                  std::uint64_t seed = 7) {
  std::mt19937_64 rng(seed);
  std::vector<sim::Frame> out;
  SnapshotWriter w(path, makeHeader(n));
  for (int i = 0; i < frames; ++i) {
    out.push_back(randomFrame(n, rng));
    w.write(out.back());
  }
  EXPECT_EQ(w.frameCount(), static_cast<std::size_t>(frames));
  w.commit();
  return out;
}

void patchBytes(const std::string& path, std::streamoff offset, const void* data, std::size_t n) {
  std::fstream f(path, std::ios::in | std::ios::out | std::ios::binary);
  f.seekp(offset);
  f.write(static_cast<const char*>(data), static_cast<std::streamsize>(n));
  ASSERT_TRUE(f.good());
}

// Runs the reader and returns the InputError message ("" if it did not throw).
std::string openError(const std::string& path) {
  try {
    SnapshotReader r(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_F(SnapshotTest, RoundTripIsBitIdenticalWithRandomAccess) {
  const std::size_t n = 37;
  auto frames = writeFile(file("a.pfs"), n, 4);
  SnapshotHeader h = makeHeader(n);

  // Size is exactly header + k frames (no hidden padding or trailer).
  EXPECT_EQ(fs::file_size(file("a.pfs")),
            io::snapshotHeaderBytes(h.scene_text.size()) + 4 * io::snapshotFrameBytes(n));

  SnapshotReader r(file("a.pfs"));
  EXPECT_EQ(r.header().version, 1u);
  EXPECT_EQ(r.header().particle_count, n);
  EXPECT_EQ(r.header().sigma, h.sigma);
  EXPECT_EQ(r.header().mass, h.mass);
  EXPECT_EQ(r.header().frequency, h.frequency);
  EXPECT_EQ(r.header().phase_shift, h.phase_shift);
  EXPECT_EQ(r.header().tilt, h.tilt);
  EXPECT_EQ(r.header().orbit_radius, h.orbit_radius);
  EXPECT_EQ(r.header().pan_radius, h.pan_radius);
  EXPECT_EQ(r.header().flags, 0u);
  EXPECT_EQ(r.header().scene_text, h.scene_text);
  ASSERT_EQ(r.frameCount(), 4u);

  for (std::size_t i : {2u, 0u, 3u, 1u, 2u}) {  // out of order, and one repeated
    SCOPED_TRACE("frame " + std::to_string(i));
    expectFrameEqual(r.read(i), frames[i]);
    EXPECT_EQ(r.totalEvents(i), frames[i].counts.total());
  }
}

TEST_F(SnapshotTest, HeaderIsLittleEndianAsDocumented) {
  writeFile(file("a.pfs"), 3, 1);
  std::ifstream in(file("a.pfs"), std::ios::binary);
  unsigned char b[24];
  in.read(reinterpret_cast<char*>(b), sizeof b);
  EXPECT_EQ(std::memcmp(b, "PANFLOW1", 8), 0);
  EXPECT_EQ(b[8], 1);  // version 1, low byte first
  EXPECT_EQ(b[9] | b[10] | b[11], 0);
  EXPECT_EQ(b[16], 3);  // particle count 3
  // First frame marker right after the header.
  std::size_t hb = io::snapshotHeaderBytes(makeHeader(3).scene_text.size());
  in.seekg(static_cast<std::streamoff>(hb));
  char m[4];
  in.read(m, 4);
  EXPECT_EQ(std::string(m, 4), "FRAM");
}

TEST_F(SnapshotTest, EmptyFileOfFramesIsValid) {
  writeFile(file("a.pfs"), 5, 0);
  SnapshotReader r(file("a.pfs"));
  EXPECT_EQ(r.frameCount(), 0u);
  EXPECT_THROW(r.read(0), InputError);
}

TEST_F(SnapshotTest, TruncatedTrailingFrameIsDetected) {
  writeFile(file("a.pfs"), 10, 3);
  auto size = fs::file_size(file("a.pfs"));
  for (std::uintmax_t chop : {1u, 5u, 100u}) {
    fs::resize_file(file("a.pfs"), size - chop);
    std::string msg = openError(file("a.pfs"));
    EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
    EXPECT_NE(msg.find(file("a.pfs")), std::string::npos) << msg;
    EXPECT_NE(msg.find("2 complete frames"), std::string::npos) << msg;
  }
}

TEST_F(SnapshotTest, TruncatedHeaderIsDetected) {
  writeFile(file("a.pfs"), 10, 1);
  for (std::uintmax_t keep : {95u, 40u, 12u, 4u}) {  // shrinking only (resize_file pads with zeros)
    fs::resize_file(file("a.pfs"), keep);
    std::string msg = openError(file("a.pfs"));
    EXPECT_NE(msg.find("truncated header"), std::string::npos) << keep << ": " << msg;
  }
}

TEST_F(SnapshotTest, BadMagicIsDetected) {
  writeFile(file("a.pfs"), 4, 2);
  patchBytes(file("a.pfs"), 0, "X", 1);
  std::string msg = openError(file("a.pfs"));
  EXPECT_NE(msg.find("not a panflow snapshot file"), std::string::npos) << msg;

  std::ofstream(file("b.pfs")) << "time,energy\n0,1\n";
  msg = openError(file("b.pfs"));
  EXPECT_NE(msg.find("not a panflow snapshot file"), std::string::npos) << msg;

  std::ofstream(file("empty.pfs")).close();
  msg = openError(file("empty.pfs"));
  EXPECT_NE(msg.find("not a panflow snapshot file"), std::string::npos) << msg;
}

TEST_F(SnapshotTest, MissingFileIsInputError) {
  std::string msg = openError(file("nope.pfs"));
  EXPECT_NE(msg.find("nope.pfs"), std::string::npos) << msg;
}

TEST_F(SnapshotTest, UnsupportedVersionIsDetected) {
  writeFile(file("a.pfs"), 4, 2);
  unsigned char v2[4] = {2, 0, 0, 0};
  patchBytes(file("a.pfs"), 8, v2, 4);
  std::string msg = openError(file("a.pfs"));
  EXPECT_NE(msg.find("unsupported snapshot format version 2"), std::string::npos) << msg;
  EXPECT_NE(msg.find("supported: version 1"), std::string::npos) << msg;
}

TEST_F(SnapshotTest, HeaderParticleCountMismatchIsDetected) {
  // 2 frames of 4 particles; header claims 5. 2 * (36 + 72*4) = 648 bytes of
  // frames is not a multiple of 36 + 72*5 = 396.
  writeFile(file("a.pfs"), 4, 2);
  unsigned char n5[8] = {5, 0, 0, 0, 0, 0, 0, 0};
  patchBytes(file("a.pfs"), 16, n5, 8);
  std::string msg = openError(file("a.pfs"));
  EXPECT_NE(msg.find("particle count 5"), std::string::npos) << msg;

  // 3 frames of 1 particle (3 * 108 = 324) read as 2 particles (180 per
  // frame) fails the size check; 5 frames of 1 (540 = 3 * 180) passes it but
  // the frame markers are off the grid.
  writeFile(file("b.pfs"), 1, 5);
  unsigned char n2[8] = {2, 0, 0, 0, 0, 0, 0, 0};
  patchBytes(file("b.pfs"), 16, n2, 8);
  msg = openError(file("b.pfs"));
  EXPECT_NE(msg.find("bad frame marker"), std::string::npos) << msg;
  EXPECT_NE(msg.find("particle count 2"), std::string::npos) << msg;
}

TEST_F(SnapshotTest, CorruptFrameMarkerIsDetectedOnRead) {
  const std::size_t n = 3;
  writeFile(file("a.pfs"), n, 3);
  auto off = io::snapshotHeaderBytes(makeHeader(n).scene_text.size()) + io::snapshotFrameBytes(n);
  patchBytes(file("a.pfs"), static_cast<std::streamoff>(off), "XXXX", 4);
  SnapshotReader r(file("a.pfs"));  // only the first and last frames are checked up front
  EXPECT_NO_THROW(r.read(0));
  try {
    r.read(1);
    FAIL() << "no error for a corrupt frame marker";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 1: bad frame marker"), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(r.read(2));  // the stream is usable after an error
}

TEST_F(SnapshotTest, IndexOutOfRangeIsInputError) {
  writeFile(file("a.pfs"), 2, 2);
  SnapshotReader r(file("a.pfs"));
  try {
    r.read(2);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("out of range (file has 2 frames)"), std::string::npos) << e.what();
  }
}

TEST_F(SnapshotTest, WriterRejectsWrongParticleCount) {
  SnapshotWriter w(file("a.pfs"), makeHeader(4));
  std::mt19937_64 rng(1);
  sim::Frame f = randomFrame(4, rng);
  f.spin.pop_back();
  EXPECT_THROW(w.write(f), Error);
  f = randomFrame(5, rng);
  EXPECT_THROW(w.write(f), Error);
  EXPECT_EQ(w.frameCount(), 0u);
}

TEST_F(SnapshotTest, UncommittedWriterLeavesNothing) {
  const std::string path = file("a.pfs");
  const std::string temp = path + ".tmp." + std::to_string(::getpid());
  {
    std::mt19937_64 rng(3);
    SnapshotWriter w(path, makeHeader(6));
    w.write(randomFrame(6, rng));
    w.write(randomFrame(6, rng));
    EXPECT_TRUE(fs::exists(temp));
    EXPECT_FALSE(fs::exists(path));
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(temp));
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(SnapshotTest, FileAppearsOnlyAtCommit) {
  const std::string path = file("a.pfs");
  std::mt19937_64 rng(3);
  SnapshotWriter w(path, makeHeader(6));
  w.write(randomFrame(6, rng));
  EXPECT_FALSE(fs::exists(path));
  w.commit();
  EXPECT_TRUE(fs::exists(path));
  EXPECT_EQ(SnapshotReader(path).frameCount(), 1u);
  EXPECT_THROW(w.write(randomFrame(6, rng)), Error);  // no writes after commit
}

// Snapshot (.pfs) files: bit-exact round trip, random access, and clear
// errors for every way a file can be broken.
#include <gtest/gtest.h>
#include <sys/resource.h>
#include <sys/wait.h>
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
#include "scratch_dir.hpp"

namespace fs = std::filesystem;
using namespace panflow;
using panflow::io::SnapshotHeader;
using panflow::io::SnapshotReader;
using panflow::io::SnapshotWriter;

namespace {

using SnapshotTest = panflow::io::testing::ScratchDirTest;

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

// Frame `index` of a file: times increase with the index, as in every run.
sim::Frame randomFrame(std::size_t n, std::mt19937_64& rng, int index = 0) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  sim::Frame f;
  f.time = 0.25 * index + 0.1 * std::abs(u(rng));
  f.drive_time = u(rng);
  f.pan_phase = std::abs(u(rng)) * 2 * kPi;
  for (auto& c : f.counts.by_kind) c = rng() % 100000;
  for (auto* arr : {&f.position, &f.velocity, &f.spin}) {
    arr->resize(n);
    for (auto& v : *arr) v = Vec3(u(rng), u(rng) * 1e-7, u(rng) * 1e30);
  }
  // Values whose bits are easy to lose in a careless conversion.
  f.position[0] = Vec3(-0.0, std::numeric_limits<double>::denorm_min(), std::nextafter(1.0, 2.0));
  f.velocity[0] =
      Vec3(std::numeric_limits<double>::max(), -std::numeric_limits<double>::denorm_min(),
           std::numeric_limits<double>::lowest());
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
    out.push_back(randomFrame(n, rng, i));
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

std::uint32_t getU32At(const std::vector<unsigned char>& b, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(b[at + i]) << (8 * i);
  return v;
}
void putU32At(std::vector<unsigned char>& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + i] = static_cast<unsigned char>(v >> (8 * i));
}
void putF64At(std::vector<unsigned char>& b, std::size_t at, double x) {
  const auto v = std::bit_cast<std::uint64_t>(x);
  for (int i = 0; i < 8; ++i) b[at + i] = static_cast<unsigned char>(v >> (8 * i));
}

std::vector<unsigned char> slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}
void spit(const std::string& path, const std::vector<unsigned char>& b) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// Recomputes the version-2 header and frame checksums from the documented
// layout (header CRC after the text; frame CRC after 36 + 72 N bytes), so a
// test can plant damage that only the value checks can see.
void refreshChecksums(const std::string& path) {
  auto b = slurp(path);
  const std::size_t text = getU32At(b, 84), header = 92 + text;
  std::uint64_t n = 0;
  for (int i = 0; i < 8; ++i) n |= static_cast<std::uint64_t>(b[16 + i]) << (8 * i);
  putU32At(b, 88 + text, io::snapshotChecksum(b.data(), 88 + text));
  const std::size_t frame = 40 + 72 * n;
  for (std::size_t at = header; at + frame <= b.size(); at += frame)
    putU32At(b, at + frame - 4, io::snapshotChecksum(b.data() + at, frame - 4));
  spit(path, b);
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

  // Size is exactly header + k frames + the 16-byte end record (no hidden
  // padding): the version-3 sizes of docs/snapshot-format.md.
  EXPECT_EQ(io::snapshotHeaderBytes(h.scene_text.size()), 92 + h.scene_text.size());
  EXPECT_EQ(io::snapshotFrameBytes(n), 40 + 72 * n);
  EXPECT_EQ(fs::file_size(file("a.pfs")), 92 + h.scene_text.size() + 4 * (40 + 72 * n) + 16);

  SnapshotReader r(file("a.pfs"));
  EXPECT_EQ(r.header().version, 3u);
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
  EXPECT_EQ(b[8], 3);  // version 3, low byte first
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
  for (std::uintmax_t chop :
       {16u + 1u, 16u + 5u, 16u + 100u}) {  // into frame 2, past the end record
    fs::resize_file(file("a.pfs"), size - chop);
    std::string msg = openError(file("a.pfs"));
    EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
    EXPECT_NE(msg.find(file("a.pfs")), std::string::npos) << msg;
    EXPECT_NE(msg.find("2 complete frames"), std::string::npos) << msg;
  }
}

TEST_F(SnapshotTest, TruncatedAtAFrameBoundaryIsDetected) {
  // Whole frames and nothing after them look like a shorter run; the end
  // record (version 3) tells them apart.
  const std::size_t n = 10;
  writeFile(file("a.pfs"), n, 3);
  const auto size = fs::file_size(file("a.pfs"));
  const std::uintmax_t frame = io::snapshotFrameBytes(n);
  for (std::uintmax_t dropped : {0u, 1u, 2u, 3u}) {
    fs::resize_file(file("a.pfs"), size - 16 - dropped * frame);
    const std::string msg = openError(file("a.pfs"));
    EXPECT_NE(msg.find(file("a.pfs") + ": truncated: no end record after " +
                       std::to_string(3 - dropped) + " complete frames"),
              std::string::npos)
        << msg;
  }
  // Part of the end record is gone: the frames are whole, the record is not.
  writeFile(file("b.pfs"), n, 3);
  for (std::uintmax_t chop : {1u, 8u, 15u}) {
    fs::resize_file(file("b.pfs"), size - chop);
    EXPECT_NE(openError(file("b.pfs")).find("truncated"), std::string::npos) << chop;
  }
}

TEST_F(SnapshotTest, DamagedEndRecordIsDetected) {
  const std::size_t n = 4;
  writeFile(file("a.pfs"), n, 3);
  const auto size = fs::file_size(file("a.pfs"));
  // A flipped bit in the count: the record's own checksum catches it.
  auto b = slurp(file("a.pfs"));
  b[size - 10] ^= 0x01;
  spit(file("a.pfs"), b);
  EXPECT_NE(openError(file("a.pfs")).find("end record checksum mismatch"), std::string::npos);
  // A consistent record that counts the wrong number of frames.
  b = slurp(file("a.pfs"));
  b[size - 10] ^= 0x01;
  b[size - 12] = 7;  // frame count 7, low byte first
  putU32At(b, size - 4, io::snapshotChecksum(b.data() + size - 16, 12));
  spit(file("a.pfs"), b);
  const std::string msg = openError(file("a.pfs"));
  EXPECT_NE(msg.find("corrupt end record: it counts 7 frames, the file holds 3 frames"),
            std::string::npos)
      << msg;
}

TEST_F(SnapshotTest, Version2FilesAreStillRead) {
  // A version-2 file is a version-3 file without the end record.
  const std::size_t n = 5;
  auto frames = writeFile(file("a.pfs"), n, 3);
  auto b = slurp(file("a.pfs"));
  b.resize(b.size() - 16);
  putU32At(b, 8, 2);
  const std::size_t text = getU32At(b, 84);
  putU32At(b, 88 + text, io::snapshotChecksum(b.data(), 88 + text));
  spit(file("v2.pfs"), b);
  SnapshotReader r(file("v2.pfs"));
  EXPECT_EQ(r.header().version, 2u);
  ASSERT_EQ(r.frameCount(), 3u);
  expectFrameEqual(r.read(2), frames[2]);
  // Version 2 has no end record: a boundary cut there still reads as a shorter run.
  b.resize(b.size() - io::snapshotFrameBytes(n));
  spit(file("v2.pfs"), b);
  EXPECT_EQ(SnapshotReader(file("v2.pfs")).frameCount(), 2u);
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
  unsigned char v9[4] = {9, 0, 0, 0};
  patchBytes(file("a.pfs"), 8, v9, 4);
  std::string msg = openError(file("a.pfs"));
  EXPECT_NE(msg.find("unsupported snapshot format version 9"), std::string::npos) << msg;
  EXPECT_NE(msg.find("supported: versions 1, 2 and 3"), std::string::npos) << msg;
}

TEST_F(SnapshotTest, HeaderParticleCountMismatchIsDetected) {
  // 2 frames of 4 particles; header claims 5 (checksums made valid again, so
  // only the size check can see it). 2 * (40 + 72*4) = 656 bytes of frames is
  // not a multiple of 40 + 72*5 = 400.
  writeFile(file("a.pfs"), 4, 2);
  unsigned char n5[8] = {5, 0, 0, 0, 0, 0, 0, 0};
  patchBytes(file("a.pfs"), 16, n5, 8);
  refreshChecksums(file("a.pfs"));
  std::string msg = openError(file("a.pfs"));
  EXPECT_NE(msg.find("particle count 5"), std::string::npos) << msg;

  // 23 frames of 1 particle (23 * 112 = 2576) read as 2 particles (14 * 184 =
  // 2576) passes the size check; the end record's count does not agree.
  writeFile(file("b.pfs"), 1, 23);
  unsigned char n2[8] = {2, 0, 0, 0, 0, 0, 0, 0};
  patchBytes(file("b.pfs"), 16, n2, 8);
  refreshChecksums(file("b.pfs"));
  msg = openError(file("b.pfs"));
  EXPECT_NE(msg.find("it counts 23 frames, the file holds 14"), std::string::npos) << msg;
  EXPECT_NE(msg.find("particle count 2"), std::string::npos) << msg;
  // Without the end record (version 2), the frame markers are off the grid.
  auto v2 = slurp(file("b.pfs"));
  v2.resize(v2.size() - 16);
  putU32At(v2, 8, 2);
  spit(file("b.pfs"), v2);
  refreshChecksums(file("b.pfs"));
  msg = openError(file("b.pfs"));
  EXPECT_NE(msg.find("bad frame marker"), std::string::npos) << msg;
  EXPECT_NE(msg.find("particle count 2"), std::string::npos) << msg;
}

TEST_F(SnapshotTest, CorruptFrameMarkerIsDetectedWhenOpened) {
  const std::size_t n = 3;
  writeFile(file("a.pfs"), n, 3);
  auto off = io::snapshotHeaderBytes(makeHeader(n).scene_text.size()) + io::snapshotFrameBytes(n);
  patchBytes(file("a.pfs"), static_cast<std::streamoff>(off), "XXXX", 4);
  std::string msg = openError(file("a.pfs"));  // every marker is checked up front
  EXPECT_NE(msg.find("frame 1: bad frame marker"), std::string::npos) << msg;
}

TEST_F(SnapshotTest, ChecksumIsZlibCrc32) {
  // The documented check value of CRC-32/ISO-HDLC, the one Python's zlib.crc32 gives.
  EXPECT_EQ(io::snapshotChecksum("123456789", 9), 0xCBF43926u);
  EXPECT_EQ(io::snapshotChecksum("", 0), 0u);
}

TEST_F(SnapshotTest, BitFlipInAFrameIsCaughtByItsChecksum) {
  const std::size_t n = 5;
  writeFile(file("a.pfs"), n, 4);
  const auto hb = io::snapshotHeaderBytes(makeHeader(n).scene_text.size());
  const auto fb = io::snapshotFrameBytes(n);
  // One bit of particle 3's velocity in frame 2.
  auto b = slurp(file("a.pfs"));
  b[hb + 2 * fb + 36 + 24 * n + 3 * 24 + 5] ^= 0x10;
  spit(file("a.pfs"), b);
  SnapshotReader r(file("a.pfs"));  // times and markers are intact
  EXPECT_NO_THROW(r.read(1));
  try {
    r.read(2);
    FAIL() << "no error for a flipped bit";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("frame 2: checksum mismatch"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find(file("a.pfs")), std::string::npos) << e.what();
  }
  EXPECT_NO_THROW(r.read(3));  // the stream is usable after an error
}

TEST_F(SnapshotTest, BitFlipInTheHeaderIsCaughtByItsChecksum) {
  writeFile(file("a.pfs"), 3, 2);
  for (std::size_t at : {30u, 60u, 95u}) {  // sigma, orbit radius, scene text
    auto b = slurp(file("a.pfs"));
    b[at] ^= 0x01;
    spit(file("b.pfs"), b);
    std::string msg = openError(file("b.pfs"));
    EXPECT_NE(msg.find("header checksum mismatch"), std::string::npos) << at << ": " << msg;
  }
}

TEST_F(SnapshotTest, NonFiniteOrNonIncreasingTimesAreRefusedWhenOpened) {
  const std::size_t n = 2;
  const auto hb = io::snapshotHeaderBytes(makeHeader(n).scene_text.size());
  const auto fb = io::snapshotFrameBytes(n);
  struct Case {
    std::size_t frame, field;  // field offset in the frame: 4 time, 12 drive_time, 20 pan_phase
    double value;
    const char* expected;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  for (const Case& c :
       {Case{1, 4, nan, "frame 1: time is nan"}, Case{3, 4, -inf, "frame 3: time is -inf"},
        Case{0, 12, nan, "frame 0: drive_time is nan"},
        Case{2, 20, inf, "frame 2: pan_phase is inf"},
        Case{2, 4, 0.1, "frame 2: time 0.1 s is not after frame 1"}}) {
    writeFile(file("a.pfs"), n, 4);
    auto b = slurp(file("a.pfs"));
    putF64At(b, hb + c.frame * fb + c.field, c.value);
    spit(file("a.pfs"), b);
    refreshChecksums(file("a.pfs"));  // only the value checks can see it
    std::string msg = openError(file("a.pfs"));
    EXPECT_NE(msg.find(c.expected), std::string::npos) << c.expected << ": " << msg;
  }
}

TEST_F(SnapshotTest, NonFiniteStateIsRefusedWhenRead) {
  const std::size_t n = 4;
  writeFile(file("a.pfs"), n, 2);
  const auto hb = io::snapshotHeaderBytes(makeHeader(n).scene_text.size());
  const auto fb = io::snapshotFrameBytes(n);
  auto b = slurp(file("a.pfs"));
  putF64At(b, hb + fb + 36 + 2 * 24 + 8,
           std::numeric_limits<double>::quiet_NaN());  // particle 2, y
  putF64At(b, hb + 36 + 48 * n + 3 * 24,
           std::numeric_limits<double>::infinity());  // spin, particle 3
  spit(file("a.pfs"), b);
  refreshChecksums(file("a.pfs"));
  SnapshotReader r(file("a.pfs"));
  for (auto [index, expected] :
       {std::pair<std::size_t, const char*>{1, "frame 1: position of particle 2 is not finite"},
        {0, "frame 0: spin of particle 3 is not finite"}}) {
    try {
      r.read(index);
      ADD_FAILURE() << "no error for " << expected;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(expected), std::string::npos) << e.what();
    }
  }
}

TEST_F(SnapshotTest, ImplausibleHeaderPhysicsIsRefused) {
  struct Case {
    std::size_t offset;
    double value;
    const char* expected;
  };
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const Case& c :
       {Case{24, -1.0, "sigma = -1 must be finite and > 0"},
        Case{32, nan, "mass = nan must be finite and > 0"},
        Case{40, -25.0, "frequency = -25 must be finite and >= 0"},
        Case{56, std::numeric_limits<double>::infinity(), "tilt = inf must be finite"},
        Case{72, 0.0, "pan_radius = 0 must be finite and > 0"}}) {
    writeFile(file("a.pfs"), 3, 1);
    auto b = slurp(file("a.pfs"));
    putF64At(b, c.offset, c.value);
    spit(file("a.pfs"), b);
    refreshChecksums(file("a.pfs"));
    std::string msg = openError(file("a.pfs"));
    EXPECT_NE(msg.find(std::string("corrupt header: ") + c.expected), std::string::npos) << msg;
  }
  writeFile(file("a.pfs"), 3, 0);
  unsigned char zero[8] = {};
  patchBytes(file("a.pfs"), 16, zero, 8);
  refreshChecksums(file("a.pfs"));
  EXPECT_NE(openError(file("a.pfs")).find("particle count 0"), std::string::npos);
}

TEST_F(SnapshotTest, NotARegularFileIsRefused) {
  fs::create_directories(dir_ / "d.pfs");
  EXPECT_NE(openError(file("d.pfs")).find("not a regular file"), std::string::npos);
  EXPECT_NE(openError("/dev/zero").find("not a regular file"), std::string::npos);
}

// A header-only file claiming 4e7 particles (2.9 GB a frame) opens with no
// frames, and one with a few stray bytes is truncated; neither allocates a
// frame. Checked in a child under a 1 GB address-space limit.
TEST_F(SnapshotTest, HugeParticleCountsAreRefusedBeforeAllocating) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "address-space limits do not apply under AddressSanitizer";
#else
  writeFile(file("a.pfs"), 1, 0);
  const std::uint64_t huge = 40'000'000;
  patchBytes(file("a.pfs"), 16, &huge, 8);  // little-endian host
  refreshChecksums(file("a.pfs"));
  auto b = slurp(file("a.pfs"));
  b.resize(b.size() + 1000, 0);
  spit(file("b.pfs"), b);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const rlimit limit{1ul << 30, 1ul << 30};
    ::setrlimit(RLIMIT_AS, &limit);
    int code = 0;
    try {
      if (SnapshotReader(file("a.pfs")).frameCount() != 0) code = 3;
    } catch (...) {
      code = 4;
    }
    const std::string msg = openError(file("b.pfs"));
    if (msg.find("truncated: last frame is incomplete") == std::string::npos) code = 5;
    ::_exit(code);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status)) << "child killed by signal " << WTERMSIG(status);
  EXPECT_EQ(WEXITSTATUS(status), 0) << "3: frames found, 4: open threw, 5: size not refused";
#endif
}

TEST_F(SnapshotTest, Version1FilesAreStillRead) {
  // A version-1 file made by hand from the version-1 layout: 88-byte header,
  // no checksums, frames of 36 + 72 N bytes.
  const std::string text = "[physics]\nparticles = 2\n";
  const std::size_t n = 2, frames = 2;
  std::vector<unsigned char> b(88 + text.size() + frames * (36 + 72 * n), 0);
  std::memcpy(b.data(), "PANFLOW1", 8);
  putU32At(b, 8, 1);
  putU32At(b, 12, static_cast<std::uint32_t>(88 + text.size()));
  b[16] = static_cast<unsigned char>(n);
  const double physics[7] = {0.0115, 0.9e-3, 25.5, 2.5, 0.026, 0.00575, 0.14375};
  for (int i = 0; i < 7; ++i) putF64At(b, 24 + 8 * i, physics[i]);
  putU32At(b, 84, static_cast<std::uint32_t>(text.size()));
  std::memcpy(b.data() + 88, text.data(), text.size());
  for (std::size_t k = 0; k < frames; ++k) {
    const std::size_t at = 88 + text.size() + k * (36 + 72 * n);
    std::memcpy(b.data() + at, "FRAM", 4);
    putF64At(b, at + 4, 1.0 + k);
    putF64At(b, at + 12, 0.5 + k);
    putF64At(b, at + 20, 0.25);
    b[at + 28] = static_cast<unsigned char>(10 + k);
    for (std::size_t v = 0; v < 9 * n; ++v)
      putF64At(b, at + 36 + 8 * v, 0.001 * static_cast<double>(v) - k);
  }
  spit(file("v1.pfs"), b);
  SnapshotReader r(file("v1.pfs"));
  EXPECT_EQ(r.header().version, 1u);
  EXPECT_EQ(r.header().scene_text, text);
  EXPECT_EQ(r.header().pan_radius, 0.14375);
  ASSERT_EQ(r.frameCount(), frames);
  const sim::Frame f = r.read(1);
  EXPECT_EQ(f.time, 2.0);
  EXPECT_EQ(f.drive_time, 1.5);
  EXPECT_EQ(r.totalEvents(1), 11u);
  EXPECT_EQ(f.position[1].z(), 0.005 - 1);
  EXPECT_EQ(f.velocity[0].x(), 0.006 - 1);
  EXPECT_EQ(f.spin[1].z(), 0.017 - 1);
}

TEST_F(SnapshotTest, WriterRefusesWhatTheReaderWouldRefuse) {
  SnapshotWriter w(file("a.pfs"), makeHeader(3));
  std::mt19937_64 rng(1);
  sim::Frame f = randomFrame(3, rng, 1);
  w.write(f);
  sim::Frame earlier = randomFrame(3, rng, 0);
  EXPECT_THROW(w.write(earlier), Error);  // time must increase
  sim::Frame bad = randomFrame(3, rng, 2);
  bad.spin[2].y() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(w.write(bad), Error);
  EXPECT_EQ(w.frameCount(), 1u);
}

TEST_F(SnapshotTest, SceneMustMatchTheHeader) {
  SnapshotHeader h = makeHeader(10);
  sim::SimConfig c;
  c.particles = 10;
  c.material.sigma = h.sigma;
  c.material.mass = h.mass;
  c.pan.frequency = h.frequency;
  c.pan.phase_shift = h.phase_shift;
  c.pan.tilt = h.tilt;
  c.pan.orbit_radius = h.orbit_radius;
  c.pan.radius = h.pan_radius * (1 + 1e-12);  // ten printed digits round like this
  EXPECT_NO_THROW(io::checkSnapshotMatchesScene(h, "s.pfs", c, "x.toml"));
  auto message = [&](const sim::SimConfig& changed, io::SnapshotMatch m) -> std::string {
    try {
      io::checkSnapshotMatchesScene(h, "s.pfs", changed, "x.toml", m);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  };
  sim::SimConfig more = c;
  more.particles = 11;
  EXPECT_NE(message(more, io::SnapshotMatch::bed)
                .find("physics.particles = 11 but snapshot file s.pfs holds 10"),
            std::string::npos);
  sim::SimConfig faster = c;
  faster.pan.frequency = 30;
  EXPECT_NE(message(faster, io::SnapshotMatch::all).find("drive.frequency = 30"),
            std::string::npos);
  EXPECT_EQ(message(faster, io::SnapshotMatch::bed), "");  // a saved bed under another drive
  sim::SimConfig wider = c;
  wider.pan.radius *= 2;
  EXPECT_NE(message(wider, io::SnapshotMatch::bed).find("physics.pan_radius"), std::string::npos);
}

TEST_F(SnapshotTest, IndexOutOfRangeIsInputError) {
  writeFile(file("a.pfs"), 2, 2);
  SnapshotReader r(file("a.pfs"));
  try {
    r.read(2);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("out of range (file has 2 frames)"), std::string::npos)
        << e.what();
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
  auto tempOf = [&] {
    for (const auto& e : fs::directory_iterator(dir_))
      if (e.path().filename().string().rfind("a.pfs.tmp.", 0) == 0) return e.path().string();
    return path + ".tmp.none";
  };
  {
    std::mt19937_64 rng(3);
    SnapshotWriter w(path, makeHeader(6));
    w.write(randomFrame(6, rng, 0));
    w.write(randomFrame(6, rng, 1));
    EXPECT_TRUE(fs::exists(tempOf()));
    EXPECT_FALSE(fs::exists(path));
  }
  EXPECT_FALSE(fs::exists(path));
  EXPECT_FALSE(fs::exists(tempOf()));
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
  EXPECT_THROW(w.write(randomFrame(6, rng, 1)), Error);  // no writes after commit
}

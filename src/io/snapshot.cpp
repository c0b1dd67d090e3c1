#include "panflow/io/snapshot.hpp"

#include <bit>
#include <cstring>
#include <filesystem>
#include <limits>
#include <system_error>

#include "panflow/core/error.hpp"

namespace panflow::io {

namespace {

constexpr char kMagic[8] = {'P', 'A', 'N', 'F', 'L', 'O', 'W', '1'};
constexpr unsigned char kFrameMagic[4] = {'F', 'R', 'A', 'M'};  // u32 0x4D415246 little-endian
constexpr std::uint64_t kFixedHeaderBytes = 8 + 4 + 4 + 8 + 7 * 8 + 4 + 4;  // = 88
constexpr std::uint64_t kFixedFrameBytes = 4 + 3 * 8 + 8;                   // = 36
constexpr std::uint64_t kBytesPerParticle = 3 * 3 * 8;                      // = 72

// Explicit little-endian encoding by shifts, so the format does not depend on
// the host byte order (and no unaligned loads).
void putU32(unsigned char*& p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) *p++ = static_cast<unsigned char>(v >> (8 * i));
}
void putU64(unsigned char*& p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) *p++ = static_cast<unsigned char>(v >> (8 * i));
}
void putF64(unsigned char*& p, double v) { putU64(p, std::bit_cast<std::uint64_t>(v)); }

std::uint32_t getU32(const unsigned char*& p) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(*p++) << (8 * i);
  return v;
}
std::uint64_t getU64(const unsigned char*& p) {
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v |= static_cast<std::uint64_t>(*p++) << (8 * i);
  return v;
}
double getF64(const unsigned char*& p) { return std::bit_cast<double>(getU64(p)); }

constexpr std::uint64_t kMaxParticles =
    (std::numeric_limits<std::uint64_t>::max() - kFixedFrameBytes) / kBytesPerParticle;

}  // namespace

std::uint64_t snapshotFrameBytes(std::uint64_t particles) {
  return kFixedFrameBytes + kBytesPerParticle * particles;
}
std::uint64_t snapshotHeaderBytes(std::uint64_t text_bytes) { return kFixedHeaderBytes + text_bytes; }

// ---- writer -------------------------------------------------------------------

SnapshotWriter::SnapshotWriter(const std::string& path, const SnapshotHeader& h)
    : file_(path), particles_(h.particle_count) {
  if (h.scene_text.size() > std::numeric_limits<std::uint32_t>::max() - kFixedHeaderBytes)
    throw Error("cannot write " + path + ": scene text too long for the snapshot header");
  if (h.particle_count > kMaxParticles)
    throw Error("cannot write " + path + ": particle count too large");
  if (h.flags != 0)
    throw Error("cannot write " + path + ": snapshot flags must be 0 in format version 1");
  std::vector<unsigned char> b(snapshotHeaderBytes(h.scene_text.size()));
  unsigned char* p = b.data();
  std::memcpy(p, kMagic, 8);
  p += 8;
  putU32(p, kSnapshotVersion);
  putU32(p, static_cast<std::uint32_t>(b.size()));
  putU64(p, h.particle_count);
  for (double v : {h.sigma, h.mass, h.frequency, h.phase_shift, h.tilt, h.orbit_radius, h.pan_radius})
    putF64(p, v);
  putU32(p, 0);  // flags
  putU32(p, static_cast<std::uint32_t>(h.scene_text.size()));
  std::memcpy(p, h.scene_text.data(), h.scene_text.size());
  file_.write(b.data(), b.size());
  buf_.resize(snapshotFrameBytes(particles_));
}

void SnapshotWriter::write(const sim::Frame& f) {
  auto check = [&](const std::vector<Vec3>& v, const char* what) {
    if (v.size() != particles_)
      throw Error("cannot write frame to " + path() + ": frame has " + std::to_string(v.size()) + " " +
                  what + ", header says " + std::to_string(particles_) + " particles");
  };
  check(f.position, "positions");
  check(f.velocity, "velocities");
  check(f.spin, "spins");
  unsigned char* p = buf_.data();
  std::memcpy(p, kFrameMagic, 4);
  p += 4;
  putF64(p, f.time);
  putF64(p, f.drive_time);
  putF64(p, f.pan_phase);
  putU64(p, f.counts.total());
  for (const auto* arr : {&f.position, &f.velocity, &f.spin})
    for (const Vec3& v : *arr) {
      putF64(p, v.x());
      putF64(p, v.y());
      putF64(p, v.z());
    }
  file_.write(buf_.data(), buf_.size());
  ++frames_;
}

void SnapshotWriter::commit() { file_.commit(); }

// ---- reader -------------------------------------------------------------------

namespace {
[[noreturn]] void bad(const std::string& path, const std::string& what) {
  throw InputError("snapshot file " + path + ": " + what);
}
}  // namespace

SnapshotReader::SnapshotReader(const std::string& path) : path_(path) {
  std::error_code ec;
  std::uint64_t size = std::filesystem::file_size(path, ec);
  if (ec) bad(path, "cannot open: " + ec.message());
  in_.open(path, std::ios::binary);
  if (!in_) bad(path, "cannot open for reading");

  unsigned char fixed[kFixedHeaderBytes];
  std::size_t got = static_cast<std::size_t>(std::min<std::uint64_t>(size, kFixedHeaderBytes));
  if (!in_.read(reinterpret_cast<char*>(fixed), static_cast<std::streamsize>(got)))
    bad(path, "read error in header");

  if (std::memcmp(fixed, kMagic, std::min<std::size_t>(got, 8)) != 0 || got == 0)
    bad(path, "not a panflow snapshot file (bad magic; expected \"PANFLOW1\")");
  if (got < 16) bad(path, "truncated header (" + std::to_string(size) + " bytes)");
  const unsigned char* p = fixed + 8;
  header_.version = getU32(p);
  if (header_.version != kSnapshotVersion)
    bad(path, "unsupported snapshot format version " + std::to_string(header_.version) +
                  " (supported: version " + std::to_string(kSnapshotVersion) + ")");
  if (got < kFixedHeaderBytes) bad(path, "truncated header (" + std::to_string(size) + " bytes)");
  std::uint32_t header_size = getU32(p);
  header_.particle_count = getU64(p);
  for (double* v : {&header_.sigma, &header_.mass, &header_.frequency, &header_.phase_shift,
                    &header_.tilt, &header_.orbit_radius, &header_.pan_radius})
    *v = getF64(p);
  header_.flags = getU32(p);
  std::uint32_t text_bytes = getU32(p);

  // Header size is redundant with the text length; the check catches corruption.
  if (header_size != snapshotHeaderBytes(text_bytes))
    bad(path, "corrupt header: header size " + std::to_string(header_size) +
                  " does not match text length " + std::to_string(text_bytes) + " (expected " +
                  std::to_string(snapshotHeaderBytes(text_bytes)) + ")");
  if (header_.flags != 0)
    bad(path, "unsupported header flags " + std::to_string(header_.flags) +
                  " (format version 1 defines none)");
  if (header_.particle_count > kMaxParticles)
    bad(path, "corrupt header: particle count " + std::to_string(header_.particle_count));
  if (size < header_size)
    bad(path, "truncated header (" + std::to_string(size) + " bytes, header needs " +
                  std::to_string(header_size) + ")");
  header_.scene_text.resize(text_bytes);
  if (text_bytes > 0 && !in_.read(header_.scene_text.data(), text_bytes))
    bad(path, "read error in header text");

  header_bytes_ = header_size;
  frame_bytes_ = snapshotFrameBytes(header_.particle_count);
  std::uint64_t body = size - header_bytes_;
  std::uint64_t frames = body / frame_bytes_;
  std::uint64_t rest = body % frame_bytes_;
  if (rest != 0)
    bad(path, "truncated: last frame is incomplete (" + std::to_string(rest) + " of " +
                  std::to_string(frame_bytes_) + " bytes after " + std::to_string(frames) +
                  " complete frames); if the file is not truncated, its frames do not match the "
                  "header particle count " + std::to_string(header_.particle_count));
  if (frames > std::numeric_limits<std::size_t>::max()) bad(path, "too many frames");
  frames_ = static_cast<std::size_t>(frames);
  buf_.resize(frame_bytes_ - 4);
  // Cheap consistency check of the frame grid (both ends) up front.
  if (frames_ > 0) {
    seekFrame(0);
    seekFrame(frames_ - 1);
  }
}

void SnapshotReader::seekFrame(std::size_t index) {
  if (index >= frames_)
    bad(path_, "frame index " + std::to_string(index) + " out of range (file has " +
                   std::to_string(frames_) + " frames)");
  in_.clear();
  in_.seekg(static_cast<std::streamoff>(header_bytes_ + index * frame_bytes_));
  unsigned char m[4];
  if (!in_.read(reinterpret_cast<char*>(m), 4)) bad(path_, "read error at frame " + std::to_string(index));
  if (std::memcmp(m, kFrameMagic, 4) != 0)
    bad(path_, "frame " + std::to_string(index) +
                   ": bad frame marker (file corrupt, or frames do not match the header particle count " +
                   std::to_string(header_.particle_count) + ")");
}

sim::Frame SnapshotReader::read(std::size_t index) {
  seekFrame(index);
  if (!in_.read(reinterpret_cast<char*>(buf_.data()), static_cast<std::streamsize>(buf_.size())))
    bad(path_, "read error at frame " + std::to_string(index) + " (file truncated while reading?)");
  const unsigned char* p = buf_.data();
  sim::Frame f;
  f.time = getF64(p);
  f.drive_time = getF64(p);
  f.pan_phase = getF64(p);
  getU64(p);  // total events: see totalEvents()
  auto n = static_cast<std::size_t>(header_.particle_count);
  for (auto* arr : {&f.position, &f.velocity, &f.spin}) {
    arr->resize(n);
    for (Vec3& v : *arr) {
      double x = getF64(p), y = getF64(p), z = getF64(p);
      v = Vec3(x, y, z);
    }
  }
  return f;
}

std::uint64_t SnapshotReader::totalEvents(std::size_t index) {
  seekFrame(index);
  in_.seekg(3 * 8, std::ios::cur);
  unsigned char b[8];
  if (!in_.read(reinterpret_cast<char*>(b), 8)) bad(path_, "read error at frame " + std::to_string(index));
  const unsigned char* p = b;
  return getU64(p);
}

}  // namespace panflow::io

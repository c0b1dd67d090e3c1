#include "panflow/io/snapshot.hpp"

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <sstream>
#include <system_error>

#include "panflow/core/error.hpp"

namespace panflow::io {

namespace {

constexpr char kMagic[8] = {'P', 'A', 'N', 'F', 'L', 'O', 'W', '1'};
constexpr unsigned char kFrameMagic[4] = {'F', 'R', 'A', 'M'};  // u32 0x4D415246 little-endian
constexpr std::uint64_t kFixedHeaderBytes = 8 + 4 + 4 + 8 + 7 * 8 + 4 + 4;  // = 88
constexpr std::uint64_t kFixedFrameBytes = 4 + 3 * 8 + 8;                   // = 36
constexpr std::uint64_t kBytesPerParticle = 3 * 3 * 8;                      // = 72
constexpr std::uint64_t kChecksumBytes = 4;                                 // v2 CRC-32 trailers
// v3: an end record after the last frame, written by commit(): a file cut at a
// frame boundary then lacks it and is told from a shorter run.
constexpr unsigned char kEndMagic[4] = {'P', 'E', 'N', 'D'};
constexpr std::uint64_t kEndRecordBytes = 4 + 8 + 4;  // marker, frame count, CRC-32

// Explicit little-endian encoding by shifts, so the format does not depend on
// the host byte order (and no unaligned loads).
void putU32(unsigned char*& p, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) *p++ = static_cast<unsigned char>(v >> (8 * i));
}
void putU64(unsigned char*& p, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) *p++ = static_cast<unsigned char>(v >> (8 * i));
}
void putF64(unsigned char*& p, double v) {
  putU64(p, std::bit_cast<std::uint64_t>(v));
}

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
double getF64(const unsigned char*& p) {
  return std::bit_cast<double>(getU64(p));
}

constexpr std::uint64_t kMaxParticles =
    (std::numeric_limits<std::uint64_t>::max() - kFixedFrameBytes - kChecksumBytes) /
    kBytesPerParticle;

std::uint64_t trailerBytes(std::uint32_t version) {
  return version >= 2 ? kChecksumBytes : 0;
}

// Shortest text that reads back as the same double.
std::string num(double x) {
  for (int digits = 15;; ++digits) {
    std::ostringstream o;
    o.precision(digits);
    o << x;
    if (digits == 17 || !std::isfinite(x) || std::stod(o.str()) == x) return o.str();
  }
}

std::string hex32(std::uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%08x", v);
  return b;
}

}  // namespace

std::uint64_t snapshotFrameBytes(std::uint64_t particles, std::uint32_t version) {
  return kFixedFrameBytes + kBytesPerParticle * particles + trailerBytes(version);
}
std::uint64_t snapshotHeaderBytes(std::uint64_t text_bytes, std::uint32_t version) {
  return kFixedHeaderBytes + text_bytes + trailerBytes(version);
}

std::uint32_t snapshotChecksum(const void* data, std::size_t bytes) {
  // zlib's crc32 takes uInt lengths: feed large buffers in pieces.
  uLong crc = crc32(0L, Z_NULL, 0);
  const auto* p = static_cast<const Bytef*>(data);
  while (bytes > 0) {
    const auto piece = static_cast<uInt>(std::min<std::size_t>(bytes, 1u << 30));
    crc = crc32(crc, p, piece);
    p += piece;
    bytes -= piece;
  }
  return static_cast<std::uint32_t>(crc);
}

void checkSnapshotMatchesScene(const SnapshotHeader& h, const std::string& snapshot_path,
                               const sim::SimConfig& c, const std::string& scene_source,
                               SnapshotMatch match) {
  if (static_cast<std::uint64_t>(c.particles) != h.particle_count)
    throw InputError("scene " + scene_source + ": physics.particles = " +
                     std::to_string(c.particles) + " but snapshot file " + snapshot_path +
                     " holds " + std::to_string(h.particle_count) + " particles");
  struct Field {
    const char* key;
    double scene, file;
    bool bed;
    double shown = 1;  // factor to the key's unit (degrees for the angles)
  };
  const Field fields[] = {
      {"physics.sigma", c.material.sigma, h.sigma, true},
      {"physics.pan_radius", c.pan.radius, h.pan_radius, true},
      {"physics.mass", c.material.mass, h.mass, false},
      {"drive.frequency", c.pan.frequency, h.frequency, false},
      {"drive.phase_shift_deg", c.pan.phase_shift, h.phase_shift, false, 180 / kPi},
      {"physics.tilt_deg", c.pan.tilt, h.tilt, false, 180 / kPi},
      {"physics.orbit_radius", c.pan.orbit_radius, h.orbit_radius, false}};
  for (const Field& f : fields) {
    if (match == SnapshotMatch::bed && !f.bed) continue;
    const double scale = std::max({std::abs(f.scene), std::abs(f.file), 1e-300});
    if (!(std::abs(f.scene - f.file) <= 1e-9 * scale))
      throw InputError("scene " + scene_source + ": " + f.key + " = " + num(f.scene * f.shown) +
                       " but snapshot file " + snapshot_path + " was written with " +
                       num(f.file * f.shown) +
                       " (the frames belong to other physics; use the snapshot's own scene)");
  }
}

// ---- writer -------------------------------------------------------------------

SnapshotWriter::SnapshotWriter(const std::string& path, const SnapshotHeader& h)
    : file_(path), particles_(h.particle_count) {
  if (h.scene_text.size() > std::numeric_limits<std::uint32_t>::max() - kFixedHeaderBytes)
    throw Error("cannot write " + path + ": scene text too long for the snapshot header");
  if (h.particle_count > kMaxParticles)
    throw Error("cannot write " + path + ": particle count too large");
  if (h.flags != 0) throw Error("cannot write " + path + ": snapshot flags must be 0");
  std::vector<unsigned char> b(snapshotHeaderBytes(h.scene_text.size()));
  unsigned char* p = b.data();
  std::memcpy(p, kMagic, 8);
  p += 8;
  putU32(p, kSnapshotVersion);
  putU32(p, static_cast<std::uint32_t>(b.size()));
  putU64(p, h.particle_count);
  for (double v :
       {h.sigma, h.mass, h.frequency, h.phase_shift, h.tilt, h.orbit_radius, h.pan_radius})
    putF64(p, v);
  putU32(p, 0);  // flags
  putU32(p, static_cast<std::uint32_t>(h.scene_text.size()));
  std::memcpy(p, h.scene_text.data(), h.scene_text.size());
  p += h.scene_text.size();
  putU32(p, snapshotChecksum(b.data(), b.size() - kChecksumBytes));
  file_.write(b.data(), b.size());
  buf_.resize(snapshotFrameBytes(particles_));
}

void SnapshotWriter::write(const sim::Frame& f) {
  auto check = [&](const std::vector<Vec3>& v, const char* what) {
    if (v.size() != particles_)
      throw Error("cannot write frame to " + path() + ": frame has " + std::to_string(v.size()) +
                  " " + what + ", header says " + std::to_string(particles_) + " particles");
  };
  check(f.position, "positions");
  check(f.velocity, "velocities");
  check(f.spin, "spins");
  if (!std::isfinite(f.time) || !std::isfinite(f.drive_time) || !std::isfinite(f.pan_phase))
    throw Error("cannot write frame to " + path() + ": non-finite time, drive time or pan phase");
  if (frames_ > 0 && !(f.time > last_time_))
    throw Error("cannot write frame to " + path() + ": time " + num(f.time) +
                " s is not after the previous frame's " + num(last_time_) + " s");
  for (const auto* arr : {&f.position, &f.velocity, &f.spin})
    for (const Vec3& v : *arr)
      if (!v.allFinite())
        throw Error("cannot write frame to " + path() + " at t = " + num(f.time) +
                    " s: a position, velocity or spin is not finite");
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
  putU32(p, snapshotChecksum(buf_.data(), buf_.size() - kChecksumBytes));
  file_.write(buf_.data(), buf_.size());
  ++frames_;
  last_time_ = f.time;
}

void SnapshotWriter::commit() {
  unsigned char end[kEndRecordBytes];
  unsigned char* p = end;
  std::memcpy(p, kEndMagic, 4);
  p += 4;
  putU64(p, frames_);
  putU32(p, snapshotChecksum(end, kEndRecordBytes - kChecksumBytes));
  file_.write(end, kEndRecordBytes);
  file_.commit();
}

// ---- reader -------------------------------------------------------------------

namespace {
[[noreturn]] void bad(const std::string& path, const std::string& what) {
  throw InputError("snapshot file " + path + ": " + what);
}
}  // namespace

SnapshotReader::SnapshotReader(const std::string& path) : path_(path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) bad(path, "cannot open: " + (ec ? ec.message() : "no such file"));
  if (!fs::is_regular_file(st)) bad(path, "cannot open: not a regular file");
  const std::uint64_t size = fs::file_size(path, ec);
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
  if (header_.version < 1 || header_.version > 3)
    bad(path, "unsupported snapshot format version " + std::to_string(header_.version) +
                  " (supported: versions 1, 2 and 3)");
  const std::uint32_t version = header_.version;
  if (got < kFixedHeaderBytes) bad(path, "truncated header (" + std::to_string(size) + " bytes)");
  std::uint32_t header_size = getU32(p);
  header_.particle_count = getU64(p);
  for (double* v : {&header_.sigma, &header_.mass, &header_.frequency, &header_.phase_shift,
                    &header_.tilt, &header_.orbit_radius, &header_.pan_radius})
    *v = getF64(p);
  header_.flags = getU32(p);
  std::uint32_t text_bytes = getU32(p);

  // Header size is redundant with the text length; the check catches corruption.
  if (header_size != snapshotHeaderBytes(text_bytes, version))
    bad(path, "corrupt header: header size " + std::to_string(header_size) +
                  " does not match text length " + std::to_string(text_bytes) + " (expected " +
                  std::to_string(snapshotHeaderBytes(text_bytes, version)) + " in version " +
                  std::to_string(version) + ")");
  if (size < header_size)
    bad(path, "truncated header (" + std::to_string(size) + " bytes, header needs " +
                  std::to_string(header_size) + ")");
  // The size check above bounds the text allocation by the file size.
  header_.scene_text.resize(text_bytes);
  if (text_bytes > 0 && !in_.read(header_.scene_text.data(), text_bytes))
    bad(path, "read error in header text");
  if (version >= 2) {
    unsigned char c[kChecksumBytes];
    if (!in_.read(reinterpret_cast<char*>(c), kChecksumBytes)) bad(path, "read error in header");
    const unsigned char* q = c;
    const std::uint32_t stored = getU32(q);
    std::vector<unsigned char> whole(fixed, fixed + kFixedHeaderBytes);
    whole.insert(whole.end(), header_.scene_text.begin(), header_.scene_text.end());
    const std::uint32_t computed = snapshotChecksum(whole.data(), whole.size());
    if (stored != computed)
      bad(path, "header checksum mismatch (stored " + hex32(stored) + ", computed " +
                    hex32(computed) + "): the header is damaged");
  }
  if (header_.flags != 0)
    bad(path,
        "unsupported header flags " + std::to_string(header_.flags) + " (no version defines any)");
  if (header_.particle_count == 0) bad(path, "corrupt header: particle count 0");
  if (header_.particle_count > kMaxParticles)
    bad(path, "corrupt header: particle count " + std::to_string(header_.particle_count));
  struct Physics {
    const char* name;
    double value;
    bool zero_ok;
  };
  for (const Physics& f :
       {Physics{"sigma", header_.sigma, false}, Physics{"mass", header_.mass, false},
        Physics{"pan_radius", header_.pan_radius, false},
        Physics{"frequency", header_.frequency, true},
        Physics{"orbit_radius", header_.orbit_radius, true}}) {
    if (!std::isfinite(f.value) || f.value < 0 || (!f.zero_ok && f.value == 0))
      bad(path, std::string("corrupt header: ") + f.name + " = " + num(f.value) +
                    " must be finite and " + (f.zero_ok ? ">= 0" : "> 0"));
  }
  for (const Physics& f :
       {Physics{"phase_shift", header_.phase_shift, true}, Physics{"tilt", header_.tilt, true}})
    if (!std::isfinite(f.value))
      bad(path,
          std::string("corrupt header: ") + f.name + " = " + num(f.value) + " must be finite");

  header_bytes_ = header_size;
  frame_bytes_ = snapshotFrameBytes(header_.particle_count, version);
  std::uint64_t body = size - header_bytes_;
  if (version >= 3) body = checkEndRecord(size);
  const std::uint64_t frames = body / frame_bytes_;
  const std::uint64_t rest = body % frame_bytes_;
  if (rest != 0)
    bad(path, "truncated: last frame is incomplete (" + std::to_string(rest) + " of " +
                  std::to_string(frame_bytes_) + " bytes after " + std::to_string(frames) +
                  " complete frames); if the file is not truncated, its frames do not match the "
                  "header particle count " +
                  std::to_string(header_.particle_count));
  if (frames > std::numeric_limits<std::size_t>::max()) bad(path, "too many frames");
  if (version >= 3 && frames != end_record_frames_)
    bad(path, "corrupt end record: it counts " + std::to_string(end_record_frames_) +
                  " frames, the file holds " + std::to_string(frames) +
                  " frames of the header particle count " + std::to_string(header_.particle_count) +
                  " (the end record or the header's particle count is damaged)");
  frames_ = static_cast<std::size_t>(frames);
  // The frame buffer is sized only in read(): by now a whole frame of N
  // particles is known to be in the file, so it is bounded by the file size.
  scanFrameTimes();
}

std::uint64_t SnapshotReader::checkEndRecord(std::uint64_t size) {
  const std::uint64_t body = size - header_bytes_;
  // Whole frames with nothing after them: the writer stopped at a frame boundary
  // (a run cut short, or a copy truncated there).
  auto missing = [&] {
    const std::uint64_t whole = body / frame_bytes_, rest = body % frame_bytes_;
    if (rest == 0)
      bad(path_, "truncated: no end record after " + std::to_string(whole) +
                     " complete frames (the file was cut at a frame boundary, or the run that "
                     "wrote it did not finish)");
    bad(path_, "truncated: last frame is incomplete (" + std::to_string(rest) + " of " +
                   std::to_string(frame_bytes_) + " bytes after " + std::to_string(whole) +
                   " complete frames, and no end record); if the file is not truncated, its "
                   "frames do not match the header particle count " +
                   std::to_string(header_.particle_count));
  };
  if (body < kEndRecordBytes) missing();
  unsigned char end[kEndRecordBytes];
  in_.clear();
  in_.seekg(static_cast<std::streamoff>(size - kEndRecordBytes));
  if (!in_.read(reinterpret_cast<char*>(end), kEndRecordBytes))
    bad(path_, "read error in end record");
  if (std::memcmp(end, kEndMagic, 4) != 0) missing();
  const unsigned char* p = end + 4;
  end_record_frames_ = getU64(p);
  const std::uint32_t stored = getU32(p);
  const std::uint32_t computed = snapshotChecksum(end, kEndRecordBytes - kChecksumBytes);
  if (stored != computed)
    bad(path_, "end record checksum mismatch (stored " + hex32(stored) + ", computed " +
                   hex32(computed) + "): the end of the file is damaged");
  in_.clear();
  in_.seekg(static_cast<std::streamoff>(header_bytes_));
  return body - kEndRecordBytes;
}

void SnapshotReader::scanFrameTimes() {
  double previous = 0;
  drive_times_.reserve(frames_);
  for (std::size_t i = 0; i < frames_; ++i) {
    seekFrame(i);
    unsigned char b[24];
    if (!in_.read(reinterpret_cast<char*>(b), sizeof b))
      bad(path_, "frame " + std::to_string(i) + ": read error");
    const unsigned char* p = b;
    const double time = getF64(p), drive_time = getF64(p), pan_phase = getF64(p);
    const std::string at = "frame " + std::to_string(i) + ": ";
    if (!std::isfinite(time)) bad(path_, at + "time is " + num(time));
    if (!std::isfinite(drive_time)) bad(path_, at + "drive_time is " + num(drive_time));
    if (!std::isfinite(pan_phase)) bad(path_, at + "pan_phase is " + num(pan_phase));
    if (i > 0 && !(time > previous))
      bad(path_, at + "time " + num(time) + " s is not after frame " + std::to_string(i - 1) +
                     " (" + num(previous) + " s): frames out of order or damaged");
    previous = time;
    drive_times_.push_back(drive_time);
  }
}

void SnapshotReader::seekFrame(std::size_t index) {
  if (index >= frames_)
    bad(path_, "frame index " + std::to_string(index) + " out of range (file has " +
                   std::to_string(frames_) + " frames)");
  in_.clear();
  in_.seekg(static_cast<std::streamoff>(header_bytes_ + index * frame_bytes_));
  unsigned char m[4];
  if (!in_.read(reinterpret_cast<char*>(m), 4))
    bad(path_, "read error at frame " + std::to_string(index));
  if (std::memcmp(m, kFrameMagic, 4) != 0)
    bad(path_,
        "frame " + std::to_string(index) +
            ": bad frame marker (file corrupt, or frames do not match the header particle count " +
            std::to_string(header_.particle_count) + ")");
}

sim::Frame SnapshotReader::read(std::size_t index) {
  seekFrame(index);
  buf_.resize(frame_bytes_);
  std::memcpy(buf_.data(), kFrameMagic, 4);
  if (!in_.read(reinterpret_cast<char*>(buf_.data() + 4),
                static_cast<std::streamsize>(buf_.size() - 4)))
    bad(path_, "read error at frame " + std::to_string(index) + " (file truncated while reading?)");
  const std::string at = "frame " + std::to_string(index) + ": ";
  if (header_.version >= 2) {
    const unsigned char* c = buf_.data() + buf_.size() - kChecksumBytes;
    const std::uint32_t stored = getU32(c);
    const std::uint32_t computed = snapshotChecksum(buf_.data(), buf_.size() - kChecksumBytes);
    if (stored != computed)
      bad(path_, at + "checksum mismatch (stored " + hex32(stored) + ", computed " +
                     hex32(computed) + "): the frame is damaged");
  }
  const unsigned char* p = buf_.data() + 4;
  sim::Frame f;
  f.time = getF64(p);
  f.drive_time = getF64(p);
  f.pan_phase = getF64(p);
  getU64(p);  // total events: see totalEvents()
  auto n = static_cast<std::size_t>(header_.particle_count);
  const char* names[] = {"position", "velocity", "spin"};
  int which = 0;
  for (auto* arr : {&f.position, &f.velocity, &f.spin}) {
    arr->resize(n);
    for (std::size_t i = 0; i < n; ++i) {
      double x = getF64(p), y = getF64(p), z = getF64(p);
      (*arr)[i] = Vec3(x, y, z);
      if (!std::isfinite(x) || !std::isfinite(y) || !std::isfinite(z))
        bad(path_, at + names[which] + " of particle " + std::to_string(i) + " is not finite (" +
                       num(x) + ", " + num(y) + ", " + num(z) + ")");
    }
    ++which;
  }
  return f;
}

std::uint64_t SnapshotReader::totalEvents(std::size_t index) {
  seekFrame(index);
  in_.seekg(3 * 8, std::ios::cur);
  unsigned char b[8];
  if (!in_.read(reinterpret_cast<char*>(b), 8))
    bad(path_, "read error at frame " + std::to_string(index));
  const unsigned char* p = b;
  return getU64(p);
}

}  // namespace panflow::io

// Snapshot files (".pfs"): a header with the particle and pan parameters and
// the resolved scene text, then frames appended one after the other. Layout
// in docs/snapshot-format.md. The frame count is not stored: the file is
// streamed, and readers derive it from the file size.
#pragma once

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "panflow/io/atomic_file.hpp"
#include "panflow/sim/frame.hpp"

namespace panflow::io {

inline constexpr std::uint32_t kSnapshotVersion = 1;  // the only version written and read

struct SnapshotHeader {
  std::uint32_t version = kSnapshotVersion;  // set by the reader; the writer always writes 1
  std::uint64_t particle_count = 0;
  double sigma = 0;         // particle diameter [m]
  double mass = 0;          // particle mass [kg]
  double frequency = 0;     // f [Hz]
  double phase_shift = 0;   // alpha [rad]
  double tilt = 0;          // gamma [rad]
  double orbit_radius = 0;  // A_c [m]
  double pan_radius = 0;    // R [m]
  std::uint32_t flags = 0;  // must be 0 in version 1 (all values float64)
  std::string scene_text;   // free-form UTF-8, the resolved scene TOML
};

// Bytes of one frame for n particles, and of a header with a text block of
// text_bytes bytes.
std::uint64_t snapshotFrameBytes(std::uint64_t particles);
std::uint64_t snapshotHeaderBytes(std::uint64_t text_bytes);

// Writes the header at construction and one frame per write(); the .pfs file
// appears at `path` only after commit() (AtomicFile), so a crashed run leaves
// nothing that looks complete.
class SnapshotWriter {
 public:
  SnapshotWriter(const std::string& path, const SnapshotHeader& header);

  // Stores time, drive_time, pan_phase, counts.total(), positions, velocities
  // and spins (not the per-kind counts, not bottom_hits). Throws panflow::Error
  // if any of the three arrays does not have header.particle_count entries.
  void write(const sim::Frame& frame);
  void commit();

  std::size_t frameCount() const { return frames_; }
  const std::string& path() const { return file_.path(); }

 private:
  AtomicFile file_;
  std::uint64_t particles_;
  std::size_t frames_ = 0;
  std::vector<unsigned char> buf_;  // reused frame encoding buffer
};

// Random access to the frames of a snapshot file. All problems with the file
// (missing, bad magic, unsupported version, truncated, inconsistent sizes,
// index out of range) are InputErrors naming the file and what is wrong.
class SnapshotReader {
 public:
  explicit SnapshotReader(const std::string& path);

  const SnapshotHeader& header() const { return header_; }
  std::size_t frameCount() const { return frames_; }

  // Frame `index` (0-based). The returned frame has position, velocity, spin,
  // time, drive_time and pan_phase exactly as written; the stored event total
  // is not spread over counts.by_kind (which stay zero) but is available as
  // totalEvents(index). bottom_hits is empty.
  sim::Frame read(std::size_t index);
  std::uint64_t totalEvents(std::size_t index);

  const std::string& path() const { return path_; }

 private:
  void seekFrame(std::size_t index);  // positions the stream after the frame marker

  std::string path_;
  std::ifstream in_;
  SnapshotHeader header_;
  std::uint64_t header_bytes_ = 0;
  std::uint64_t frame_bytes_ = 0;
  std::size_t frames_ = 0;
  std::vector<unsigned char> buf_;
};

}  // namespace panflow::io

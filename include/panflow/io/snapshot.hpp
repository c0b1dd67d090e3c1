// Snapshot files (".pfs"): a header with the particle and pan parameters and
// the resolved scene text, then frames appended one after the other. Layout
// in docs/snapshot-format.md. The file is streamed; from version 3 an end
// record after the last frame holds the frame count, so a file cut at a frame
// boundary is refused instead of read as a shorter run.
#pragma once

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <string>
#include <vector>

#include "panflow/io/atomic_file.hpp"
#include "panflow/sim/frame.hpp"
#include "panflow/sim/params.hpp"

namespace panflow::io {

// The version written; the reader also accepts versions 1 (no checksums) and
// 2 (no end record).
inline constexpr std::uint32_t kSnapshotVersion = 3;

struct SnapshotHeader {
  std::uint32_t version = kSnapshotVersion;  // set by the reader; the writer always writes 3
  std::uint64_t particle_count = 0;
  double sigma = 0;         // particle diameter [m]
  double mass = 0;          // particle mass [kg]
  double frequency = 0;     // f [Hz]
  double phase_shift = 0;   // alpha [rad]
  double tilt = 0;          // gamma [rad]
  double orbit_radius = 0;  // A_c [m]
  double pan_radius = 0;    // R [m]
  std::uint32_t flags = 0;  // must be 0 (no version defines flags)
  std::string scene_text;   // free-form UTF-8, the resolved scene TOML
};

// Bytes of one frame for n particles, and of a header with a text block of
// text_bytes bytes, in format `version`.
std::uint64_t snapshotFrameBytes(std::uint64_t particles, std::uint32_t version = kSnapshotVersion);
std::uint64_t snapshotHeaderBytes(std::uint64_t text_bytes,
                                  std::uint32_t version = kSnapshotVersion);

// CRC-32 (ISO-HDLC, as zlib.crc32) used for the version-2 header and frame checksums.
std::uint32_t snapshotChecksum(const void* data, std::size_t bytes);

// What must agree between a snapshot and a scene: everything (re-rendering or
// averaging the frames), or only the bed (particle count, sigma, R: a saved
// state continued under another drive).
enum class SnapshotMatch { all, bed };

// Throws InputError naming `snapshot_path`, `scene_source` and the field when
// the scene's particle count or physics (sigma, R; with `all` also mass, f,
// alpha, gamma, A_c) differ from the snapshot header (1e-9 relative: the
// embedded scene text prints ten significant digits).
void checkSnapshotMatchesScene(const SnapshotHeader& header, const std::string& snapshot_path,
                               const sim::SimConfig& scene, const std::string& scene_source,
                               SnapshotMatch match = SnapshotMatch::all);

// Writes the header at construction and one frame per write(); the .pfs file
// appears at `path` only after commit() (AtomicFile), so a crashed run leaves
// nothing that looks complete.
class SnapshotWriter {
 public:
  SnapshotWriter(const std::string& path, const SnapshotHeader& header);

  // Stores time, drive_time, pan_phase, counts.total(), positions, velocities
  // and spins (not the per-kind counts, not bottom_hits) and the frame's
  // checksum. Throws panflow::Error if any of the three arrays does not have
  // header.particle_count entries, if a value is not finite, or if the time
  // does not increase (the reader would refuse the file).
  void write(const sim::Frame& frame);
  // Appends the end record (the frame count) and renames the file into place.
  void commit();

  std::size_t frameCount() const { return frames_; }
  const std::string& path() const { return file_.path(); }

 private:
  AtomicFile file_;
  std::uint64_t particles_;
  std::size_t frames_ = 0;
  double last_time_ = 0;
  std::vector<unsigned char> buf_;  // reused frame encoding buffer
};

// Random access to the frames of a snapshot file. All problems with the file
// (missing, not a regular file, bad magic, unsupported version, truncated,
// inconsistent sizes, implausible header physics, checksum mismatch,
// non-finite or non-increasing times, non-finite values, index out of range)
// are InputErrors naming the file, the frame and the field. Nothing
// proportional to the particle count is allocated before the file size shows
// that a whole frame is there (docs/snapshot-format.md, "What the reader checks").
class SnapshotReader {
 public:
  explicit SnapshotReader(const std::string& path);

  const SnapshotHeader& header() const { return header_; }
  std::size_t frameCount() const { return frames_; }

  // Frame `index` (0-based). The returned frame has position, velocity, spin,
  // time, drive_time and pan_phase exactly as written; the stored event total
  // is not spread over counts.by_kind (which stay zero) but is available as
  // totalEvents(index). bottom_hits is empty. Checks the frame's checksum
  // (versions 2 and 3) and that every value is finite.
  sim::Frame read(std::size_t index);
  std::uint64_t totalEvents(std::size_t index);
  // Frame `index`'s drive time, known from opening the file (no read).
  double driveTime(std::size_t index) const { return drive_times_.at(index); }

  const std::string& path() const { return path_; }

 private:
  void seekFrame(std::size_t index);  // positions the stream after the frame marker
  void scanFrameTimes();              // markers and finite, increasing times of all frames
  // Version 3: checks the end record at the file's end; returns the bytes of
  // the frames (the body without the record).
  std::uint64_t checkEndRecord(std::uint64_t file_size);

  std::string path_;
  std::ifstream in_;
  SnapshotHeader header_;
  std::uint64_t header_bytes_ = 0;
  std::uint64_t frame_bytes_ = 0;
  std::size_t frames_ = 0;
  std::uint64_t end_record_frames_ = 0;
  std::vector<unsigned char> buf_;
  std::vector<double> drive_times_;  // of every frame, from scanFrameTimes
};

}  // namespace panflow::io

// Files of a sweep over the forcing plane (f, alpha): the grid given on the
// command line, one result file per state point (TOML, written atomically:
// its presence means "done", which is what a restarted sweep relies on), and
// the combined CSV. docs/sweep.md describes the formats.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "panflow/analysis/state_point.hpp"

namespace panflow::io {

// Values of one sweep axis. `text` is a list "23.4,25.5,27" or a range
// "start:stop:count": count values evenly spaced from start to stop, both
// included (count 1: start). With `periodic_degrees` (alpha) a range spanning
// a whole number of turns (|stop - start| a multiple of 360) stops one step
// short of stop, which is the same angle as start: "0:360:24" is 0, 15, ...,
// 345. Values are sorted and must be distinct. Throws InputError naming
// `option` (e.g. "--f"), the text and what would be valid.
std::vector<double> parseSweepAxis(const std::string& text, const std::string& option,
                                   bool periodic_degrees);

// File-name stem of a state point: "f25.5_a144" (shortest round-trip
// numbers, '-' kept, so distinct points get distinct names).
std::string statePointStem(double frequency, double alpha_deg);

// 64-bit FNV-1a of a text (the resolved scene of a point): a result file is
// reused only if it was made from the same resolved scene.
std::uint64_t textHash(const std::string& text);

// Writes the result atomically to `path` (every number in round-trip form).
void writeStatePointResult(const std::string& path, const analysis::StatePointResult& result,
                           std::uint64_t scene_hash);
struct StoredResult {
  analysis::StatePointResult result;
  std::uint64_t scene_hash = 0;
};
// Reads a result file; nullopt if it does not exist. InputError naming the
// file if it exists but cannot be parsed.
std::optional<StoredResult> readStatePointResult(const std::string& path);

// The combined CSV, one row per point in the given order: f, alpha, status,
// regime, tangential, radial, confidence, the measures with their standard
// errors, periods, simulated time, events. Deterministic: only values that a
// seeded run reproduces (no wall times; those go in writeSweepTimingsCsv).
void writeSweepCsv(const std::string& path, const std::vector<analysis::StatePointResult>& points);
// f, alpha, wall_seconds, simulated_time, events, wall seconds per simulated second.
void writeSweepTimingsCsv(const std::string& path,
                          const std::vector<analysis::StatePointResult>& points);

}  // namespace panflow::io

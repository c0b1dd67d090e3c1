// Runs many independent simulations ("point jobs": a scene with overrides,
// a folder, a result file) on local worker processes or MPI ranks, skipping
// the jobs whose result file already holds a result made from the same
// resolved scene. Used by sweep, chart and stability.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "panflow/analysis/state_point.hpp"

namespace panflow::app {

struct PointJob {
  std::string scene;                  // scene file ("" = the built-in default)
  std::vector<std::string> sets;      // overrides of the base scene for this job
  std::filesystem::path dir;          // the job's folder (summary, log, thumbnail)
  std::filesystem::path result_path;  // <dir>.toml, written last
  std::uint64_t scene_hash = 0;       // of the resolved scene of this job (and the replicas)
  int replicas = 1;                   // seeds run.seed, run.seed + 1, ... combined
  std::string label;  // what sets the job apart besides f and alpha ("DEM (defaults)"), or ""
};

// A job for `scene` (empty: the built-in default) with these overrides in
// folder `dir`, writing no snapshots or per-frame CSV unless the overrides
// ask; loads the scene (InputError on bad input) to hash it.
// With replicas > 1 the point runs that many seeds (simulateReplicas), and
// its hash covers the count, so a sweep with another count runs it again.
PointJob makePointJob(const std::string& scene, std::vector<std::string> sets,
                      const std::filesystem::path& dir, int replicas = 1);

struct PoolOptions {
  std::string self;  // the panflow executable (workers)
  int jobs = 0;      // local worker processes; 0: the number of cores
  bool thumbnails = true;
  bool movies = false;  // a stroboscopic clip per job (strobe_clip.hpp)
  bool retry_failed = false;
  bool progress = true;
  std::string what = "sweep";  // prefix of progress lines
};

// MPI for the lifetime of the object when the process runs under mpirun
// (and panflow was built with MPI; InputError otherwise).
// A rank that stopped (SIGINT/SIGTERM, interrupt.hpp) waits for no other
// rank: some are deep in the engine or already gone, and mpirun ends the job.
// Its collectives return at once, it skips MPI_Finalize (which waits for
// every rank) and, at the end of the session, leaves at the moment all
// ranks leave (holdUntilStopExitTime). A rank that leaves by an exception
// skips MPI_Finalize too (the others may wait for it in a collective), and
// mpirun ends the job.
class MpiSession {
 public:
  MpiSession();
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  bool active() const { return active_; }
  int rank() const { return rank_; }
  int ranks() const { return ranks_; }
  // Waits until every rank is here, looking at the stop flag meanwhile:
  // false (and stopped()) if a stop came first. True without MPI.
  bool barrier();
  // Rank 0's value on every rank (identity without MPI). After a stop, or if
  // one comes while waiting, each rank keeps its own value (130 for a rank
  // other than 0 whose wait was cut short).
  int broadcast(int value);
  // This rank stopped: no collective from now on.
  void stop() { stopped_ = true; }
  bool stopped() const { return stopped_; }

 private:
  bool active_ = false;
  bool stopped_ = false;
  int rank_ = 0, ranks_ = 1;
  int buffer_ = 0;  // an abandoned broadcast's buffer outlives the call
};

struct PoolOutcome {
  bool completed = true;  // false: interrupted
  std::size_t done_before = 0;
};

// Runs every job that has no reusable result; with an active MpiSession the
// ranks share them round-robin, otherwise local workers do. An interrupted
// rank returns at once (completed false, mpi.stopped()), without waiting for
// the others.
PoolOutcome runPointJobs(const PoolOptions& options, const std::vector<PointJob>& jobs,
                         MpiSession& mpi);

// The stored result of each job (nullopt: none, or made from another scene).
std::vector<std::optional<analysis::StatePointResult>> jobResults(
    const std::vector<PointJob>& jobs);

// One job in this process (the worker): simulate, thumbnail, result file.
// Returns 0 when the result file was written (also for a physics failure,
// which it records), 130 if interrupted.
struct SweepPointOptions {
  std::string scene;
  std::vector<std::string> sets;
  std::string out_dir;  // the job's folder; the result goes to <out_dir>.toml
  bool thumbnail = true;
  bool quiet = false;  // no result line on stderr (MPI ranks report their own)
  bool movie = false;  // clip.mp4 (strobe_clip.hpp)
  int replicas = 1;    // seeds combined (simulateReplicas)
};
int sweepPoint(const SweepPointOptions& options);

}  // namespace panflow::app

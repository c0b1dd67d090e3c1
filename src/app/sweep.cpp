#include "sweep.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <thread>

#ifdef PANFLOW_MPI
#include <mpi.h>
#endif

#include "panflow/core/error.hpp"
#include "panflow/io/csv.hpp"
#include "panflow/io/png.hpp"
#include "panflow/io/scene.hpp"
#include "panflow/io/sweep_io.hpp"
#include "simulate.hpp"
#include "sweep_outputs.hpp"
#include "thumbnail.hpp"

namespace panflow::app {

namespace fs = std::filesystem;
using analysis::StatePointResult;

namespace {

using Clock = std::chrono::steady_clock;

io::Scene loadAny(const std::string& scene, const std::vector<std::string>& sets) {
  return scene.empty() ? io::defaultScene(sets) : io::loadScene(scene, sets);
}

// A state point of the grid: its overrides, folder and the hash of the
// resolved scene it must have been made from.
struct PlannedPoint {
  double frequency, alpha_deg;
  std::vector<std::string> sets;
  fs::path dir;          // points/<stem>/
  fs::path result_path;  // points/<stem>.toml
  std::uint64_t scene_hash;
};

std::vector<std::string> pointSets(const std::vector<std::string>& sets, double f, double alpha) {
  std::vector<std::string> s = sets;
  // A sweep keeps per point only what it needs: no snapshots, no per-frame CSV.
  s.insert(s.begin(), {"output.snapshots=false", "output.measures=false"});
  s.push_back("drive.frequency=" + io::formatCsvNumber(f));
  s.push_back("drive.phase_shift_deg=" + io::formatCsvNumber(alpha));
  return s;
}

std::string clockText(double seconds) {
  if (!std::isfinite(seconds)) return "--:--:--";
  const long s = static_cast<long>(seconds + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  return buf;
}

std::string pointText(const StatePointResult& r) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "f = %g Hz, alpha = %g deg", r.frequency, r.alpha_deg);
  std::string s = buf;
  if (r.status != "completed") return s + ": FAILED " + r.failure;
  if (r.regime.empty()) return s + ": not classified";
  return s + ": " + r.regime + " (tangential " + r.tangential + ", radial " + r.radial + ")";
}

struct Tally {
  std::size_t total = 0, done_before = 0, done = 0, failed = 0;
  double wall_done = 0;  // wall seconds of the points finished in this run
  std::size_t finished_here = 0;
};

void report(const Tally& t, std::size_t running, int jobs, const std::string& last) {
  const std::size_t remaining = t.total - t.done - running;
  const double per_point = t.finished_here ? t.wall_done / t.finished_here : NAN;
  const double eta = per_point * (remaining + 0.5 * running) / std::max(1, jobs);
  std::fprintf(stderr, "sweep: %zu/%zu done (%zu failed), %zu running, ETA %s  %s\n", t.done,
               t.total, t.failed, running, clockText(eta).c_str(), last.c_str());
  std::fflush(stderr);
}

// Worker process for one point: `panflow sweep-point` with the point's
// overrides, its output in the point's log file. It dies with the parent.
pid_t spawnWorker(const std::string& self, const SweepOptions& o, const PlannedPoint& p) {
  std::vector<std::string> args{self, "sweep-point", "--out", p.dir.string()};
  if (!o.scene.empty()) args.push_back(o.scene);
  for (const std::string& s : p.sets) args.insert(args.end(), {"--set", s});
  if (!o.thumbnails) args.push_back("--no-thumbnail");
  fs::create_directories(p.dir);
  const std::string log = (p.dir / "log.txt").string();
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw Error(std::string("sweep: fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (getppid() != parent) _exit(130);  // the parent died before prctl
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) dup2(fd, 1), dup2(fd, 2), close(fd);
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    execv(self.c_str(), argv.data());
    std::fprintf(stderr, "sweep: cannot run %s: %s\n", self.c_str(), std::strerror(errno));
    _exit(127);
  }
  return pid;
}

std::string lastLine(const fs::path& log) {
  std::ifstream in(log);
  std::string line, last;
  while (std::getline(in, line))
    if (!line.empty()) last = line;
  return last;
}

// Runs the pending points on local worker processes. Returns false if
// interrupted.
bool runLocal(const SweepOptions& o, const std::vector<const PlannedPoint*>& pending, int jobs,
              Tally& tally) {
  std::map<pid_t, const PlannedPoint*> running;
  std::map<pid_t, Clock::time_point> started;
  std::size_t next = 0;
  bool stopping = false;
  while (next < pending.size() || !running.empty()) {
    if (stopRequested() && !stopping) {
      stopping = true;
      for (const auto& [pid, point] : running) kill(pid, SIGTERM);
    }
    while (!stopping && running.size() < static_cast<std::size_t>(jobs) && next < pending.size()) {
      const PlannedPoint* p = pending[next++];
      const pid_t pid = spawnWorker(o.self, o, *p);
      running[pid] = p;
      started[pid] = Clock::now();
    }
    if (stopping && running.empty()) break;
    int status = 0;
    const pid_t pid = waitpid(-1, &status, WNOHANG);
    if (pid <= 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      continue;
    }
    const auto it = running.find(pid);
    if (it == running.end()) continue;
    const PlannedPoint* p = it->second;
    running.erase(it);
    const double wall = std::chrono::duration<double>(Clock::now() - started[pid]).count();
    std::string line;
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
      const auto stored = io::readStatePointResult(p->result_path.string());
      if (stored) {
        ++tally.done;
        if (stored->result.status != "completed") ++tally.failed;
        line = pointText(stored->result);
      } else {
        line = "worker finished without a result file: " + p->result_path.string();
      }
      tally.wall_done += wall;
      ++tally.finished_here;
    } else if (stopping) {
      continue;
    } else {
      const std::string why = WIFEXITED(status) ? "exited with status " + std::to_string(WEXITSTATUS(status))
                                                : "killed by signal " + std::to_string(WTERMSIG(status));
      line = "worker for " + p->dir.filename().string() + " " + why + ": " +
             lastLine(p->dir / "log.txt") + " (log: " + (p->dir / "log.txt").string() +
             "; the point is run again next time)";
    }
    if (o.progress) report(tally, running.size(), jobs, line);
  }
  return !stopping;
}

bool underMpi() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}

}  // namespace

int sweepPoint(const SweepPointOptions& o) {
  const io::Scene scene = loadAny(o.scene, o.sets);
  const std::uint64_t hash = io::textHash(io::resolvedSceneToml(scene));
  SimulateResult run;
  SimulateOptions so;
  so.out_dir = o.out_dir;
  so.progress = false;
  so.summary_line = !o.quiet;
  so.result = &run;
  simulate(scene, so);
  if (run.status == "interrupted") return 130;
  StatePointResult r = run.point;
  if (o.thumbnail && !run.last_mark.position.empty()) {
    const Image thumb = stateThumbnail(scene, run.first_mark, run.last_mark);
    const fs::path path = fs::path(o.out_dir) / "thumbnail.png";
    io::writePng(path.string(), thumb);
    r.thumbnail = (fs::path(o.out_dir).filename() / "thumbnail.png").string();
  }
  fs::path result_path = fs::path(o.out_dir);
  result_path += ".toml";
  io::writeStatePointResult(result_path.string(), r, hash);
  return 0;
}

int sweep(const SweepOptions& o) {
  // Everything that can be wrong with the input is found before any point runs.
  const io::Scene base = loadAny(o.scene, o.sets);
  const std::vector<double> fs_values = io::parseSweepAxis(o.f_axis, "--f", false);
  const std::vector<double> alphas = io::parseSweepAxis(o.alpha_axis, "--alpha", true);
  for (double f : fs_values)
    if (f <= 0) throw InputError("--f " + o.f_axis + ": frequencies must be > 0 Hz (got " + io::formatCsvNumber(f) + ")");
  const fs::path out = o.out_dir.empty() ? fs::path("output") / base.name / "sweep" : fs::path(o.out_dir);

  std::vector<PlannedPoint> plan;
  for (double f : fs_values)
    for (double a : alphas) {
      PlannedPoint p{f, a, pointSets(o.sets, f, a), {}, {}, 0};
      p.dir = out / "points" / io::statePointStem(f, a);
      p.result_path = p.dir;
      p.result_path += ".toml";
      p.scene_hash = io::textHash(io::resolvedSceneToml(loadAny(o.scene, p.sets)));
      plan.push_back(std::move(p));
    }
  // MPI starts only once the input is known to be good (an error on one
  // rank would leave the others waiting).
  int rank = 0, ranks = 1;
  const bool mpi = underMpi();
  if (mpi) {
#ifdef PANFLOW_MPI
    MPI_Init(nullptr, nullptr);
    MPI_Comm_rank(MPI_COMM_WORLD, &rank);
    MPI_Comm_size(MPI_COMM_WORLD, &ranks);
#else
    throw InputError(
        "sweep: started under MPI (mpirun) but this panflow was built without MPI; install "
        "libopenmpi-dev and rebuild (CMake finds it), or run the sweep without mpirun (--jobs)");
#endif
  }

  fs::create_directories(out / "points");
  Tally tally;
  tally.total = plan.size();
  std::vector<const PlannedPoint*> pending;
  for (const PlannedPoint& p : plan) {
    const auto stored = io::readStatePointResult(p.result_path.string());
    const bool reusable = stored && stored->scene_hash == p.scene_hash &&
                          !(o.retry_failed && stored->result.status != "completed");
    if (reusable) {
      ++tally.done_before, ++tally.done;
      if (stored->result.status != "completed") ++tally.failed;
    } else {
      pending.push_back(&p);
    }
  }
  const int jobs = o.jobs > 0 ? o.jobs : std::max(1u, std::thread::hardware_concurrency());
  if (o.progress && rank == 0)
    std::fprintf(stderr, "sweep: %zu points (%zu f x %zu alpha) in %s; %zu already done, %zu to run on %d %s\n",
                 plan.size(), fs_values.size(), alphas.size(), out.string().c_str(), tally.done_before,
                 pending.size(), mpi ? ranks : jobs, mpi ? "MPI ranks" : "worker processes");

  bool completed = true;
  if (mpi) {
#ifdef PANFLOW_MPI
    // Every rank has read the same files before any rank writes one.
    MPI_Barrier(MPI_COMM_WORLD);
    // Round-robin over the pending points; each rank runs its own in-process.
    for (std::size_t i = static_cast<std::size_t>(rank); i < pending.size() && completed;
         i += static_cast<std::size_t>(ranks)) {
      SweepPointOptions po{o.scene, pending[i]->sets, pending[i]->dir.string(), o.thumbnails, true};
      fs::create_directories(po.out_dir);
      const int code = sweepPoint(po);
      if (code == 130) {
        completed = false;
        break;
      }
      const auto stored = io::readStatePointResult(pending[i]->result_path.string());
      if (o.progress && stored)
        std::fprintf(stderr, "sweep [rank %d/%d]: %s\n", rank, ranks, pointText(stored->result).c_str());
    }
    int mine = completed ? 1 : 0, all = 0;
    MPI_Allreduce(&mine, &all, 1, MPI_INT, MPI_MIN, MPI_COMM_WORLD);
    completed = all == 1;
#endif
  } else {
    completed = runLocal(o, pending, jobs, tally);
  }

  int code = 0;
  if (rank == 0) {
    std::vector<StatePointResult> results;
    for (const PlannedPoint& p : plan)
      if (const auto stored = io::readStatePointResult(p.result_path.string());
          stored && stored->scene_hash == p.scene_hash)
        results.push_back(stored->result);
    const std::size_t failed = static_cast<std::size_t>(
        std::count_if(results.begin(), results.end(), [](const StatePointResult& r) { return r.status != "completed"; }));
    if (!completed || results.size() != plan.size()) {
      // Combined outputs only for a whole grid: a partial CSV would look complete.
      removeSweepOutputs(out);
      std::fprintf(stderr,
                   "sweep: %s with %zu of %zu points done; run the same command again to "
                   "continue (done points are kept)\n",
                   completed ? "stopped" : "interrupted", results.size(), plan.size());
      code = completed ? 2 : 130;
    } else {
      writeSweepOutputs(out, base, results);
      std::fprintf(stderr, "sweep: %zu points (%zu failed); outputs in %s\n", results.size(), failed,
                   out.string().c_str());
      code = failed ? 2 : 0;
    }
  }
#ifdef PANFLOW_MPI
  if (mpi) {
    MPI_Bcast(&code, 1, MPI_INT, 0, MPI_COMM_WORLD);
    MPI_Finalize();
  }
#endif
  return code;
}

}  // namespace panflow::app

#include "job_pool.hpp"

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
#include <cstring>
#include <exception>
#include <fstream>
#include <map>
#include <thread>

#ifdef PANFLOW_MPI
#include <mpi.h>
#endif

#include "counted.hpp"
#include "interrupt.hpp"
#include "panflow/core/error.hpp"
#include "panflow/io/png.hpp"
#include "panflow/io/scene.hpp"
#include "panflow/io/sweep_io.hpp"
#include "simulate.hpp"
#include "strobe_clip.hpp"
#include "thumbnail.hpp"

namespace panflow::app {

namespace fs = std::filesystem;
using analysis::nameOf;
using analysis::RunStatus;
using analysis::StatePointResult;

namespace {

using Clock = std::chrono::steady_clock;

io::Scene loadAny(const std::string& scene, const std::vector<std::string>& sets) {
  return io::loadSceneOrDefault(scene, sets);
}

std::string clockText(double seconds) {
  if (!std::isfinite(seconds)) return "--:--:--";
  const long s = static_cast<long>(seconds + 0.5);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%02ld:%02ld:%02ld", s / 3600, (s / 60) % 60, s % 60);
  return buf;
}

// "DEM (defaults) at f = 10 Hz, alpha = 144 deg: heap (...)": a chart runs
// each point in several settings, whose lines would read alike without it.
std::string pointText(const PointJob& job, const StatePointResult& r) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "f = %g Hz, alpha = %g deg", r.frequency, r.alpha_deg);
  std::string s = (job.label.empty() ? "" : job.label + " at ") + buf;
  if (r.status != RunStatus::Completed) return s + ": FAILED " + r.failure;
  if (!r.regime) return s + ": " + (r.reason.empty() ? "not classified" : r.reason);
  return s + ": " + std::string(nameOf(r.regime)) + " (tangential " +
         std::string(nameOf(r.tangential)) + ", radial " + std::string(nameOf(r.radial)) + ")";
}

struct Tally {
  std::size_t total = 0, done_before = 0, done = 0, failed = 0;
  double wall_done = 0;  // wall seconds of the points finished in this run
  std::size_t finished_here = 0;
};

void report(const std::string& what, const Tally& t, std::size_t running, int jobs,
            const std::string& last) {
  const std::size_t remaining = t.total - t.done - running;
  const double per_point = t.finished_here ? t.wall_done / t.finished_here : NAN;
  const double eta = per_point * (remaining + 0.5 * running) / std::max(1, jobs);
  std::fprintf(stderr, "%s: %zu/%zu done (%zu failed), %zu running, ETA %s  %s\n", what.c_str(),
               t.done, t.total, t.failed, running, clockText(eta).c_str(), last.c_str());
  std::fflush(stderr);
}

// Seconds a worker gets after SIGTERM before SIGKILL (its own watchdog ends
// it after about one second; this covers a worker that cannot run at all).
constexpr double kWorkerGraceSeconds = 3.0;

// Worker process for one point: `panflow sweep-point` with the point's
// overrides, its output in the point's log file. It dies with the parent.
pid_t spawnWorker(const std::string& self, const PoolOptions& o, const PointJob& p) {
  std::vector<std::string> args{self, "sweep-point", "--out", p.dir.string()};
  if (!p.scene.empty()) args.push_back(p.scene);
  for (const std::string& s : p.sets) args.insert(args.end(), {"--set", s});
  if (!o.thumbnails) args.push_back("--no-thumbnail");
  if (p.replicas > 1) args.insert(args.end(), {"--replicas", std::to_string(p.replicas)});
  if (o.movies) args.push_back("--movie");
  fs::create_directories(p.dir);
  const std::string log = (p.dir / "log.txt").string();
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid < 0) throw Error(std::string("sweep: fork failed: ") + std::strerror(errno));
  if (pid == 0) {
    // SIGKILL, not SIGTERM: a worker deep in a computation that cannot see
    // the stop flag must not outlive a killed sweep.
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(130);  // the parent died before prctl
    // A fresh log, never through a link planted in a shared --out: the old
    // name is removed (the link, not its target), then created exclusively.
    unlink(log.c_str());
    const int fd = open(log.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0644);
    if (fd < 0) {
      std::fprintf(stderr, "sweep: cannot create the worker log %s: %s\n", log.c_str(),
                   std::strerror(errno));
      _exit(1);
    }
    dup2(fd, 1), dup2(fd, 2), close(fd);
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
bool runLocal(const PoolOptions& o, const std::vector<const PointJob*>& pending, int jobs,
              Tally& tally) {
  std::map<pid_t, const PointJob*> running;
  std::map<pid_t, Clock::time_point> started;
  std::size_t next = 0;
  bool stopping = false, killed = false;
  Clock::time_point stop_time;
  while (next < pending.size() || !running.empty()) {
    if (stopRequested() && !stopping) {
      stopping = true;
      stop_time = Clock::now();
      for (const auto& [pid, point] : running) kill(pid, SIGTERM);
    }
    // A worker that has not stopped within the grace period is killed (as
    // `timeout -k` and batch schedulers do), so one Ctrl-C always ends the sweep.
    if (stopping && !killed &&
        Clock::now() - stop_time > std::chrono::duration<double>(kWorkerGraceSeconds)) {
      killed = true;
      for (const auto& [pid, point] : running) kill(pid, SIGKILL);
    }
    while (!stopping && running.size() < static_cast<std::size_t>(jobs) && next < pending.size()) {
      const PointJob* p = pending[next++];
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
    const PointJob* p = it->second;
    running.erase(it);
    const double wall = std::chrono::duration<double>(Clock::now() - started[pid]).count();
    std::string line;
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) {
      const auto stored = io::readStatePointResult(p->result_path.string());
      if (stored) {
        ++tally.done;
        if (stored->result.status != RunStatus::Completed) ++tally.failed;
        line = pointText(*p, stored->result);
      } else {
        line = "worker finished without a result file: " + p->result_path.string();
      }
      tally.wall_done += wall;
      ++tally.finished_here;
    } else if (stopping) {
      continue;
    } else {
      const std::string why = WIFEXITED(status)
                                  ? "exited with status " + std::to_string(WEXITSTATUS(status))
                                  : "killed by signal " + std::to_string(WTERMSIG(status));
      line = "worker for " + p->dir.filename().string() + " " + why + ": " +
             lastLine(p->dir / "log.txt") + " (log: " + (p->dir / "log.txt").string() +
             "; the point is run again next time)";
    }
    if (o.progress) report(o.what, tally, running.size(), jobs, line);
  }
  return !stopping;
}

#ifdef PANFLOW_MPI
// Waits for a non-blocking collective, looking at the stop flag meanwhile;
// false (the request left pending) if a stop came first.
bool waitUnlessStopped(MPI_Request& request) {
  for (;;) {
    int done = 0;
    MPI_Test(&request, &done, MPI_STATUS_IGNORE);
    if (done) return true;
    if (stopRequested()) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}
#endif

}  // namespace

namespace {
std::uint64_t jobHash(const io::Scene& scene, int replicas) {
  std::string text = io::resolvedSceneToml(scene);
  if (replicas > 1) text += "\n# replicas = " + std::to_string(replicas) + "\n";
  return io::textHash(text);
}
}  // namespace

int sweepPoint(const SweepPointOptions& o) {
  const io::Scene scene = loadAny(o.scene, o.sets);
  const std::uint64_t hash = jobHash(scene, o.replicas);
  RunOptions options;
  options.progress = false;
  options.summary_line = !o.quiet;
  // The point's stroboscopic clip (--movies), of the first seed.
  const auto clip_sink = [&](const RunPlan& plan) {
    FrameSinks sinks;
    if (o.movie)
      sinks.push_back(makeStrobeClipSink(scene, plan.config,
                                         (fs::path(o.out_dir) / "clip.mp4").string(),
                                         transientTime(scene), plan.t_end));
    return sinks;
  };
  RunOutcome run;
  if (o.replicas > 1) {
    run = simulateReplicas(scene, o.out_dir, options, o.replicas, clip_sink);
  } else {
    RunPlan plan = planRun(scene, o.out_dir);
    run = runPlanned(plan, clip_sink(plan), options);
  }
  if (run.status == RunStatus::Interrupted) return 130;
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

PointJob makePointJob(const std::string& scene, std::vector<std::string> sets, const fs::path& dir,
                      int replicas) {
  // A job keeps only what it needs: no snapshots, no per-frame CSV (first,
  // so the caller's overrides can still ask for them).
  sets.insert(sets.begin(), {"output.snapshots=false", "output.measures=false"});
  PointJob job;
  job.scene = scene;
  job.scene_hash = jobHash(loadAny(scene, sets), replicas);
  job.replicas = replicas;
  job.sets = std::move(sets);
  job.dir = dir;
  job.result_path = dir;
  job.result_path += ".toml";
  return job;
}

MpiSession::MpiSession() {
  // (The stop deadlines under mpirun are set from the start, interrupt.hpp.)
  if (!underMpiLauncher()) return;
#ifdef PANFLOW_MPI
  MPI_Init(nullptr, nullptr);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &ranks_);
  active_ = true;
#else
  throw InputError(
      "started under MPI (mpirun) but this panflow was built without MPI; install "
      "libopenmpi-dev and rebuild (CMake finds it), or run without mpirun (--jobs)");
#endif
}

MpiSession::~MpiSession() {
#ifdef PANFLOW_MPI
  if (!active_) return;
  // Also after a stop that came once this rank was past its last collective
  // (rank 0 writing the outputs): the other ranks stopped, and leave without
  // MPI_Finalize at the common moment.
  if (stopped_ || stopRequested()) {
    holdUntilStopExitTime();
    return;
  }
  // Unwinding, this rank failed (rank 0 writing the outputs, say) while the
  // others may wait for it in a collective that never comes, and
  // MPI_Finalize would wait for them: it leaves without (its error is
  // printed), and mpirun then ends the job.
  if (std::uncaught_exceptions() == 0) MPI_Finalize();
#endif
}

bool MpiSession::barrier() {
#ifdef PANFLOW_MPI
  if (!active_) return true;
  if (stopped_) return false;
  MPI_Request request;
  MPI_Ibarrier(MPI_COMM_WORLD, &request);
  if (!waitUnlessStopped(request)) stopped_ = true;
#endif
  return !stopped_;
}

int MpiSession::broadcast(int value) {
#ifdef PANFLOW_MPI
  if (!active_ || stopped_) return value;
  buffer_ = value;
  MPI_Request request;
  MPI_Ibcast(&buffer_, 1, MPI_INT, 0, MPI_COMM_WORLD, &request);
  if (waitUnlessStopped(request)) return buffer_;
  stopped_ = true;
  return rank_ == 0 ? value : 130;
#else
  return value;
#endif
}

PoolOutcome runPointJobs(const PoolOptions& o, const std::vector<PointJob>& jobs, MpiSession& mpi) {
  Tally tally;
  tally.total = jobs.size();
  std::vector<const PointJob*> pending;
  for (const PointJob& job : jobs) {
    fs::create_directories(job.dir.parent_path());
    const auto stored = io::readStatePointResult(job.result_path.string());
    // --movies asks for a clip a point done without one lacks.
    const bool clip_missing = o.movies && stored && stored->result.status == RunStatus::Completed &&
                              !fs::exists(job.dir / "clip.mp4");
    const bool reusable = stored && stored->scene_hash == job.scene_hash &&
                          !(o.retry_failed && stored->result.status != RunStatus::Completed) &&
                          !clip_missing;
    if (reusable) {
      ++tally.done_before, ++tally.done;
      if (stored->result.status != RunStatus::Completed) ++tally.failed;
    } else {
      pending.push_back(&job);
    }
  }
  const int workers = o.jobs > 0 ? o.jobs : std::max(1u, std::thread::hardware_concurrency());
  if (o.progress && mpi.rank() == 0)
    std::fprintf(stderr, "%s: %zu already done, %zu to run on %s\n", o.what.c_str(),
                 tally.done_before, pending.size(),
                 (mpi.active() ? counted(static_cast<std::size_t>(mpi.ranks()), "MPI rank")
                               : counted(static_cast<std::size_t>(workers), "worker process",
                                         "worker processes"))
                     .c_str());
  PoolOutcome outcome;
  outcome.done_before = tally.done_before;
  if (!mpi.active()) {
    outcome.completed = runLocal(o, pending, workers, tally);
    return outcome;
  }
#ifdef PANFLOW_MPI
  // Every rank says that it stopped, also when its watchdog stops it.
  const std::string rank_text =
      " [rank " + std::to_string(mpi.rank()) + "/" + std::to_string(mpi.ranks()) + "]";
  setForcedStopNote(mpi.rank() == 0 ? o.what +
                                          ": interrupted; run the same command again to "
                                          "continue (done points are kept)"
                                    : o.what + rank_text + ": interrupted");
  // Every rank has read the same files before any rank writes one.
  bool completed = mpi.barrier();
  // Round-robin over the pending jobs; each rank runs its own in-process.
  for (std::size_t i = static_cast<std::size_t>(mpi.rank()); completed && i < pending.size();
       i += static_cast<std::size_t>(mpi.ranks())) {
    if (stopRequested()) {
      completed = false;
      break;
    }
    SweepPointOptions po{
        pending[i]->scene, pending[i]->sets,    pending[i]->dir.string(), o.thumbnails, true,
        o.movies,          pending[i]->replicas};
    fs::create_directories(po.out_dir);
    if (sweepPoint(po) == 130) {
      completed = false;
      break;
    }
    const auto stored = io::readStatePointResult(pending[i]->result_path.string());
    if (o.progress && stored)
      std::fprintf(stderr, "%s%s: %s\n", o.what.c_str(), rank_text.c_str(),
                   pointText(*pending[i], stored->result).c_str());
  }
  // Only a rank that finished its points waits for the others (rank 0 then
  // reads their results); an interrupted one does not join.
  if (completed) completed = mpi.barrier();
  if (!completed) {
    mpi.stop();
    if (mpi.rank() != 0) {
      // Said once: by the forced exit (with its reason) if one got here first.
      finishStopCleanup();
      std::fprintf(stderr, "%s%s: interrupted\n", o.what.c_str(), rank_text.c_str());
    }
  }
  outcome.completed = completed;
#endif
  return outcome;
}

std::vector<std::optional<StatePointResult>> jobResults(const std::vector<PointJob>& jobs) {
  std::vector<std::optional<StatePointResult>> out;
  for (const PointJob& job : jobs) {
    const auto stored = io::readStatePointResult(job.result_path.string());
    if (stored && stored->scene_hash == job.scene_hash)
      out.push_back(stored->result);
    else
      out.emplace_back();
  }
  return out;
}

}  // namespace panflow::app

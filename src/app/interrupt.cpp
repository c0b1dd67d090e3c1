#include "interrupt.hpp"

#include <fcntl.h>
#include <semaphore.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <mutex>
#include <thread>

#include "panflow/io/atomic_file.hpp"

namespace panflow::app {

namespace {

std::atomic<bool> g_stop{false};
std::atomic<bool> g_seen{false};  // a loop saw the request
sem_t g_wake;
bool g_launcher = false;  // under an MPI launcher (set once, before any signal)
// CLOCK_MONOTONIC nanoseconds of the first stop request (0: none yet).
std::atomic<std::int64_t> g_stop_ns{0};
// Who ends the process after a stop: 0 not decided, 1 the program (its
// clean-up is done), 2 a forced exit (watchdog or second signal).
std::atomic<int> g_exit_owner{0};
constexpr int kExitByProgram = 1, kExitForced = 2;

// The forced-stop summary lives in fixed buffers so that the signal handler
// can write it with async-signal-safe calls only. Two of them: a setter
// fills the one not registered, then registers it, and changes none once a
// forced exit has claimed the process (it reads the registered one after its
// claim), so the text a forced exit writes is never changed under it.
constexpr std::size_t kPathBytes = 4096, kTextBytes = 8192;
struct ForcedSummary {
  char path[kPathBytes];
  char temp[kPathBytes + 32];
  char text[kTextBytes];
  std::size_t length = 0;
};
ForcedSummary g_summaries[2];
std::atomic<int> g_summary_slot{-1};  // the registered one of g_summaries; -1: none
std::mutex g_summary_mutex;           // between normal-code setters only

void writeAllFd(int fd, const char* p, std::size_t n) {
  while (n > 0) {
    const ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      return;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
}

void say(const char* text) {
  writeAllFd(2, text, std::strlen(text));
}

// Async-signal-safe (clock_gettime, nanosleep).
std::int64_t monotonicNs() {
  timespec t{};
  ::clock_gettime(CLOCK_MONOTONIC, &t);
  return static_cast<std::int64_t>(t.tv_sec) * 1000000000 + t.tv_nsec;
}

void noteStopTime() {
  std::int64_t none = 0;
  g_stop_ns.compare_exchange_strong(none, monotonicNs());
}

double secondsSinceStop() {
  return static_cast<double>(monotonicNs() - g_stop_ns.load()) * 1e-9;
}

// Under an MPI launcher, after a stop: sleeps until the moment every rank
// exits (kMpiStopExitSeconds after the signal).
void sleepUntilExitTime() {
  if (!g_launcher || !g_stop.load()) return;
  const std::int64_t exit_ns =
      g_stop_ns.load() + static_cast<std::int64_t>(kMpiStopExitSeconds * 1e9);
  for (;;) {
    const std::int64_t left = exit_ns - monotonicNs();
    if (left <= 0) return;
    const timespec pause{static_cast<time_t>(left / 1000000000),
                         static_cast<long>(left % 1000000000)};
    ::nanosleep(&pause, nullptr);
  }
}

// A line said after a forced stop (a sweep under MPI: the sweep's own
// "interrupted" line, which its loop no longer gets to print).
constexpr std::size_t kNoteBytes = 1024;
char g_note[kNoteBytes];
std::atomic<bool> g_note_set{false};

// The file a forced exit removes (setForcedStopRemoval).
char g_removal[kPathBytes];
std::atomic<bool> g_removal_set{false};

void removeRegisteredFile() {
  if (g_removal_set.load()) ::unlink(g_removal);
}

// Async-signal-safe: unlink, open, write, fsync, rename, nanosleep, _exit.
// The caller owns the exit (claimForcedExit).
[[noreturn]] void exitForced(const char* why, const char* prefix, int code) {
  io::removeAllTempFiles();
  removeRegisteredFile();
  // Said first: it is true whatever happens to the summary's write.
  say(prefix);
  say(why);
  say(")\n");
  if (g_note_set.load()) {
    say(g_note);
    say("\n");
  }
  if (const int slot = g_summary_slot.load(); slot >= 0) {
    const ForcedSummary& summary = g_summaries[slot];
    ::unlink(summary.temp);
    const int fd = ::open(summary.temp, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd >= 0) {
      writeAllFd(fd, summary.text, summary.length);
      // Under MPI a rank killed in an fsync slowed by a busy disk would leave
      // the temp file and no summary; the rename is atomic without it.
      if (!g_launcher) ::fsync(fd);
      ::close(fd);
      if (::rename(summary.temp, summary.path) != 0) ::unlink(summary.temp);
    }
  }
  // Under MPI the other ranks may still be writing: leave with them. Files
  // the program made meanwhile (it keeps running) are removed too.
  sleepUntilExitTime();
  io::removeAllTempFiles();
  removeRegisteredFile();
  ::_exit(code);
}

bool claimForcedExit() {
  int undecided = 0;
  return g_exit_owner.compare_exchange_strong(undecided, kExitForced);
}

// Forced exit, unless another one is under way (then waits for it to end the
// process) or the program finished its clean-up (then exits at once).
[[noreturn]] void forcedExit(const char* why, const char* prefix = "panflow: interrupted (",
                             int code = 130) {
  if (claimForcedExit()) exitForced(why, prefix, code);
  if (g_exit_owner.load() == kExitByProgram) ::_exit(code);
  for (;;) ::pause();
}

void onSignal(int) {
  noteStopTime();
  if (g_stop.exchange(true)) forcedExit("second signal");
  ::sem_post(&g_wake);
}

void watchdog() {
  while (::sem_wait(&g_wake) != 0) {
  }
  const double unseen = g_launcher ? kMpiStopUnseenSeconds : kStopUnseenSeconds;
  const double cleanup = g_launcher ? kMpiStopCleanupSeconds : kStopCleanupSeconds;
  while (secondsSinceStop() < unseen) {
    if (g_seen.load()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  if (!g_seen.load()) {
    if (claimForcedExit())
      exitForced("no loop saw the request in time; forced", "panflow: interrupted (", 130);
    return;  // the program or a second signal ends the process
  }
  while (secondsSinceStop() < unseen + cleanup) {
    if (g_exit_owner.load() != 0) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  static char why[96];
  std::snprintf(why, sizeof why, "clean-up not done %g s after the signal; forced",
                unseen + cleanup);
  if (claimForcedExit()) exitForced(why, "panflow: interrupted (", 130);
}

}  // namespace

void installStopHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    g_launcher = underMpiLauncher();
    ::sem_init(&g_wake, 0, 0);
    std::thread(watchdog).detach();
    struct sigaction sa {};
    sa.sa_handler = onSignal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    ::sigaction(SIGINT, &sa, nullptr);
    ::sigaction(SIGTERM, &sa, nullptr);
  });
}

void requestStop() {
  noteStopTime();
  if (!g_stop.exchange(true)) ::sem_post(&g_wake);
}

bool stopRequested() {
  if (!g_stop.load()) return false;
  g_seen.store(true);
  return true;
}

namespace {
// With g_summary_mutex held, no forced exit under way and the sizes checked:
// fills the slot not registered with the path, its temp name and the text,
// then registers it (a forced exit reads only the registered one).
void registerSummary(const char* path, std::size_t path_size, const std::string& text) {
  const int slot = g_summary_slot.load() == 0 ? 1 : 0;
  ForcedSummary& summary = g_summaries[slot];
  std::memcpy(summary.path, path, path_size);
  summary.path[path_size] = '\0';
  std::memcpy(summary.temp, path, path_size);
  std::memcpy(summary.temp + path_size, ".tmp.forced", 12);
  std::memcpy(summary.text, text.data(), text.size());
  summary.length = text.size();
  g_summary_slot.store(slot);
}
}  // namespace

void setForcedStopSummary(const std::string& path, const std::string& text) {
  std::lock_guard lock(g_summary_mutex);
  if (g_exit_owner.load() != 0) return;  // the process is ending
  if (path.size() + 1 > kPathBytes || text.size() > kTextBytes) {
    g_summary_slot.store(-1);
    return;
  }
  registerSummary(path.c_str(), path.size(), text);
}

void updateForcedStopSummary(const std::string& text) {
  std::lock_guard lock(g_summary_mutex);
  const int registered = g_summary_slot.load();
  if (registered < 0 || text.size() > kTextBytes || g_exit_owner.load() != 0) return;
  const char* path = g_summaries[registered].path;
  registerSummary(path, std::strlen(path), text);
}

bool underMpiLauncher() {
  for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE"})
    if (std::getenv(v)) return true;
  return false;
}

namespace {
// The program ends the process from here; if a forced exit got there first,
// waits for it to end the process.
void claimExitForProgram() {
  int undecided = 0;
  if (!g_exit_owner.compare_exchange_strong(undecided, kExitByProgram) && undecided == kExitForced)
    for (;;) ::pause();
}
}  // namespace

void finishStopCleanup() {
  if (g_stop.load()) claimExitForProgram();
}

void holdUntilStopExitTime() {
  if (!g_launcher || !g_stop.load()) return;
  claimExitForProgram();
  sleepUntilExitTime();
}

int endOfMain(int exit_status) {
  claimExitForProgram();
  sleepUntilExitTime();
  return exit_status;
}

void setForcedStopRemoval(const std::string& path) {
  // Once a forced exit owns the process it may be reading g_removal: leave it.
  if (g_exit_owner.load() != 0) return;
  g_removal_set.store(false);
  if (path.size() + 1 > kPathBytes) return;
  std::memcpy(g_removal, path.c_str(), path.size() + 1);
  g_removal_set.store(true);
}

void clearForcedStopRemoval() {
  g_removal_set.store(false);
}

void setForcedStopNote(const std::string& line) {
  g_note_set.store(false);
  std::snprintf(g_note, kNoteBytes, "%s", line.c_str());
  g_note_set.store(!line.empty());
}

void forceFailure(const std::string& summary_text, const std::string& message) {
  updateForcedStopSummary(summary_text);
  static char why[1024];
  std::snprintf(why, sizeof why, "%s", message.c_str());
  forcedExit(why, "panflow: failed (", 2);
}

void clearForcedStopSummary() {
  std::lock_guard lock(g_summary_mutex);
  g_summary_slot.store(-1);
}

}  // namespace panflow::app

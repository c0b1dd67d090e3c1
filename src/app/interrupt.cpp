#include "interrupt.hpp"

#include <fcntl.h>
#include <semaphore.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <mutex>
#include <thread>

#include "panflow/io/atomic_file.hpp"

namespace panflow::app {

namespace {

std::atomic<bool> g_stop{false};
std::atomic<bool> g_seen{false};  // a loop saw the request
sem_t g_wake;

// The forced-stop summary lives in fixed buffers so that the signal handler
// can write it with async-signal-safe calls only. 1: being changed, 2: set.
constexpr std::size_t kPathBytes = 4096, kTextBytes = 8192;
std::atomic<int> g_summary_state{0};
char g_summary_path[kPathBytes];
char g_summary_temp[kPathBytes + 32];
char g_summary_text[kTextBytes];
std::size_t g_summary_length = 0;
std::mutex g_summary_mutex;  // between normal-code setters only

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

std::atomic<double> g_unseen_seconds{kStopUnseenSeconds};
// A line said after a forced stop (a sweep under MPI: the sweep's own
// "interrupted" line, which its loop no longer gets to print).
constexpr std::size_t kNoteBytes = 1024;
char g_note[kNoteBytes];
std::atomic<bool> g_note_set{false};

// Async-signal-safe: unlink, open, write, fsync, rename, _exit.
[[noreturn]] void forcedExit(const char* why, const char* prefix = "panflow: interrupted (",
                             int code = 130) {
  io::removeAllTempFiles();
  if (g_summary_state.load(std::memory_order_acquire) == 2) {
    ::unlink(g_summary_temp);
    const int fd =
        ::open(g_summary_temp, O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    if (fd >= 0) {
      writeAllFd(fd, g_summary_text, g_summary_length);
      ::fsync(fd);
      ::close(fd);
      if (::rename(g_summary_temp, g_summary_path) != 0) ::unlink(g_summary_temp);
    }
  }
  say(prefix);
  say(why);
  say(")\n");
  if (g_note_set.load()) {
    say(g_note);
    say("\n");
  }
  ::_exit(code);
}

void onSignal(int) {
  if (g_stop.exchange(true)) forcedExit("second signal");
  ::sem_post(&g_wake);
}

void watchdog() {
  while (::sem_wait(&g_wake) != 0) {
  }
  using Clock = std::chrono::steady_clock;
  const auto start = Clock::now();
  auto waited = [&] { return std::chrono::duration<double>(Clock::now() - start).count(); };
  const double unseen = g_unseen_seconds.load();
  while (waited() < unseen) {
    if (g_seen.load()) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (!g_seen.load()) forcedExit("no loop saw the request in time; forced");
  while (waited() < unseen + kStopCleanupSeconds)
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
  forcedExit("clean-up took longer than 10 s; forced");
}

}  // namespace

void installStopHandlers() {
  static std::once_flag once;
  std::call_once(once, [] {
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
  if (!g_stop.exchange(true)) ::sem_post(&g_wake);
}

bool stopRequested() {
  if (!g_stop.load()) return false;
  g_seen.store(true);
  return true;
}

void setForcedStopSummary(const std::string& path, const std::string& text) {
  std::lock_guard lock(g_summary_mutex);
  g_summary_state.store(1, std::memory_order_release);
  if (path.size() + 1 <= kPathBytes && text.size() <= kTextBytes) {
    std::memcpy(g_summary_path, path.c_str(), path.size() + 1);
    std::memcpy(g_summary_temp, path.c_str(), path.size());
    std::memcpy(g_summary_temp + path.size(), ".tmp.forced", 12);
    std::memcpy(g_summary_text, text.data(), text.size());
    g_summary_length = text.size();
    g_summary_state.store(2, std::memory_order_release);
  } else {
    g_summary_state.store(0, std::memory_order_release);
  }
}

void setStopUnseenSeconds(double seconds) {
  g_unseen_seconds.store(seconds);
}

void setForcedStopNote(const std::string& line) {
  g_note_set.store(false);
  std::snprintf(g_note, kNoteBytes, "%s", line.c_str());
  g_note_set.store(!line.empty());
}

void forceFailure(const std::string& summary_text, const std::string& message) {
  {
    std::lock_guard lock(g_summary_mutex);
    if (g_summary_state.load(std::memory_order_acquire) == 2 && summary_text.size() <= kTextBytes) {
      g_summary_state.store(1, std::memory_order_release);
      std::memcpy(g_summary_text, summary_text.data(), summary_text.size());
      g_summary_length = summary_text.size();
      g_summary_state.store(2, std::memory_order_release);
    }
  }
  static char why[1024];
  std::snprintf(why, sizeof why, "%s", message.c_str());
  forcedExit(why, "panflow: failed (", 2);
}

void clearForcedStopSummary() {
  std::lock_guard lock(g_summary_mutex);
  g_summary_state.store(0, std::memory_order_release);
}

}  // namespace panflow::app

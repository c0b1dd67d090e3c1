// Shared by the command-line tests: run panflow (in the foreground or the
// background), read files, a tiny sweep's arguments.
#pragma once

#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

extern char** environ;

namespace cli_test {

namespace fs = std::filesystem;

struct Result {
  int status;
  std::string output;  // stdout + stderr
};

inline Result run(const std::string& command) {
  Result r{-1, ""};
  FILE* p = popen((command + " 2>&1").c_str(), "r");
  if (!p) return r;
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), buf.size(), p)) r.output += buf.data();
  const int st = pclose(p);
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  return r;
}

// `command` run by /bin/sh in the background; its process id (with "exec
// ..." the shell becomes the command), or -1 if it could not start.
inline pid_t spawnShell(const std::string& command) {
  pid_t pid = -1;
  const char* argv[] = {"/bin/sh", "-c", command.c_str(), nullptr};
  if (posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char**>(argv), environ) != 0)
    return -1;
  return pid;
}

// Waits for `pid`, at most `limit` (a guard against a hang, not a speed
// requirement); returns the exit status, or -1 after killing it.
inline int waitBounded(pid_t pid, std::chrono::seconds limit) {
  const auto until = std::chrono::steady_clock::now() + limit;
  int status = 0;
  while (std::chrono::steady_clock::now() < until) {
    if (waitpid(pid, &status, WNOHANG) == pid) return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return -1;
}

// The write end of the named pipe `fifo`, opened once a reader waits on it
// (-1 if none does within a minute).
inline int openPipeOnceRead(const fs::path& fifo) {
  for (int i = 0; i < 6000; ++i) {
    const int fd = open(fifo.c_str(), O_WRONLY | O_NONBLOCK);
    if (fd >= 0) return fd;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return -1;
}

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Replaces `file` by a named pipe of the same name, so that a run reading it
// waits until the test writes to the pipe; returns the file's bytes (empty
// if it could not be read or the pipe not made).
inline std::string replaceByPipe(const fs::path& file) {
  std::string bytes = slurp(file);
  fs::remove(file);
  if (mkfifo(file.c_str(), 0600) != 0) return "";
  return bytes;
}

// A CSV panflow wrote without its leading comment lines (provenance, units):
// the table itself, equal between runs that computed the same thing.
inline std::string csvTable(const fs::path& p) {
  const std::string text = slurp(p);
  std::size_t start = 0;
  while (start < text.size() && text[start] == '#') start = text.find('\n', start) + 1;
  return text.substr(start);
}

inline fs::path freshDir(const std::string& name) {
  const fs::path d =
      fs::temp_directory_path() / ("panflow_test_" + name + "_" + std::to_string(getpid()));
  fs::remove_all(d);
  return d;
}

// 300 particles in a pan of 6 sigma, 1 s of drive per point: a few tenths of
// a second each. The f = 25 Hz points get 12 periods after the transient.
inline std::string tinySweepArgs(bool quiet = true) {
  return std::string(
             "--set physics.particles=300 --set 'physics.pan_radius=\"6 sigma\"' --duration 1 "
             "--f 10,25 --alpha 0,144") +
         (quiet ? " -q" : "");
}

}  // namespace cli_test

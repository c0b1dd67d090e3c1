// Shared by the command-line tests: run panflow, read files, a tiny sweep's arguments.
#pragma once

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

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

inline std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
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

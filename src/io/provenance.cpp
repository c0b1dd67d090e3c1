#include "panflow/io/provenance.hpp"

#include <cstdint>
#include <cstdio>

#include "panflow/core/version.hpp"

namespace panflow::io {

namespace {

std::string& storedCommandLine() {
  static std::string line;
  return line;
}

std::string& storedSceneHash() {
  static std::string hash;
  return hash;
}

// A word as a POSIX shell reads it back: bare if it is safe, else in single quotes.
std::string shellWord(std::string_view word) {
  const bool safe = !word.empty() && word.find_first_not_of(
                                         "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                         "0123456789_-+=./:,@%") == std::string_view::npos;
  if (safe) return std::string(word);
  std::string out = "'";
  for (char c : word) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

}  // namespace

void setCommandLine(int argc, const char* const* argv) {
  std::string line;
  for (int i = 0; i < argc; ++i) {
    if (i > 0) line += ' ';
    // The program by its name, not the build folder it happens to sit in.
    line += i == 0 ? std::string("panflow") : shellWord(argv[i]);
  }
  storedCommandLine() = line;
}

const std::string& commandLine() {
  return storedCommandLine();
}

std::string sceneHash(std::string_view text) {
  std::uint64_t h = 0xcbf29ce484222325ull;  // FNV-1a 64 offset basis
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ull;  // FNV-1a 64 prime
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
  return buf;
}

void setSceneHash(std::string scene_hash) {
  storedSceneHash() = std::move(scene_hash);
}

std::string provenanceLine(const std::string& scene_hash) {
  std::string line = std::string("panflow ") + version() + "; command: " + commandLine();
  const std::string& hash = scene_hash.empty() ? storedSceneHash() : scene_hash;
  if (!hash.empty()) line += "; scene: " + hash;
  return line;
}

}  // namespace panflow::io

// The sources follow the checked-in .clang-format: every C++ file under
// src/, include/, tests/ and bench/ is run through clang-format in dry-run
// mode, and a file it would change fails the test with its name.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const fs::path kSource = PANFLOW_SOURCE_DIR;

std::vector<fs::path> cppSources() {
  std::vector<fs::path> files;
  for (const char* dir : {"src", "include", "tests", "bench"}) {
    for (const auto& entry : fs::recursive_directory_iterator(kSource / dir)) {
      if (!entry.is_regular_file()) continue;
      const std::string ext = entry.path().extension().string();
      if (ext == ".cpp" || ext == ".hpp" || ext == ".h") files.push_back(entry.path());
    }
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string clangFormat() {
  for (const char* p : {"/usr/bin/clang-format", "/usr/bin/clang-format-14"})
    if (fs::exists(p)) return p;
  return "";
}

// Runs `command`, returns its exit status and standard output plus error.
int run(const std::string& command, std::string& output) {
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return -1;
  char buffer[4096];
  std::size_t n;
  while ((n = std::fread(buffer, 1, sizeof buffer, pipe)) > 0) output.append(buffer, n);
  const int status = pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// The path in single quotes for the shell (the sources' paths hold none).
std::string quoted(const fs::path& p) {
  std::string q = "'";
  q += p.string();
  q += '\'';
  return q;
}

TEST(SourceFormat, EveryCppFileFollowsTheCheckedInClangFormat) {
  const std::string tool = clangFormat();
  ASSERT_FALSE(tool.empty()) << "clang-format is not installed (scripts/setup --tests installs it)";
  ASSERT_TRUE(fs::exists(kSource / ".clang-format"));
  const std::vector<fs::path> files = cppSources();
  ASSERT_GT(files.size(), 100u) << "the walk of the sources found too few files";
  // One clang-format for all files; it names each file it would change in
  // its warnings ("path:line:column: error: code should be clang-formatted").
  std::string command = tool + " --style=file --dry-run --Werror";
  for (const fs::path& file : files) {
    command += ' ';
    command += quoted(file);
  }
  std::string output;
  const int status = run(command, output);
  std::vector<std::string> unformatted;
  for (const fs::path& file : files)
    if (output.find(file.string() + ":") != std::string::npos)
      unformatted.push_back(fs::relative(file, kSource).string());
  std::string list;
  for (const std::string& f : unformatted) list += "\n  " + f;
  EXPECT_EQ(status, 0) << output.substr(0, 2000);
  EXPECT_TRUE(unformatted.empty())
      << unformatted.size()
      << " file(s) differ from .clang-format (run clang-format -i on them):" << list;
}

TEST(SourceFormat, TheCheckSeesAFileThatIsNotFormatted) {
  const std::string tool = clangFormat();
  ASSERT_FALSE(tool.empty()) << "clang-format is not installed (scripts/setup --tests installs it)";
  // A file beside a copy of the style file, so --style=file finds the
  // project's style.
  const fs::path dir =
      fs::temp_directory_path() / ("panflow_format_probe_" + std::to_string(getpid()));
  fs::create_directories(dir);
  fs::copy_file(kSource / ".clang-format", dir / ".clang-format",
                fs::copy_options::overwrite_existing);
  const fs::path probe = dir / "unformatted.cpp";
  {
    std::ofstream out(probe);
    out << "int   f( int x ){return x+1;}\n";
  }
  std::string output;
  const int status = run(tool + " --style=file --dry-run --Werror " + quoted(probe), output);
  fs::remove_all(dir);
  EXPECT_NE(status, 0) << output;
}

}  // namespace

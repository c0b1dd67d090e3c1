// A fresh folder per test, for the io tests that write files: made empty in
// SetUp under the system temp folder, named after the suite, the process and
// the test (tests of one binary run in parallel under ctest), removed after.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace panflow::io::testing {

class ScratchDirTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::temp_directory_path() /
           ("panflow_" + std::string(info->test_suite_name()) + "_" + std::to_string(::getpid()) +
            "_" + info->name());
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  std::string file(const std::string& name) const { return (dir_ / name).string(); }

  // The live temp file of `path` ("<path>.tmp.<pid>.<random>", AtomicFile), or
  // a name that does not exist when there is none.
  static std::string tempOf(const std::string& path) {
    namespace fs = std::filesystem;
    const std::string prefix =
        fs::path(path).filename().string() + ".tmp." + std::to_string(::getpid()) + ".";
    std::error_code ec;
    for (const auto& e : fs::directory_iterator(fs::path(path).parent_path(), ec))
      if (e.path().filename().string().rfind(prefix, 0) == 0) return e.path().string();
    return path + ".tmp.none";
  }

  std::filesystem::path dir_;
};

}  // namespace panflow::io::testing

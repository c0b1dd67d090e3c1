// pageOutLibraries: the kernel takes back the resident pages of a shared
// library, and the library keeps working. The library is a private copy of
// zlib, so that no other process maps its pages (the kernel leaves shared
// pages alone).
#include <dlfcn.h>
#include <fcntl.h>
#include <gtest/gtest.h>
#include <link.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "panflow/core/library_pages.hpp"

namespace fs = std::filesystem;

namespace {

// Kilobytes resident in this process's mappings of the file `path`.
long residentKb(const std::string& path) {
  std::ifstream smaps("/proc/self/smaps");
  std::string line;
  bool ours = false;
  long kb = 0;
  while (std::getline(smaps, line)) {
    std::istringstream fields(line);
    std::string first;
    fields >> first;
    if (first.find('-') != std::string::npos && first.back() != ':') {
      std::string perms, offset, device, inode, name;
      fields >> perms >> offset >> device >> inode >> name;
      ours = name == path;
    } else if (ours && first == "Rss:") {
      long value = 0;
      fields >> value;
      kb += value;
    }
  }
  return kb;
}

using Crc32 = unsigned long (*)(unsigned long, const unsigned char*, unsigned);

}  // namespace

TEST(LibraryPages, ResidentPagesOfALibraryGoAndComeBackWhenUsed) {
  void* system_zlib = dlopen("libz.so.1", RTLD_NOW | RTLD_LOCAL);
  if (!system_zlib) GTEST_SKIP() << "no libz.so.1 to copy";
  link_map* map = nullptr;
  ASSERT_EQ(dlinfo(system_zlib, RTLD_DI_LINKMAP, &map), 0);
  const fs::path copy =
      fs::temp_directory_path() / ("panflow_test_libz_" + std::to_string(getpid()) + ".so");
  fs::copy_file(map->l_name, copy, fs::copy_options::overwrite_existing);
  {
    // Written back to the disk first: the kernel reclaims clean file pages only.
    const int fd = open(copy.c_str(), O_RDONLY);
    ASSERT_GE(fd, 0);
    ASSERT_EQ(fsync(fd), 0);
    close(fd);
  }
  void* zlib = dlopen(copy.c_str(), RTLD_NOW | RTLD_LOCAL);
  ASSERT_NE(zlib, nullptr) << dlerror();
  const auto crc32 = reinterpret_cast<Crc32>(dlsym(zlib, "crc32"));
  ASSERT_NE(crc32, nullptr);
  const unsigned char text[] = "panflow";
  const unsigned long crc = crc32(0, text, 7);

  const long before = residentKb(copy.string());
  const std::size_t advised = panflow::pageOutLibraries();
  const long after = residentKb(copy.string());
  if (advised == 0) GTEST_SKIP() << "this kernel has no MADV_PAGEOUT";
  ASSERT_GT(before, 8);
  // What stays are the pages the loader wrote (relocated data: anonymous
  // memory, kept without swap).
  EXPECT_LT(after, before / 2) << "before " << before << " kB, after " << after << " kB";
  EXPECT_EQ(crc32(0, text, 7), crc);  // its code comes back from the file
  dlclose(zlib);
  dlclose(system_zlib);
  fs::remove(copy);
}

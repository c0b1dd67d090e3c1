// Resident pages of the shared libraries that only their loading touched:
// the dynamic loader reads symbol tables and relocates data of libLLVM (which
// libOSMesa loads), FFmpeg and their dependencies, about 100 MB of which a
// running movie needs a third (docs/benchmarks.md, "Memory of the run and of
// the engine").
#pragma once

#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <fstream>
#include <sstream>
#include <string>

#ifndef MADV_PAGEOUT
#define MADV_PAGEOUT 21  // Linux 5.4
#endif

namespace panflow {

// Asks the kernel (madvise MADV_PAGEOUT) to reclaim the resident pages of
// every shared-library mapping of this process. A hint, not a change of
// content: a page still in use comes back on its next access, and pages that
// other processes map stay. Returns the bytes of the mappings advised (0 on
// kernels without MADV_PAGEOUT).
inline std::size_t pageOutLibraries() {
  std::ifstream maps("/proc/self/maps");
  std::string line;
  std::size_t advised = 0;
  while (std::getline(maps, line)) {
    std::istringstream fields(line);
    std::string range, perms, offset, device, path;
    unsigned long inode = 0;
    fields >> range >> perms >> offset >> device >> inode >> path;
    if (inode == 0 || path.find(".so") == std::string::npos) continue;
    const auto dash = range.find('-');
    const std::uintptr_t begin = std::stoull(range.substr(0, dash), nullptr, 16);
    const std::uintptr_t end = std::stoull(range.substr(dash + 1), nullptr, 16);
    if (madvise(reinterpret_cast<void*>(begin), end - begin, MADV_PAGEOUT) == 0)
      advised += end - begin;
  }
  return advised;
}

}  // namespace panflow

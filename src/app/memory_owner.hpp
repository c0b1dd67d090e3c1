// Out-of-memory errors that name the setting that asked for the memory. The
// phases that allocate in proportion to a setting (the initial bed, the
// engine's arrays and cell grid, the movie's frame buffers, a snapshot file's
// frames, a chart file) run inside allocatingFor(), which turns a
// std::bad_alloc or std::length_error into an InputError naming the keys and
// values; anything else still reaches main's generic handler.
#pragma once

#include <new>
#include <stdexcept>
#include <string>
#include <utility>

#include "panflow/core/error.hpp"

namespace panflow::app {

template <class Work>
decltype(auto) allocatingFor(const std::string& what, Work&& work) {
  try {
    return std::forward<Work>(work)();
  } catch (const std::bad_alloc&) {
    throw InputError("out of memory: " + what +
                     " asks for more memory than this machine (or its ulimit -v) gives; lower it");
  } catch (const std::length_error& e) {
    throw InputError("out of memory: " + what + " asks for an impossibly large array (" + e.what() +
                     "); lower it");
  }
}

}  // namespace panflow::app

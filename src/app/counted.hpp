// A count with its noun for the command line's messages: "1 point",
// "4 points", "1 worker process", "2 frequencies" (plural only when it is).
#pragma once

#include <cstddef>
#include <string>

namespace panflow::app {

// `plural` "" = `singular` + "s".
inline std::string counted(std::size_t count, const std::string& singular,
                           const std::string& plural = "") {
  return std::to_string(count) + " " +
         (count == 1       ? singular
          : plural.empty() ? singular + "s"
                           : plural);
}

}  // namespace panflow::app

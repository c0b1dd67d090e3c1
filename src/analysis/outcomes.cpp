#include "panflow/analysis/outcomes.hpp"

#include "panflow/core/error.hpp"

namespace panflow::analysis {

void throwUnknownName(std::string_view file, std::string_view key, std::string_view value,
                      std::span<const std::string_view> valid) {
  std::string message = std::string(file) + ": " + std::string(key) + " = \"" + std::string(value) +
                        "\" is not one of: ";
  for (std::size_t i = 0; i < valid.size(); ++i)
    message += (i > 0 ? ", " : "") + std::string(valid[i]);
  throw InputError(message);
}

}  // namespace panflow::analysis

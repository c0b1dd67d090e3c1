// The built-in default scene: the text of scenes/default.toml, embedded at
// build time (src/io/CMakeLists.txt), so the file is the one definition.
#pragma once

#include <string_view>

namespace panflow::io {
extern const std::string_view kDefaultSceneToml;
}  // namespace panflow::io

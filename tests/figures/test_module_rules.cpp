// The module rules of README.md, checked on the sources: figures draw
// without GL and without the engine, sim/dem never see rendering, figures or
// files, and the renderer does not depend on the figures or on io.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

// Every `#include` line of the .cpp/.hpp files under the given folders that
// matches `forbidden`, as "file: line".
std::vector<std::string> offendingIncludes(const std::vector<std::string>& folders,
                                           const std::regex& forbidden) {
  std::vector<std::string> hits;
  for (const std::string& folder : folders) {
    const fs::path root = fs::path(PANFLOW_SOURCE_DIR) / folder;
    EXPECT_TRUE(fs::is_directory(root)) << root;
    if (!fs::is_directory(root)) continue;
    for (const auto& entry : fs::recursive_directory_iterator(root)) {
      const std::string ext = entry.path().extension().string();
      if (ext != ".cpp" && ext != ".hpp") continue;
      std::ifstream in(entry.path());
      std::string line;
      while (std::getline(in, line))
        if (line.rfind("#include", 0) == 0 && std::regex_search(line, forbidden))
          hits.push_back(entry.path().string() + ": " + line);
    }
  }
  return hits;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const std::string& x : v) s += x + "\n";
  return s;
}

TEST(ModuleRules, FiguresUseNeitherGlNorTheEngineNorFiles) {
  const auto hits = offendingIncludes({"src/figures", "include/panflow/figures"},
                                      std::regex(R"(panflow/(render|io|sim|dem)/|GL/|osmesa)"));
  EXPECT_TRUE(hits.empty()) << joined(hits);
}

TEST(ModuleRules, SimAndDemSeeNoRenderingFiguresOrFiles) {
  const auto hits =
      offendingIncludes({"src/sim", "src/dem", "include/panflow/sim", "include/panflow/dem"},
                        std::regex(R"(panflow/(render|io|figures)/|GL/|osmesa|cairo)"));
  EXPECT_TRUE(hits.empty()) << joined(hits);
}

TEST(ModuleRules, RendererSeesFramesNotFiguresOrFiles) {
  const auto hits = offendingIncludes({"src/render", "include/panflow/render"},
                                      std::regex(R"(panflow/(figures|io)/|cairo)"));
  EXPECT_TRUE(hits.empty()) << joined(hits);
}

}  // namespace

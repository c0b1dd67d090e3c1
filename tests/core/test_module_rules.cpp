// The module rules of docs/architecture.md, checked on the sources: every
// `#include` line of src/<module>/ and include/panflow/<module>/ against the
// one table below, which is the page's table (a test checks they agree).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

// Third-party headers by the names the page uses, as prefixes of the
// included path.
const std::map<std::string, std::vector<std::string>> kForeignGroups = {
    {"GL", {"GL/", "EGL/", "GLES", "osmesa"}},
    {"Cairo", {"cairo", "ft2build", "freetype"}},
    {"file formats",
     {"toml++", "png.h", "zlib.h", "libavcodec", "libavformat", "libavutil", "libswscale"}},
    {"CLI", {"CLI/", "mpi.h"}},
};

// "the model": the part of sim every method shares.
const std::vector<std::string> kModel = {"sim/params.hpp", "sim/kinematics.hpp", "sim/frame.hpp",
                                         "sim/initial.hpp"};

struct ModuleRule {
  std::string module;
  // What it may include under panflow/: a module ("core/"), one header
  // ("dem/contact.hpp"), "the model", or "everything".
  std::vector<std::string> may_include;
  std::vector<std::string> never;  // keys of kForeignGroups
};

// The table of docs/architecture.md.
const std::vector<ModuleRule> kRules = {
    {"core", {"core/"}, {"GL", "Cairo", "file formats", "CLI"}},
    {"sim", {"core/", "sim/"}, {"GL", "Cairo", "file formats", "CLI"}},
    {"dem",
     {"core/", "the model", "sim/cell_grid.hpp", "dem/"},
     {"GL", "Cairo", "file formats", "CLI"}},
    {"analysis", {"core/", "the model", "analysis/"}, {"GL", "Cairo", "file formats", "CLI"}},
    {"figures", {"core/", "analysis/", "figures/"}, {"GL", "file formats", "CLI"}},
    {"render", {"core/", "the model", "analysis/", "render/"}, {"Cairo", "file formats", "CLI"}},
    {"io",
     {"core/", "the model", "dem/contact.hpp", "analysis/", "render/config.hpp", "io/"},
     {"GL", "Cairo", "CLI"}},
    {"app", {"everything"}, {}},
};

const ModuleRule& ruleFor(const std::string& module) {
  for (const ModuleRule& r : kRules)
    if (r.module == module) return r;
  throw std::runtime_error("no rule for module " + module);
}

bool startsWith(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

// Why `line` (an #include line in `module`) breaks the rule; "" if it does not.
std::string violation(const std::string& module, const std::string& line) {
  static const std::regex include(R"(^\s*#\s*include\s*([<"])([^>"]+)[>"])");
  std::smatch m;
  if (!std::regex_search(line, m, include)) return "";
  const bool quoted = m[1] == "\"";
  const std::string path = m[2];
  const ModuleRule& rule = ruleFor(module);
  const bool everything = rule.may_include == std::vector<std::string>{"everything"};
  if (startsWith(path, "panflow/")) {
    if (everything) return "";
    const std::string inside = path.substr(std::string("panflow/").size());
    for (const std::string& allowed : rule.may_include) {
      if (allowed == "the model") {
        if (std::find(kModel.begin(), kModel.end(), inside) != kModel.end()) return "";
      } else if (allowed.back() == '/' ? startsWith(inside, allowed) : inside == allowed) {
        return "";
      }
    }
    return module + " may not include " + path;
  }
  // A relative path reaches into another module's sources.
  if (quoted && !everything && path.find("..") != std::string::npos)
    return module + " may not reach into another folder: " + path;
  for (const std::string& group : rule.never)
    for (const std::string& prefix : kForeignGroups.at(group))
      if (prefix.size() > 2 && prefix.substr(prefix.size() - 2) == ".h" ? path == prefix
                                                                        : startsWith(path, prefix))
        return module + " never includes " + group + ": " + path;
  return "";
}

struct Offence {
  std::string where, why;
};

std::vector<Offence> offences(const ModuleRule& rule) {
  std::vector<Offence> found;
  for (const fs::path& root : {fs::path(PANFLOW_SOURCE_DIR) / "src" / rule.module,
                               fs::path(PANFLOW_SOURCE_DIR) / "include/panflow" / rule.module}) {
    if (!fs::is_directory(root)) continue;
    for (const auto& entry : fs::recursive_directory_iterator(root)) {
      const std::string ext = entry.path().extension().string();
      if (ext != ".cpp" && ext != ".hpp" && ext != ".in") continue;
      std::ifstream in(entry.path());
      std::string line;
      for (int number = 1; std::getline(in, line); ++number) {
        const std::string why = violation(rule.module, line);
        if (!why.empty())
          found.push_back({entry.path().string() + ":" + std::to_string(number), why});
      }
    }
  }
  return found;
}

std::string readFile(const fs::path& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> splitCells(const std::string& row) {
  std::vector<std::string> cells;
  std::string cell;
  for (std::size_t i = 1; i < row.size(); ++i) {
    if (row[i] == '|') {
      cells.push_back(cell);
      cell.clear();
    } else {
      cell += row[i];
    }
  }
  for (std::string& c : cells) {
    c.erase(0, c.find_first_not_of(' '));
    c.erase(c.find_last_not_of(' ') + 1);
  }
  return cells;
}

// "`core/`, the model, `io/`" -> {"core/", "the model", "io/"}.
std::set<std::string> listItems(const std::string& cell) {
  std::set<std::string> items;
  std::stringstream s(cell);
  std::string item;
  while (std::getline(s, item, ',')) {
    item.erase(0, item.find_first_not_of(' '));
    item.erase(item.find_last_not_of(' ') + 1);
    item.erase(std::remove(item.begin(), item.end(), '`'), item.end());
    if (!item.empty()) items.insert(item);
  }
  return items;
}

// The rows of a Markdown table whose first cell is a backticked module name.
std::map<std::string, std::vector<std::string>> moduleRows(const std::string& text) {
  std::map<std::string, std::vector<std::string>> rows;
  std::stringstream s(text);
  std::string line;
  while (std::getline(s, line)) {
    if (line.rfind("| `", 0) != 0) continue;
    const std::vector<std::string> cells = splitCells(line);
    if (cells.empty()) continue;
    std::string name = cells[0];
    name.erase(std::remove(name.begin(), name.end(), '`'), name.end());
    rows[name] = cells;
  }
  return rows;
}

TEST(ModuleRules, EveryModuleIncludesOnlyWhatTheArchitecturePageAllows) {
  for (const ModuleRule& rule : kRules) {
    std::string report;
    for (const Offence& o : offences(rule)) report += o.where + ": " + o.why + "\n";
    EXPECT_TRUE(report.empty()) << report;
  }
}

TEST(ModuleRules, TheCheckRefusesWhatThePageForbids) {
  // The check itself: each forbidden include is caught, each allowed one passes.
  EXPECT_NE(violation("sim", "#include \"panflow/io/scene.hpp\""), "");
  EXPECT_NE(violation("sim", "#include \"panflow/render/renderer.hpp\""), "");
  EXPECT_NE(violation("dem", "#include \"panflow/figures/figure.hpp\""), "");
  EXPECT_NE(violation("dem", "#include <GL/glcorearb.h>"), "");
  EXPECT_NE(violation("dem", "#include \"panflow/sim/engine.hpp\""), "");
  EXPECT_EQ(violation("dem", "#include \"panflow/sim/cell_grid.hpp\""), "");
  EXPECT_NE(violation("sim", "#include <GL/osmesa.h>"), "");
  EXPECT_NE(violation("sim", "#include \"../app/command.hpp\""), "");
  EXPECT_NE(violation("render", "#include \"panflow/sim/engine.hpp\""), "");
  EXPECT_NE(violation("render", "#include \"panflow/dem/engine.hpp\""), "");
  EXPECT_NE(violation("render", "#include \"panflow/io/png.hpp\""), "");
  EXPECT_NE(violation("figures", "#include <GL/glcorearb.h>"), "");
  EXPECT_NE(violation("figures", "#include \"panflow/render/config.hpp\""), "");
  EXPECT_NE(violation("analysis", "#include <toml++/toml.hpp>"), "");
  EXPECT_NE(violation("io", "#include \"panflow/render/renderer.hpp\""), "");
  EXPECT_EQ(violation("render", "#include \"panflow/sim/frame.hpp\""), "");
  EXPECT_EQ(violation("render", "#include <GL/glcorearb.h>"), "");
  EXPECT_EQ(violation("figures", "#include <cairo-svg.h>"), "");
  EXPECT_EQ(violation("dem", "#include \"panflow/sim/params.hpp\""), "");
  EXPECT_EQ(violation("io", "#include \"panflow/dem/contact.hpp\""), "");
  EXPECT_EQ(violation("app", "#include \"panflow/sim/engine.hpp\""), "");
  EXPECT_EQ(violation("sim", "// #include is mentioned in a comment"), "");
  EXPECT_NE(violation("analysis", "#include <png.h>"), "");
  EXPECT_EQ(violation("analysis", "#include \"png.hpp\""), "");
}

TEST(ModuleRules, EveryModuleFolderHasARule) {
  for (const char* top : {"src", "include/panflow"})
    for (const auto& entry : fs::directory_iterator(fs::path(PANFLOW_SOURCE_DIR) / top))
      if (entry.is_directory()) {
        const std::string name = entry.path().filename().string();
        EXPECT_NO_THROW(ruleFor(name)) << top << "/" << name << " has no rule";
      }
}

TEST(ModuleRules, ThePageAndTheReadmeListTheSameModulesAsTheTable) {
  const auto page = moduleRows(readFile(fs::path(PANFLOW_SOURCE_DIR) / "docs/architecture.md"));
  const auto readme = moduleRows(readFile(fs::path(PANFLOW_SOURCE_DIR) / "README.md"));
  EXPECT_EQ(page.size(), kRules.size());
  for (const ModuleRule& rule : kRules) {
    EXPECT_TRUE(readme.count(rule.module)) << "README's module table lacks " << rule.module;
    ASSERT_TRUE(page.count(rule.module)) << "docs/architecture.md lacks " << rule.module;
    const std::vector<std::string>& cells = page.at(rule.module);
    ASSERT_EQ(cells.size(), 5u) << rule.module;
    EXPECT_EQ(listItems(cells[3]),
              std::set<std::string>(rule.may_include.begin(), rule.may_include.end()))
        << rule.module << ": 'may include' differs between the page and the test";
    EXPECT_EQ(listItems(cells[4]), std::set<std::string>(rule.never.begin(), rule.never.end()))
        << rule.module << ": 'never' differs between the page and the test";
  }
}

}  // namespace

// `panflow report` on folders made by hand: what it refuses, and that text
// from the folder's files reaches the page escaped.
#include <gtest/gtest.h>

#include <fstream>
#include <regex>

#include "cli_helpers.hpp"
#include "panflow/io/png.hpp"
#include "panflow/io/sweep_io.hpp"

using namespace cli_test;

namespace {

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

}  // namespace

TEST(Report, RefusesAFolderThatIsNeitherARunNorASweep) {
  const fs::path dir = freshDir("report_empty");
  fs::create_directories(dir);
  const Result r = run(std::string(PANFLOW_BINARY) + " report " + dir.string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find(dir.string()), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("sweep.csv"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("summary.toml"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir / "index.html"));
  const Result missing = run(std::string(PANFLOW_BINARY) + " report " + (dir / "nope").string());
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.output.find("not a folder"), std::string::npos) << missing.output;
}

TEST(Report, ASweepFolderWithAMissingPointNamesItsFile) {
  const fs::path dir = freshDir("report_sweep_missing");
  write(dir / ".panflow-output", "panflow output folder\n");
  write(dir / "sweep.csv",
        "# panflow test\n# units: frequency=Hz, alpha_deg=deg\nfrequency,alpha_deg,status\n"
        "25,144,completed\n");
  const Result r = run(std::string(PANFLOW_BINARY) + " report " + dir.string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find((dir / "points" / "f25_a144.toml").string()), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir / "index.html"));
}

TEST(Report, TextFromTheFolderIsEscapedAndLinksStayInside) {
  const fs::path dir = freshDir("report_escape");
  write(dir / ".panflow-output", "panflow output folder\n");
  write(dir / "summary.toml",
        "# panflow run summary (x)\nstatus = \"failed\"\n"
        "failure = \"[overlap] <b>bold</b> & more\"\n"
        "\n[classification]\nregime = \"<i>heap</i>\"\n"
        "\n[provenance]\nversion = \"0.1.0\"\n"
        "command = \"panflow run --set 'a=</code><script>alert(1)</script>'\"  # <!-- x -->\n");
  write(dir / "scene.resolved.toml", "name = \"</pre><img src=x onerror=alert(2)>\"\n");
  const Result r = run(std::string(PANFLOW_BINARY) + " report -q " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string html = slurp(dir / "index.html");
  EXPECT_EQ(html.find("<script>alert"), std::string::npos);
  EXPECT_EQ(html.find("<img src=x"), std::string::npos);
  EXPECT_EQ(html.find("<b>bold"), std::string::npos);
  EXPECT_EQ(html.find("<i>heap"), std::string::npos);
  EXPECT_EQ(html.find("<!-- x"), std::string::npos);
  EXPECT_NE(html.find("&lt;/code&gt;&lt;script&gt;alert(1)&lt;/script&gt;"), std::string::npos);
  EXPECT_NE(html.find("&lt;/pre&gt;&lt;img src=x onerror=alert(2)&gt;"), std::string::npos);
  EXPECT_NE(html.find("[overlap] &lt;b&gt;bold&lt;/b&gt; &amp; more"), std::string::npos);
  // The page's own script only.
  std::size_t scripts = 0;
  for (std::size_t at = 0; (at = html.find("<script", at)) != std::string::npos; ++at) ++scripts;
  EXPECT_EQ(scripts, 1u);
  // Every link is relative and names a file in the folder.
  const std::regex link("\\s(?:href|src|poster)=\"([^\"]*)\"");
  int links = 0;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), link); it != std::sregex_iterator();
       ++it, ++links) {
    const std::string target = (*it)[1];
    EXPECT_EQ(target.find(':'), std::string::npos) << target;
    EXPECT_NE(target.rfind('/', 0), 0u) << target;
    EXPECT_EQ(target.find(".."), std::string::npos) << target;
    EXPECT_TRUE(fs::exists(dir / target)) << target;
  }
  EXPECT_GE(links, 2);  // summary.toml, scene.resolved.toml
}

TEST(Report, ASweepPageCarriesItsPointsTextOnlyAsEscapedData) {
  const fs::path dir = freshDir("report_sweep_escape");
  write(dir / ".panflow-output", "panflow output folder\n");
  fs::create_directories(dir / "points");
  std::vector<panflow::analysis::StatePointResult> points;
  for (double alpha : {0.0, 144.0}) {
    panflow::analysis::StatePointResult p;
    p.frequency = 25, p.alpha_deg = alpha;
    p.regime = panflow::analysis::Regime::Heap;
    p.tangential = panflow::analysis::Tangential::With;
    p.radial = panflow::analysis::Radial::None;
    p.confidence = 4, p.periods = 12;
    p.omega_t = 1.5, p.omega_t_se = 0.1, p.omega_r = 0.01, p.omega_r_se = 0.02;
    p.reason = "</script><script>alert(1)</script> & <b>";
    points.push_back(p);
    panflow::io::writeStatePointResult(
        (dir / "points" / (panflow::io::statePointStem(25, alpha) + ".toml")).string(), p, 1);
  }
  panflow::io::writeSweepCsv((dir / "sweep.csv").string(), points);
  const Result r = run(std::string(PANFLOW_BINARY) + " report -q " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string html = slurp(dir / "index.html");
  // Two script elements (the points' data and the code), each closed once:
  // the reason cannot end one and start another.
  std::size_t closes = 0;
  for (std::size_t at = 0; (at = html.find("</script>", at)) != std::string::npos; ++at) ++closes;
  EXPECT_EQ(closes, 2u);
  EXPECT_EQ(html.find("<script>alert"), std::string::npos);
  EXPECT_EQ(html.find("<b>"), std::string::npos);
  // The data holds the reason with its markup characters as \u escapes.
  EXPECT_NE(html.find("\\u003c/script\\u003e\\u003cscript\\u003ealert(1)"), std::string::npos);
  // One cell per point in the inline phase diagram.
  std::size_t cells = 0;
  for (std::size_t at = 0; (at = html.find("<rect class=\"cell\"", at)) != std::string::npos; ++at)
    ++cells;
  EXPECT_EQ(cells, points.size());
}

TEST(Report, ARunPageShowsTheFieldFiguresThatExist) {
  const fs::path dir = freshDir("report_fields");
  write(dir / ".panflow-output", "panflow output folder\n");
  write(dir / "summary.toml", "status = \"completed\"\n");
  panflow::io::writePng((dir / "velocity-bottom.png").string(),
                        panflow::Image(8, 6, panflow::Rgba{10, 20, 30, 255}));
  write(dir / "velocity-bottom.csv", "x,y\n");
  panflow::io::writePng((dir / "slice.png").string(),
                        panflow::Image(8, 6, panflow::Rgba{10, 20, 30, 255}));
  const Result r = run(std::string(PANFLOW_BINARY) + " report -q " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const std::string html = slurp(dir / "index.html");
  EXPECT_NE(html.find("<img src=\"velocity-bottom.png\""), std::string::npos);
  EXPECT_NE(html.find("href=\"velocity-bottom.csv\""), std::string::npos);
  EXPECT_NE(html.find("<img src=\"slice.png\""), std::string::npos);
  EXPECT_EQ(html.find("slice.csv"), std::string::npos);  // not there: not linked
  EXPECT_EQ(html.find("pressure.png"), std::string::npos);
  EXPECT_EQ(html.find("movie.mp4"), std::string::npos);
}

// The report pages in a real browser: a tiny sweep (2 x 2, with clips) and
// a tiny run write their index.html; headless Chromium loads each from
// file:// and the test reads the DOM after the page's script ran (cells,
// the point a URL fragment selects, clicks, arrow keys, no script errors)
// and checks a screenshot. The clips are decoded and compared with the
// thumbnails.
#include <gtest/gtest.h>
#include <toml++/toml.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <optional>
#include <regex>
#include <set>

#include "cli_helpers.hpp"
#include "panflow/analysis/state_point.hpp"
#include "panflow/figures/sweep_figures.hpp"
#include "panflow/io/csv.hpp"
#include "panflow/io/png.hpp"
#include "panflow/io/sweep_io.hpp"
#include "panflow/io/video.hpp"

using namespace cli_test;

namespace {

// ---------------------------------------------------------------- the browser

std::string chromium() {
  for (const char* p : {"/usr/bin/chromium", "/usr/bin/chromium-browser"})
    if (fs::exists(p)) return p;
  return "";
}

struct Browser {
  std::string dom;      // --dump-dom: the DOM after the scripts ran
  std::string console;  // the browser's log lines about the page's console
  int status = -1;
};

// As root (CI containers) Chromium needs --no-sandbox; a profile of its own
// keeps parallel tests apart.
std::string browserFlags(const fs::path& profile) {
  return " --headless --no-sandbox --disable-gpu --no-first-run --no-default-browser-check "
         "--disable-extensions --mute-audio --hide-scrollbars --user-data-dir=" +
         profile.string();
}

Browser loadPage(const fs::path& profile, const std::string& url) {
  const fs::path log = profile.string() + ".log";
  const Result r = run(chromium() + browserFlags(profile) +
                       " --enable-logging=stderr --v=0 --dump-dom '" + url + "' 2>" + log.string());
  Browser b;
  b.status = r.status;
  b.dom = r.output;
  std::istringstream in(slurp(log));
  for (std::string line; std::getline(in, line);)
    if (line.find(":CONSOLE") != std::string::npos || line.find("Uncaught") != std::string::npos)
      b.console += line + "\n";
  return b;
}

// ---------------------------------------------------------------- reading the DOM

std::string decodeEntities(std::string s) {
  const std::pair<const char*, const char*> entities[] = {{"&lt;", "<"},        {"&gt;", ">"},
                                                          {"&quot;", "\""},     {"&#39;", "'"},
                                                          {"&nbsp;", "\u00a0"}, {"&amp;", "&"}};
  for (const auto& [from, to] : entities) {
    std::string out;
    std::size_t at = 0, next;
    while ((next = s.find(from, at)) != std::string::npos) {
      out.append(s, at, next - at);
      out += to;
      at = next + std::strlen(from);
    }
    s = out + s.substr(at);
  }
  return s;
}

// The start tag of the element with this id ("" if none).
std::string tagOf(const std::string& dom, const std::string& id) {
  const std::size_t at = dom.find(" id=\"" + id + "\"");
  if (at == std::string::npos) return "";
  const std::size_t open = dom.rfind('<', at);
  return dom.substr(open, dom.find('>', at) - open + 1);
}

std::optional<std::string> attribute(const std::string& tag, const std::string& name) {
  const std::regex re("\\s" + name + "=\"([^\"]*)\"");
  std::smatch m;
  if (!std::regex_search(tag, m, re)) return std::nullopt;
  return decodeEntities(m[1]);
}

// The text of the element with this id up to its first child element.
std::string textOf(const std::string& dom, const std::string& id) {
  const std::size_t at = dom.find(" id=\"" + id + "\"");
  if (at == std::string::npos) return "";
  const std::size_t start = dom.find('>', at) + 1;
  return decodeEntities(dom.substr(start, dom.find('<', start) - start));
}

// Start tags of every element whose class list holds `cls`.
std::vector<std::string> tagsWithClass(const std::string& dom, const std::string& element,
                                       const std::string& cls) {
  std::vector<std::string> out;
  const std::regex re("<" + element + "\\b[^>]*\\sclass=\"([^\"]*)\"[^>]*>");
  for (auto it = std::sregex_iterator(dom.begin(), dom.end(), re); it != std::sregex_iterator();
       ++it) {
    std::istringstream classes((*it)[1].str());
    for (std::string c; classes >> c;)
      if (c == cls) {
        out.push_back(it->str());
        break;
      }
  }
  return out;
}

// ---------------------------------------------------------------- sweep.csv by column name

std::vector<std::map<std::string, std::string>> readSweepCsv(const fs::path& path) {
  std::istringstream in(csvTable(path));
  std::vector<std::string> header;
  std::vector<std::map<std::string, std::string>> rows;
  for (std::string line; std::getline(in, line);) {
    if (line.empty()) continue;
    const std::vector<std::string> cells = panflow::io::splitCsvLine(line);
    if (header.empty()) {
      header = cells;
      continue;
    }
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < header.size() && i < cells.size(); ++i) row[header[i]] = cells[i];
    rows.push_back(row);
  }
  return rows;
}

double number(const std::string& s) {
  return std::strtod(s.c_str(), nullptr);
}

// Every link and media source of the page is relative and names a file in
// its folder (the page opens anywhere the folder is copied).
void checkLinksInside(const fs::path& page) {
  const std::string html = slurp(page);
  const std::regex link("\\s(?:href|src|poster)=\"([^\"]*)\"");
  int n = 0;
  for (auto it = std::sregex_iterator(html.begin(), html.end(), link); it != std::sregex_iterator();
       ++it, ++n) {
    const std::string target = decodeEntities((*it)[1]);
    EXPECT_EQ(target.find(':'), std::string::npos) << target;
    EXPECT_NE(target.rfind('/', 0), 0u) << target;
    EXPECT_EQ(target.find(".."), std::string::npos) << target;
    EXPECT_TRUE(fs::exists(page.parent_path() / target)) << target;
  }
  EXPECT_GE(n, 3) << page;
}

// A copy of the page in the same folder (so its relative links hold) with
// `script` run after the page's own: the test's way of pressing keys and
// clicking, which --dump-dom cannot.
fs::path pageWithScript(const fs::path& page, const std::string& name, const std::string& script) {
  std::string html = slurp(page);
  const std::size_t end = html.rfind("</body>");
  html.insert(end, "<script>\n" + script + "\n</script>\n");
  const fs::path out = page.parent_path() / name;
  std::ofstream(out) << html;
  return out;
}

// The folders, each made once per process (a sweep takes most of the time,
// so its checks share one test).
fs::path root() {
  static const fs::path r = freshDir("report_browser");
  return r;
}

fs::path profile(const std::string& name) {
  return root() / ("profile-" + name);
}

void makeSweep(const fs::path& dir) {
  const Result r = run(std::string(PANFLOW_BINARY) + " sweep " + tinySweepArgs() +
                       " -j 2 --movies --report --out " + dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
}

void makeRun(const fs::path& dir) {
  const Result r = run(std::string(PANFLOW_BINARY) +
                       " run --set physics.particles=300 --set 'physics.pan_radius=\"6 sigma\"' "
                       "--duration 1 --set render.length=0.1 --set render.width=320 --set "
                       "render.height=240 --report -q --out " +
                       dir.string());
  ASSERT_EQ(r.status, 0) << r.output;
}

void checkFragments(const fs::path& sweep) {
  const fs::path page = sweep / "index.html";
  ASSERT_TRUE(fs::exists(page));
  checkLinksInside(page);
  const auto rows = readSweepCsv(sweep / "sweep.csv");
  ASSERT_EQ(rows.size(), 4u);

  // Two points on a diagonal of the grid as the fragment: the panel shows
  // that point's values.
  for (const auto& row : {rows.front(), rows.back()}) {
    const std::string f = row.at("frequency"), alpha = row.at("alpha_deg");
    const Browser b =
        loadPage(profile("fragment"), "file://" + page.string() + "#f=" + f + "&alpha=" + alpha);
    ASSERT_EQ(b.status, 0);
    const std::string body = b.dom.substr(b.dom.find("<body"), 400);
    EXPECT_NE(body.find("data-ready=\"1\""), std::string::npos) << "the script did not finish";
    EXPECT_NE(body.find("data-errors=\"0\""), std::string::npos) << textOf(b.dom, "script-errors");
    EXPECT_EQ(b.console, "") << "console output: " << b.console;

    const auto cells = tagsWithClass(b.dom, "rect", "cell");
    ASSERT_EQ(cells.size(), rows.size()) << "one cell per point of sweep.csv";
    std::set<std::pair<double, double>> cell_points;
    for (const std::string& c : cells)
      cell_points.insert({number(*attribute(c, "data-f")), number(*attribute(c, "data-alpha"))});
    for (const auto& r : rows)
      EXPECT_TRUE(cell_points.count({number(r.at("frequency")), number(r.at("alpha_deg"))}))
          << "no cell for f=" << r.at("frequency") << " alpha=" << r.at("alpha_deg");

    const auto selected = tagsWithClass(b.dom, "rect", "selected");
    ASSERT_EQ(selected.size(), 1u) << "#f=" << f << "&alpha=" << alpha;
    EXPECT_EQ(number(*attribute(selected[0], "data-f")), number(f));
    EXPECT_EQ(number(*attribute(selected[0], "data-alpha")), number(alpha));

    // The details panel: exact values in data-value, equal to the CSV's.
    for (const char* measure : {"omega_t", "omega_r", "confidence"}) {
      const std::string tag = tagOf(b.dom, std::string("d-") + measure);
      ASSERT_TRUE(attribute(tag, "data-value")) << measure;
      EXPECT_EQ(number(*attribute(tag, "data-value")), number(row.at(measure))) << measure;
      // The shown value is the same number to 4 digits.
      const double shown = number(textOf(b.dom, std::string("d-") + measure));
      EXPECT_NEAR(shown, number(row.at(measure)), 1e-3 * std::abs(number(row.at(measure))) + 1e-12)
          << measure;
    }
    EXPECT_EQ(number(*attribute(tagOf(b.dom, "d-omega_t"), "data-se")),
              number(row.at("omega_t_se")));
    EXPECT_EQ(number(*attribute(tagOf(b.dom, "d-omega_r"), "data-se")),
              number(row.at("omega_r_se")));
    EXPECT_EQ(textOf(b.dom, "d-regime"), row.at("regime"));
    EXPECT_EQ(textOf(b.dom, "d-tangential"), row.at("tangential"));
    EXPECT_EQ(textOf(b.dom, "d-radial"), row.at("radial"));
    EXPECT_EQ(textOf(b.dom, "d-periods"), row.at("periods"));
    const std::string stem = panflow::io::statePointStem(number(f), number(alpha));
    const auto stored =
        panflow::io::readStatePointResult((sweep / "points" / (stem + ".toml")).string());
    ASSERT_TRUE(stored);
    EXPECT_EQ(textOf(b.dom, "d-reason"), stored->result.reason);
    EXPECT_EQ(attribute(tagOf(b.dom, "d-poster"), "src").value_or(""),
              "points/" + stem + "/thumbnail.png");
    EXPECT_EQ(attribute(tagOf(b.dom, "d-clip"), "src").value_or(""),
              "points/" + stem + "/clip.mp4");
    // Every link of the panel names a file in the folder.
    const std::size_t links = b.dom.find("id=\"d-links\"");
    const std::string list = b.dom.substr(links, b.dom.find("</ul>", links) - links);
    int n = 0;
    const std::regex href("href=\"([^\"]+)\"");
    for (auto it = std::sregex_iterator(list.begin(), list.end(), href);
         it != std::sregex_iterator(); ++it, ++n)
      EXPECT_TRUE(fs::exists(sweep / decodeEntities((*it)[1]))) << (*it)[1];
    EXPECT_GE(n, 5);
  }

  // No fragment: nothing selected, the panel says so.
  const Browser plain = loadPage(profile("fragment"), "file://" + page.string());
  EXPECT_TRUE(tagsWithClass(plain.dom, "rect", "selected").empty());
  EXPECT_EQ(textOf(plain.dom, "d-title"), "No point selected");
}

void checkClickAndKeys(const fs::path& sweep) {
  const fs::path page = sweep / "index.html";
  // Click the cell of (f index 0, alpha index 1), then press ArrowUp (to f
  // index 1) and ArrowLeft (alpha index 0); record what each step selected.
  const fs::path test_page = pageWithScript(page, "test-keys.html", R"js(
    var log = [];
    function note() {
      var cell = document.querySelector('rect.cell.selected');
      log.push(cell.getAttribute('data-fi') + ',' + cell.getAttribute('data-ai') + ' ' + location.hash);
    }
    document.getElementById('pd-cell-0-1').dispatchEvent(new MouseEvent('click', {bubbles: true}));
    note();
    document.dispatchEvent(new KeyboardEvent('keydown', {key: 'ArrowUp', bubbles: true}));
    note();
    document.dispatchEvent(new KeyboardEvent('keydown', {key: 'ArrowLeft', bubbles: true}));
    note();
    document.dispatchEvent(new KeyboardEvent('keydown', {key: 'ArrowLeft', bubbles: true}));
    note();  // the grid's edge: stays
    document.querySelector('#d-links a').focus();
    document.dispatchEvent(new KeyboardEvent('keydown', {key: 'ArrowRight', bubbles: true}));
    note();  // a link has the focus: the key is not the grid's
    var out = document.createElement('pre');
    out.id = 'test-log';
    out.textContent = log.join('|');
    document.body.appendChild(out);
  )js");
  const Browser b = loadPage(profile("keys"), "file://" + test_page.string());
  ASSERT_EQ(b.status, 0);
  EXPECT_EQ(b.console, "");
  const std::string log = textOf(b.dom, "test-log");
  // Grid of tinySweepArgs: f 10, 25 (index 0, 1), alpha 0, 144 (index 0, 1).
  EXPECT_EQ(log,
            "0,1 #f=10&alpha=144|1,1 #f=25&alpha=144|1,0 #f=25&alpha=0|1,0 #f=25&alpha=0|"
            "1,0 #f=25&alpha=0")
      << log;
  // The details follow the last selection (f = 25, alpha = 0).
  const auto rows = readSweepCsv(sweep / "sweep.csv");
  for (const auto& row : rows)
    if (number(row.at("frequency")) == 25 && number(row.at("alpha_deg")) == 0) {
      EXPECT_EQ(number(*attribute(tagOf(b.dom, "d-omega_t"), "data-value")),
                number(row.at("omega_t")));
    }
}

void checkScreenshot(const fs::path& sweep) {
  const fs::path page = sweep / "index.html";
  const fs::path shot = root() / "sweep.png";
  fs::remove(shot);
  const Result r = run(chromium() + browserFlags(profile("shot")) +
                       " --window-size=1200,900 --screenshot=" + shot.string() + " 'file://" +
                       page.string() + "#f=25&alpha=144'");
  ASSERT_EQ(r.status, 0) << r.output;
  const panflow::Image img = panflow::io::readPng(shot.string());
  EXPECT_EQ(img.width, 1200);
  EXPECT_EQ(img.height, 900);
  // Non-blank: of 6 x 6 tiles, most of the upper half's hold more than the
  // page's background (text, figures, the thumbnail).
  const int tiles = 6;
  int busy = 0;
  for (int ty = 0; ty < tiles / 2; ++ty)
    for (int tx = 0; tx < tiles; ++tx) {
      std::set<std::uint32_t> colours;
      for (int y = ty * img.height / tiles; y < (ty + 1) * img.height / tiles; y += 2)
        for (int x = tx * img.width / tiles; x < (tx + 1) * img.width / tiles; x += 2) {
          const panflow::Rgba c = img.at(x, y);
          colours.insert(std::uint32_t(c.r) << 16 | std::uint32_t(c.g) << 8 | c.b);
        }
      if (colours.size() > 8) ++busy;
    }
  EXPECT_GE(busy, tiles) << "tiles with content in the upper half";
  // The phase diagram drew: its regime fills are on screen, each over an area.
  std::vector<panflow::analysis::StatePointResult> points;
  for (const auto& row : readSweepCsv(sweep / "sweep.csv"))
    points.push_back(panflow::io::readStatePointResult(
                         (sweep / "points" /
                          (panflow::io::statePointStem(number(row.at("frequency")),
                                                       number(row.at("alpha_deg"))) +
                           ".toml"))
                             .string())
                         ->result);
  // The selected point (f = 25, alpha = 144) is tinted by the page's
  // highlight, rgba(31, 78, 153, 0.12) over its fill.
  std::set<std::uint32_t> colours;
  for (const auto& p : points) {
    panflow::Rgba c = panflow::figures::regimeFill(panflow::figures::regimeClass(p));
    if (p.frequency == 25 && p.alpha_deg == 144) {
      auto over = [](int base, int tint) {
        return static_cast<std::uint8_t>(std::lround(0.88 * base + 0.12 * tint));
      };
      c = {over(c.r, 31), over(c.g, 78), over(c.b, 153), 255};
    }
    colours.insert(std::uint32_t(c.r) << 16 | std::uint32_t(c.g) << 8 | c.b);
  }
  for (const std::uint32_t colour : colours) {
    long n = 0;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < img.width; ++x) {
        const panflow::Rgba c = img.at(x, y);
        const int dr = std::abs(int(c.r) - int(colour >> 16)),
                  dg = std::abs(int(c.g) - int((colour >> 8) & 255)),
                  db = std::abs(int(c.b) - int(colour & 255));
        if (dr <= 4 && dg <= 4 && db <= 4) ++n;
      }
    // A cell of the 2 x 2 grid covers some 25 000 pixels of the screenshot
    // (hatching, for a borderline call, takes part of it).
    EXPECT_GT(n, 2000) << "colour " << std::hex << colour << " barely on screen";
  }
}

void checkClips(const fs::path& sweep) {
  for (const auto& row : readSweepCsv(sweep / "sweep.csv")) {
    const double f = number(row.at("frequency"));
    const fs::path dir =
        sweep / "points" / panflow::io::statePointStem(f, number(row.at("alpha_deg")));
    const std::string clip = (dir / "clip.mp4").string();
    panflow::io::VideoDecoder video(clip);
    EXPECT_EQ(video.codec(), "h264");
    EXPECT_EQ(video.pixelFormat(), "yuv420p");
    EXPECT_EQ(video.width() % 2, 0);
    EXPECT_EQ(video.height() % 2, 0);
    // One frame per pan period from the end of the transient (0.5 s of the
    // 1 s drive) to the end: drive times m / f for m = ceil(0.5 f) .. f.
    const long expected = static_cast<long>(std::floor(f + 1e-9) - std::ceil(0.5 * f - 1e-9)) + 1;
    panflow::Image frame, last;
    long frames = 0;
    while (video.read(frame)) last = frame, ++frames;
    EXPECT_EQ(frames, expected) << clip;
    // The last frame is the thumbnail's instant (pan phase 0 at the end of
    // the averaging), so it looks like the thumbnail up to H.264's loss.
    const panflow::Image thumb = panflow::io::readPng((dir / "thumbnail.png").string());
    ASSERT_GE(last.width, thumb.width);
    ASSERT_GE(last.height, thumb.height);
    double diff = 0;
    for (int y = 0; y < thumb.height; ++y)
      for (int x = 0; x < thumb.width; ++x) {
        const panflow::Rgba a = thumb.at(x, y), b = last.at(x, y);
        diff += std::abs(a.r - b.r) + std::abs(a.g - b.g) + std::abs(a.b - b.b);
      }
    EXPECT_LT(diff / (3.0 * thumb.width * thumb.height), 8.0) << clip;
    // Web playback: the index (moov) comes before the media data (mdat).
    const std::string bytes = slurp(clip);
    const std::size_t moov = bytes.find("moov"), mdat = bytes.find("mdat");
    ASSERT_NE(moov, std::string::npos);
    ASSERT_NE(mdat, std::string::npos);
    EXPECT_LT(moov, mdat) << clip << ": not faststart";
  }
}

void checkRunPage(const fs::path& dir) {
  const fs::path page = dir / "index.html";
  ASSERT_TRUE(fs::exists(page));
  checkLinksInside(page);
  const Browser b = loadPage(profile("run"), "file://" + page.string());
  ASSERT_EQ(b.status, 0);
  EXPECT_EQ(b.console, "");
  const std::string body = b.dom.substr(b.dom.find("<body"), 300);
  EXPECT_NE(body.find("data-ready=\"1\""), std::string::npos);
  EXPECT_NE(body.find("data-errors=\"0\""), std::string::npos);
  EXPECT_EQ(attribute(tagOf(b.dom, "movie"), "src").value_or(""), "movie.mp4");
  EXPECT_EQ(attribute(tagOf(b.dom, "poster"), "src").value_or(""), "poster.png");
  EXPECT_FALSE(tagOf(b.dom, "measures-plot").empty()) << "no measures plot";
  // The measures plot has paths (its lines), inline.
  const std::size_t plot = b.dom.find("id=\"measures-plot\"");
  EXPECT_NE(b.dom.find("<path", plot), std::string::npos);

  const toml::table summary = toml::parse_file((dir / "summary.toml").string());
  EXPECT_EQ(textOf(b.dom, "status"), summary["status"].value_or(std::string()));
  EXPECT_EQ(textOf(b.dom, "regime"), summary["classification"]["regime"].value_or(std::string()));
  EXPECT_EQ(textOf(b.dom, "p-version"), summary["provenance"]["version"].value_or(std::string()));
  // The command line holds quotes and '<'-free shell text: shown as written.
  const std::size_t cmd = b.dom.find("id=\"p-command\"");
  const std::size_t code = b.dom.find("<code>", cmd) + 6;
  EXPECT_EQ(decodeEntities(b.dom.substr(code, b.dom.find("</code>", code) - code)),
            summary["provenance"]["command"].value_or(std::string()));
  EXPECT_EQ(textOf(b.dom, "scene-text"), slurp(dir / "scene.resolved.toml"));
  // The summary table: a row per value, e.g. the events with their number.
  const std::string events = std::to_string(summary["events"].value_or<int64_t>(-1));
  EXPECT_NE(b.dom.find("<th>events</th><td>" + events + "</td>"), std::string::npos);
}

}  // namespace

TEST(ReportBrowser, SweepPageCellsFragmentClicksKeysScreenshotAndClips) {
  ASSERT_FALSE(chromium().empty()) << "chromium is not installed (scripts/setup installs it)";
  const fs::path sweep = root() / "sweep";
  makeSweep(sweep);
  if (HasFatalFailure()) return;
  {
    SCOPED_TRACE("fragment");
    checkFragments(sweep);
  }
  {
    SCOPED_TRACE("click and keys");
    checkClickAndKeys(sweep);
  }
  {
    SCOPED_TRACE("screenshot");
    checkScreenshot(sweep);
  }
  {
    SCOPED_TRACE("clips");
    checkClips(sweep);
  }
}

TEST(ReportBrowser, RunPageShowsMovieMeasuresSummarySceneAndProvenance) {
  ASSERT_FALSE(chromium().empty()) << "chromium is not installed (scripts/setup installs it)";
  const fs::path dir = root() / "run";
  makeRun(dir);
  if (HasFatalFailure()) return;
  checkRunPage(dir);
}

// The static report page of a run or a sweep (report.hpp).
#include "report.hpp"

#include <cmath>
#include <cstdio>
#include <fstream>
#include <optional>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "panflow/core/error.hpp"
#include "panflow/core/markup.hpp"
#include "panflow/core/version.hpp"
#include "panflow/figures/inline_svg.hpp"
#include "panflow/figures/run_figures.hpp"
#include "panflow/figures/sweep_figures.hpp"
#include "panflow/io/atomic_file.hpp"
#include "panflow/io/csv.hpp"
#include "panflow/io/scene.hpp"
#include "panflow/io/sweep_io.hpp"
#include "report_page.hpp"
#include "simulate.hpp"

namespace panflow::app {

namespace fs = std::filesystem;
using analysis::StatePointResult;

namespace {

std::string readText(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string() + ": cannot be read");
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

bool isFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

// ---------------------------------------------------------------- JSON for the page's script

// A JSON string that is also safe inside a <script> element: '<', '>' and
// '&' are written as \u escapes, so no text can close the element.
std::string jsonString(std::string_view s) {
  std::string out = "\"";
  for (const char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    switch (ch) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (c < 0x20 || ch == '<' || ch == '>' || ch == '&') {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += ch;
        }
    }
  }
  return out + "\"";
}

// Shortest round-trip number; null for NaN and infinities (not JSON).
std::string jsonNumber(double v) {
  return std::isfinite(v) ? io::formatCsvNumber(v) : "null";
}

// ---------------------------------------------------------------- sweep

struct SweepData {
  std::vector<StatePointResult> points;
  std::vector<std::string> stems;
  std::string provenance;  // sweep.csv's first comment line, without "# "
};

// The grid from sweep.csv (f, alpha of each row), each point's full result
// (reason, thumbnail) from its result file.
SweepData readSweep(const fs::path& dir) {
  const fs::path csv = dir / "sweep.csv";
  std::istringstream in(readText(csv));
  SweepData data;
  std::string line;
  bool header = true;
  int line_number = 0;
  while (std::getline(in, line)) {
    ++line_number;
    if (line.empty()) continue;
    if (line[0] == '#') {
      if (data.provenance.empty() && line.rfind("# panflow", 0) == 0)
        data.provenance = line.substr(2);
      continue;
    }
    if (header) {
      header = false;
      const auto cols = io::splitCsvLine(line);
      if (cols.size() < 2 || cols[0] != "frequency" || cols[1] != "alpha_deg")
        throw InputError(csv.string() + ": the header does not start with frequency,alpha_deg " +
                         "(is it a sweep.csv panflow wrote?)");
      continue;
    }
    const auto cells = io::splitCsvLine(line);
    char* end_f = nullptr;
    char* end_a = nullptr;
    const double f = cells.size() >= 2 ? std::strtod(cells[0].c_str(), &end_f) : NAN;
    const double a = cells.size() >= 2 ? std::strtod(cells[1].c_str(), &end_a) : NAN;
    if (cells.size() < 2 || *end_f != '\0' || *end_a != '\0' || !std::isfinite(f) ||
        !std::isfinite(a))
      throw InputError(csv.string() + " line " + std::to_string(line_number) +
                       ": frequency and alpha_deg must be numbers (got '" + line + "')");
    const std::string stem = io::statePointStem(f, a);
    const fs::path result = dir / "points" / (stem + ".toml");
    const auto stored = io::readStatePointResult(result.string());
    if (!stored)
      throw InputError(result.string() + ": missing (the point of " + csv.string() + " line " +
                       std::to_string(line_number) +
                       "); run the sweep command again to complete the folder");
    data.points.push_back(stored->result);
    data.stems.push_back(stem);
  }
  if (data.points.empty()) throw InputError(csv.string() + ": no state points");
  return data;
}

std::string pointJson(const fs::path& dir, const StatePointResult& p, const std::string& stem,
                      const figures::SweepGrid& grid, std::size_t k) {
  const std::string folder = "points/" + stem;
  auto existing = [&](const std::string& rel) { return isFile(dir / rel) ? rel : std::string(); };
  const std::string thumbnail = p.thumbnail.empty() ? "" : existing("points/" + p.thumbnail);
  std::ostringstream s;
  s << "{\"f\":" << jsonNumber(p.frequency) << ",\"alpha\":" << jsonNumber(p.alpha_deg)
    << ",\"fi\":" << grid.frequency_index[k] << ",\"ai\":" << grid.alpha_index[k]
    << ",\"status\":" << jsonString(analysis::nameOf(p.status))
    << ",\"failure\":" << jsonString(p.failure)
    << ",\"regime\":" << jsonString(analysis::nameOf(p.regime))
    << ",\"tangential\":" << jsonString(analysis::nameOf(p.tangential))
    << ",\"radial\":" << jsonString(analysis::nameOf(p.radial))
    << ",\"confidence\":" << jsonNumber(p.confidence) << ",\"reason\":" << jsonString(p.reason)
    << ",\"omega_t\":" << jsonNumber(p.omega_t) << ",\"omega_t_se\":" << jsonNumber(p.omega_t_se)
    << ",\"omega_r\":" << jsonNumber(p.omega_r) << ",\"omega_r_se\":" << jsonNumber(p.omega_r_se)
    << ",\"periods\":" << p.periods << ",\"far_fraction\":" << jsonNumber(p.far_fraction)
    << ",\"com_height\":" << jsonNumber(p.com_height) << ",\"stem\":" << jsonString(stem)
    << ",\"thumbnail\":" << jsonString(thumbnail)
    << ",\"clip\":" << jsonString(existing(folder + "/clip.mp4"))
    << ",\"summary\":" << jsonString(existing(folder + "/summary.toml"))
    << ",\"scene\":" << jsonString(existing(folder + "/scene.resolved.toml"))
    << ",\"result\":" << jsonString(existing(folder + ".toml"))
    << ",\"log\":" << jsonString(existing(folder + "/log.txt")) << "}";
  return s.str();
}

std::string fileLinks(const fs::path& dir,
                      const std::vector<std::pair<std::string, std::string>>& files) {
  std::string out;
  for (const auto& [name, what] : files)
    if (isFile(dir / name))
      out += "<li><a href=\"" + escapeMarkup(name) + "\">" + escapeMarkup(name) + "</a> " +
             escapeMarkup(what) + "</li>\n";
  return out.empty() ? "" : "<ul class=\"files\">\n" + out + "</ul>\n";
}

std::string sweepPage(const fs::path& dir) {
  const SweepData data = readSweep(dir);
  const figures::SweepGrid grid = figures::sweepGrid(data.points);
  figures::SweepFigureInfo info;
  info.width = 900;
  info.title = "Regimes over the forcing plane";
  const std::string phase = figures::phaseDiagramInlineSvg(data.points, info, "pd-");
  std::string circulation;
  try {
    info.title = "Circulation against the phase shift (period-averaged, \u00b1 1 SE)";
    circulation = figures::inlineSvg(figures::circulationFigure(data.points, info), "cc-", "",
                                     "class=\"figure\" role=\"img\"");
  } catch (const Error& e) {  // no completed point: nothing to plot
    circulation = "<p class=\"note\">" + escapeMarkup(e.what()) + "</p>\n";
  }
  std::string json = "[";
  for (std::size_t k = 0; k < data.points.size(); ++k)
    json += (k ? ",\n" : "\n") + pointJson(dir, data.points[k], data.stems[k], grid, k);
  json += "\n]";

  const std::string title = "panflow sweep: " + dir.filename().string();
  std::ostringstream h;
  h << pageHead(title) << "<body data-page=\"sweep\" data-points=\"" << data.points.size()
    << "\" data-errors=\"0\">\n"
    << "<header><h1>" << escapeMarkup(title) << "</h1>\n<p class=\"meta\">" << data.points.size()
    << " state points (" << grid.frequencies.size() << " f \u00d7 " << grid.alphas.size()
    << " \u03b1). Click a cell of the phase diagram, or use the arrow "
    << "keys; the address (#f=\u2026&amp;alpha=\u2026) names the selected point, so a link "
    << "opens it.</p></header>\n"
    << "<main class=\"sweep\">\n"
    << "<section class=\"map\"><h2>Phase diagram</h2>\n<div id=\"phase\" tabindex=\"0\" "
       "aria-label=\"phase diagram: arrow keys move between points\">\n"
    << phase << "</div></section>\n"
    << "<section id=\"details\" aria-live=\"polite\"><h2 id=\"d-title\">No point selected</h2>\n"
    << "<p id=\"d-hint\" class=\"note\">Select a cell of the phase diagram.</p>\n"
    << "<table class=\"values\" id=\"d-table\" hidden>\n"
    << "<tr><th>status</th><td id=\"d-status\"></td></tr>\n"
    << "<tr><th>regime</th><td id=\"d-regime\"></td></tr>\n"
    << "<tr><th>tangential</th><td id=\"d-tangential\"></td></tr>\n"
    << "<tr><th>radial</th><td id=\"d-radial\"></td></tr>\n"
    << "<tr><th>confidence</th><td id=\"d-confidence\"></td></tr>\n"
    << "<tr><th>\u03c9\u209c (period-averaged)</th><td id=\"d-omega_t\"></td></tr>\n"
    << "<tr><th>\u03c9\u1d63 (period-averaged)</th><td id=\"d-omega_r\"></td></tr>\n"
    << "<tr><th>periods averaged</th><td id=\"d-periods\"></td></tr>\n"
    << "<tr><th>reason</th><td id=\"d-reason\" class=\"reason\"></td></tr>\n"
    << "</table>\n"
    << "<div class=\"media\"><figure id=\"d-poster-box\" hidden><img id=\"d-poster\" alt=\"\">"
       "<figcaption>stroboscopic thumbnail: top view | section, bands by initial "
       "radius</figcaption></figure>\n"
    << "<figure id=\"d-clip-box\" hidden><video id=\"d-clip\" controls loop muted "
       "playsinline preload=\"metadata\"></video><figcaption>stroboscopic clip (one frame per "
       "pan period)</figcaption></figure>\n"
    << "<p id=\"d-no-clip\" class=\"note\" hidden>No clip for this point (<code>panflow sweep "
       "--movies</code> writes one).</p></div>\n"
    << "<ul id=\"d-links\" class=\"files\"></ul>\n"
    << "</section>\n"
    << "<section class=\"wide\"><h2>Circulation curves</h2>\n"
    << circulation << "</section>\n"
    << "<section class=\"wide\"><h2>Files</h2>\n"
    << fileLinks(dir, {{"sweep.csv", "one row per point (units: docs/outputs.md)"},
                       {"timings.csv", "wall time per point"},
                       {"phase_diagram.png", ""},
                       {"phase_diagram.svg", ""},
                       {"phase_diagram.pdf", ""},
                       {"circulation.png", ""},
                       {"circulation.svg", ""},
                       {"circulation.pdf", ""},
                       {"atlas.png", "the thumbnails on the grid"}})
    << "</section>\n"
    << "</main>\n"
    << pageFooter(data.provenance) << "<script type=\"application/json\" id=\"points-data\">"
    << json << "</script>\n"
    << "<script>\n"
    << sweepScript() << "</script>\n</body>\n</html>\n";
  return h.str();
}

// ---------------------------------------------------------------- run

// One line of summary.toml as panflow writes it: [section], key = value,
// "# comment".
struct SummaryLine {
  enum Kind { Section, Value, Comment } kind;
  std::string key, value, comment;
};

// TOML basic-string escapes panflow writes (\" \\ \n \t \uXXXX).
std::string unquote(const std::string& v) {
  if (v.size() < 2 || v.front() != '"') return v;
  std::string out;
  for (std::size_t i = 1; i + 1 < v.size(); ++i) {
    if (v[i] != '\\' || i + 2 >= v.size()) {
      out += v[i];
      continue;
    }
    const char e = v[++i];
    if (e == 'n')
      out += '\n';
    else if (e == 't')
      out += '\t';
    else
      out += e;  // \" and \\ (others shown as their letter)
  }
  return out;
}

std::vector<SummaryLine> parseSummary(const std::string& text) {
  std::vector<SummaryLine> lines;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos) continue;
    if (line[first] == '#') {
      lines.push_back({SummaryLine::Comment, "", "", line.substr(first + 1)});
      continue;
    }
    // Split at the first '#' outside a string.
    bool in_string = false;
    std::size_t hash = std::string::npos;
    for (std::size_t i = first; i < line.size(); ++i) {
      if (line[i] == '\\' && in_string) {
        ++i;
        continue;
      }
      if (line[i] == '"') in_string = !in_string;
      if (line[i] == '#' && !in_string) {
        hash = i;
        break;
      }
    }
    std::string body =
        line.substr(first, hash == std::string::npos ? std::string::npos : hash - first);
    std::string comment = hash == std::string::npos ? "" : line.substr(hash + 1);
    while (!body.empty() && (body.back() == ' ' || body.back() == '\t')) body.pop_back();
    while (!comment.empty() && comment.front() == ' ') comment.erase(0, 1);
    if (!body.empty() && body.front() == '[') {
      lines.push_back({SummaryLine::Section, body.substr(1, body.find(']') - 1), "", comment});
      continue;
    }
    const auto eq = body.find('=');
    if (eq == std::string::npos) {
      lines.push_back({SummaryLine::Comment, "", "", body});
      continue;
    }
    std::string key = body.substr(0, eq), value = body.substr(eq + 1);
    while (!key.empty() && key.back() == ' ') key.pop_back();
    while (!value.empty() && value.front() == ' ') value.erase(0, 1);
    lines.push_back({SummaryLine::Value, key, unquote(value), comment});
  }
  return lines;
}

std::string summaryValue(const std::vector<SummaryLine>& lines, const std::string& section,
                         const std::string& key) {
  std::string current;
  for (const SummaryLine& l : lines) {
    if (l.kind == SummaryLine::Section) current = l.key;
    if (l.kind == SummaryLine::Value && current == section && l.key == key) return l.value;
  }
  return "";
}

std::string summaryTable(const std::vector<SummaryLine>& lines) {
  std::string out = "<table class=\"summary\" id=\"summary-table\">\n";
  for (const SummaryLine& l : lines) {
    switch (l.kind) {
      case SummaryLine::Section:
        out +=
            "<tr class=\"section\"><th colspan=\"3\">[" + escapeMarkup(l.key) + "]" +
            (l.comment.empty() ? ""
                               : " <span class=\"note\">" + escapeMarkup(l.comment) + "</span>") +
            "</th></tr>\n";
        break;
      case SummaryLine::Value:
        out += "<tr><th>" + escapeMarkup(l.key) + "</th><td>" + escapeMarkup(l.value) +
               "</td><td class=\"note\">" + escapeMarkup(l.comment) + "</td></tr>\n";
        break;
      case SummaryLine::Comment:
        out += "<tr><td colspan=\"3\" class=\"note\">" + escapeMarkup(l.comment) + "</td></tr>\n";
        break;
    }
  }
  return out + "</table>\n";
}

// The column of a CSV table by name (empty if absent).
std::vector<double> column(const io::CsvTable& t, const std::string& name) {
  std::vector<double> out;
  for (std::size_t c = 0; c < t.columns.size(); ++c)
    if (t.columns[c] == name) {
      for (const auto& row : t.rows) out.push_back(c < row.size() ? row[c] : NAN);
      break;
    }
  return out;
}

std::string measuresSection(const fs::path& dir, const std::vector<SummaryLine>& summary) {
  const bool have_snapshots = isFile(dir / "measures.csv");
  const bool have_periods = isFile(dir / "period_measures.csv");
  if (!have_snapshots && !have_periods)
    return "<p class=\"note\">No measures.csv or period_measures.csv in this folder "
           "(output.measures = false).</p>\n";
  figures::RunMeasures m;
  if (have_snapshots) {
    const io::CsvTable t = io::readCsv((dir / "measures.csv").string());
    m.drive_time = column(t, "drive_time");
    m.omega_t = column(t, "omega_t");
    m.omega_r = column(t, "omega_r");
    m.com_height = column(t, "com_height");
    if (m.omega_t.size() != m.drive_time.size() || m.omega_r.size() != m.drive_time.size())
      throw InputError((dir / "measures.csv").string() +
                       ": needs the columns drive_time, omega_t and omega_r");
    if (m.com_height.size() != m.drive_time.size()) m.com_height.clear();
  }
  if (have_periods) {
    const io::CsvTable t = io::readCsv((dir / "period_measures.csv").string());
    m.period_drive_time = column(t, "drive_time");
    m.omega_t_period = column(t, "omega_t_period");
    m.omega_r_period = column(t, "omega_r_period");
    if (m.omega_t_period.size() != m.period_drive_time.size() ||
        m.omega_r_period.size() != m.period_drive_time.size())
      throw InputError((dir / "period_measures.csv").string() +
                       ": needs the columns drive_time, omega_t_period and omega_r_period");
  }
  // The transient and sigma from the resolved scene, when it reads.
  if (isFile(dir / "scene.resolved.toml")) {
    try {
      const io::Scene scene = io::loadScene((dir / "scene.resolved.toml").string());
      m.transient = transientTime(scene);
      m.sigma = scene.sim.material.sigma;
    } catch (const Error&) {
      // A scene of another version: the plot goes without the marker.
    }
  }
  (void)summary;
  figures::RunFigureInfo info;
  info.width = 1000;
  info.title = "Measures over time";
  info.subtitle = "instantaneous (measures.csv) and period-averaged (period_measures.csv)";
  try {
    return figures::inlineSvg(figures::runMeasuresFigure(m, info), "ms-", "",
                              "class=\"figure\" role=\"img\" id=\"measures-plot\"");
  } catch (const InputError&) {
    throw;
  } catch (const Error& e) {
    return "<p class=\"note\">" + escapeMarkup(e.what()) + "</p>\n";
  }
}

std::string runPage(const fs::path& dir) {
  const std::vector<SummaryLine> summary = parseSummary(readText(dir / "summary.toml"));
  const std::string status = summaryValue(summary, "", "status");
  const std::string failure = summaryValue(summary, "", "failure");
  const std::string version = summaryValue(summary, "provenance", "version");
  const std::string command = summaryValue(summary, "provenance", "command");
  const std::string scene_hash = summaryValue(summary, "provenance", "scene_hash");
  const std::string title = "panflow run: " + dir.filename().string();

  std::ostringstream h;
  h << pageHead(title) << "<body data-page=\"run\" data-errors=\"0\">\n"
    << "<header><h1>" << escapeMarkup(title) << "</h1>\n<p class=\"meta\">status <b id=\"status\">"
    << escapeMarkup(status.empty() ? "unknown" : status) << "</b>";
  const std::string regime = summaryValue(summary, "classification", "regime");
  if (!regime.empty())
    h << "; regime <b id=\"regime\">" << escapeMarkup(regime) << "</b> (tangential "
      << escapeMarkup(summaryValue(summary, "classification", "tangential")) << ", radial "
      << escapeMarkup(summaryValue(summary, "classification", "radial")) << ")";
  h << "</p>\n";
  if (!failure.empty()) h << "<p class=\"failure\">" << escapeMarkup(failure) << "</p>\n";
  h << "</header>\n<main class=\"run\">\n";

  const bool movie = isFile(dir / "movie.mp4"), poster = isFile(dir / "poster.png");
  if (movie || poster) {
    h << "<section class=\"wide\"><h2>Movie</h2><div class=\"media\">\n";
    if (movie)
      h << "<figure><video id=\"movie\" controls playsinline preload=\"metadata\" src=\"movie.mp4\""
        << (poster ? " poster=\"poster.png\"" : "") << "></video><figcaption><a href=\"movie.mp4\">"
        << "movie.mp4</a></figcaption></figure>\n";
    if (poster)
      h << "<figure><img id=\"poster\" src=\"poster.png\" alt=\"poster: the movie's last "
           "frame\"><figcaption><a href=\"poster.png\">poster.png</a> (the last frame)"
           "</figcaption></figure>\n";
    h << "</div></section>\n";
  }

  // The field figures `panflow figure` wrote into this folder.
  std::string fields;
  for (const char* kind : {"velocity-bottom", "velocity-section", "pressure", "slice"}) {
    const std::string png = std::string(kind) + ".png";
    if (!isFile(dir / png)) continue;
    fields += "<figure class=\"field\"><img src=\"" + png + "\" alt=\"" + kind + " figure\">" +
              "<figcaption>" + kind + ": <a href=\"" + png + "\">png</a>";
    for (const char* ext : {"svg", "pdf", "csv"})
      if (isFile(dir / (std::string(kind) + "." + ext)))
        fields += " <a href=\"" + std::string(kind) + "." + ext + "\">" + ext + "</a>";
    fields += "</figcaption></figure>\n";
  }
  if (!fields.empty())
    h << "<section class=\"wide\"><h2>Field figures</h2><div class=\"media\">\n"
      << fields << "</div></section>\n";

  h << "<section class=\"wide\"><h2>Measures over time</h2>\n"
    << measuresSection(dir, summary) << "</section>\n";
  h << "<section class=\"wide\"><h2>Summary</h2>\n<p><a "
       "href=\"summary.toml\">summary.toml</a></p>\n"
    << summaryTable(summary) << "</section>\n";
  if (isFile(dir / "scene.resolved.toml"))
    h << "<section class=\"wide\"><h2>Scene</h2>\n<p><a href=\"scene.resolved.toml\">"
      << "scene.resolved.toml</a>: every value used (a scene file itself: it reproduces the "
      << "run)</p>\n<pre id=\"scene-text\">" << escapeMarkup(readText(dir / "scene.resolved.toml"))
      << "</pre></section>\n";
  h << "<section class=\"wide\"><h2>Provenance</h2>\n<table class=\"values\" id=\"provenance\">\n"
    << "<tr><th>version</th><td id=\"p-version\">" << escapeMarkup(version) << "</td></tr>\n"
    << "<tr><th>command</th><td id=\"p-command\"><code>" << escapeMarkup(command)
    << "</code></td></tr>\n"
    << "<tr><th>scene hash</th><td id=\"p-scene-hash\">" << escapeMarkup(scene_hash)
    << "</td></tr>\n</table>\n"
    << "<h3>Files</h3>\n"
    << fileLinks(dir, {{"summary.toml", ""},
                       {"scene.resolved.toml", ""},
                       {"measures.csv", "per snapshot"},
                       {"period_measures.csv", "per pan period"},
                       {"snapshots.pfs", "snapshots (docs/snapshot-format.md)"},
                       {"movie.mp4", ""},
                       {"poster.png", ""},
                       {"trajectory.extxyz", ""},
                       {"trajectory.lammpstrj", ""},
                       {"trajectory.pvd", ""}})
    << "</section>\n</main>\n"
    << pageFooter("") << "<script>\n"
    << runScript() << "</script>\n</body>\n</html>\n";
  return h.str();
}

}  // namespace

ReportKind reportKind(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError(dir.string() + ": not a folder (give the folder of a run or a sweep)");
  if (isFile(dir / "sweep.csv")) return ReportKind::Sweep;
  if (isFile(dir / "summary.toml")) return ReportKind::Run;
  throw InputError(dir.string() +
                   ": neither a sweep folder (no sweep.csv: is the sweep complete?) nor a run "
                   "folder (no summary.toml)");
}

fs::path writeReport(const fs::path& dir) {
  const ReportKind kind = reportKind(dir);
  const std::string html = kind == ReportKind::Sweep ? sweepPage(dir) : runPage(dir);
  // Never over a page panflow did not write.
  io::claimOutputFolder(dir.string(), {"index.html"});
  const fs::path path = dir / "index.html";
  io::writeFileAtomic(path.string(), html);
  return path;
}

}  // namespace panflow::app

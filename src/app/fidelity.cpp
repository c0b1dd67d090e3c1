#include "fidelity.hpp"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <vector>

#include "chart_settings.hpp"
#include "panflow/analysis/outcomes.hpp"
#include "panflow/core/error.hpp"
#include "panflow/io/csv.hpp"

namespace panflow::app {

extern const char* const kBuiltInChartCsv;

namespace {

struct ChartRow {
  std::string point, setting;
  double frequency, alpha_deg, cost;
  bool reference, completed, same_regime;
  double error_t, error_r, error_h, se_t, se_r, se_h;
};

std::vector<ChartRow> readChart(const std::string& text, const std::string& source) {
  std::istringstream in(text);
  std::string line;
  int line_number = 1;
  // Leading comment lines (provenance, units) come before the header.
  while (std::getline(in, line) && line.starts_with('#')) ++line_number;
  const std::vector<std::string> header = io::splitCsvLine(line);
  std::map<std::string, std::size_t> col;
  for (std::size_t i = 0; i < header.size(); ++i) col[header[i]] = i;
  for (const char* need :
       {"point", "frequency", "alpha_deg", "setting", "is_reference", "status", "same_regime",
        "wall_seconds_per_simulated_second", "error_omega_t", "error_omega_r", "error_com_height",
        "reference_se_omega_t", "reference_se_omega_r", "reference_se_com_height"})
    if (!col.count(need))
      throw InputError(source + ": not a chart.csv of panflow chart (no column '" + need + "')");
  std::vector<ChartRow> rows;
  for (std::vector<std::string> c; io::readCsvRecord(in, c);) {
    ++line_number;
    if (c.size() == 1 && c[0].empty()) continue;
    if (c.size() != header.size())
      throw InputError(source + ":" + std::to_string(line_number) + ": " +
                       std::to_string(c.size()) + " cells, the header has " +
                       std::to_string(header.size()));
    auto num = [&](const char* name) {
      try {
        return std::stod(c[col[name]]);
      } catch (const std::exception&) {
        return std::numeric_limits<double>::quiet_NaN();
      }
    };
    rows.push_back({c[col["point"]], c[col["setting"]], num("frequency"), num("alpha_deg"),
                    num("wall_seconds_per_simulated_second"), c[col["is_reference"]] == "1",
                    analysis::parseName<analysis::RunStatus>(
                        c[col["status"]], source + ":" + std::to_string(line_number), "status") ==
                        analysis::RunStatus::Completed,
                    c[col["same_regime"]] == "1", num("error_omega_t"), num("error_omega_r"),
                    num("error_com_height"), num("reference_se_omega_t"),
                    num("reference_se_omega_r"), num("reference_se_com_height")});
  }
  return rows;
}

// Whether the chart row is of setting `s`. Charts of earlier panflow versions
// wrote a comma in a setting's name as ';' (the built-in one is rewritten).
bool isChartSetting(const ChartRow& r, const ChartSetting& s) {
  if (r.setting == s.name) return true;
  std::string legacy = s.name;
  for (char& c : legacy)
    if (c == ',' || c == '"' || c == '\n') c = ';';
  return r.setting == legacy;
}

// Whether a chart run met the purpose; `why` says how.
bool meets(const ChartRow& r, io::Fidelity fidelity, double target, std::string& why) {
  if (!r.completed || !r.same_regime) return false;
  char buf[256];
  if (target > 0) {
    std::snprintf(buf, sizeof buf,
                  "errors |d omega_t| = %.3g, |d omega_r| = %.3g rad/s <= target %.3g rad/s",
                  r.error_t, r.error_r, target);
    why = buf;
    return r.error_t <= target && r.error_r <= target;
  }
  if (fidelity == io::Fidelity::Preview) {
    why = "same regime and directions as the exact reference";
    return true;
  }
  const double k = fidelity == io::Fidelity::Figure ? 5 : 2;
  std::snprintf(
      buf, sizeof buf,
      "same regime; |d omega_t| = %.3g <= %g SE (%.3g), |d omega_r| = %.3g <= %g SE (%.3g) rad/s%s",
      r.error_t, k, k * r.se_t, r.error_r, k, k * r.se_r,
      fidelity == io::Fidelity::Measurement ? "; bed height within 2 SE" : "");
  why = buf;
  const bool circulation = r.error_t <= k * r.se_t && r.error_r <= k * r.se_r;
  return fidelity == io::Fidelity::Measurement ? circulation && r.error_h <= 2 * r.se_h
                                               : circulation;
}

}  // namespace

namespace {
constexpr std::uintmax_t kMaxChartBytes = 64u << 20;
}  // namespace

io::Scene applyFidelity(const io::Scene& scene, FidelityChoice& choice) {
  choice = {};
  if (scene.run.fidelity == io::Fidelity::AsGiven && !(scene.run.error_target > 0)) return scene;
  std::string text = kBuiltInChartCsv, source = "the built-in chart (scenes/default.chart.csv)";
  if (!scene.run.chart.empty()) {
    // A regular file of sane size only: a FIFO would block, /dev/zero never ends.
    std::error_code ec;
    const auto status = std::filesystem::status(scene.run.chart, ec);
    if (!ec && std::filesystem::exists(status) &&
        (!std::filesystem::is_regular_file(status) ||
         std::filesystem::file_size(scene.run.chart, ec) > kMaxChartBytes))
      throw InputError(
          scene.source + ": run.chart = \"" + scene.run.chart +
          "\" is not a regular file of at most 64 MB; give a chart.csv written by panflow "
          "chart, or \"\" for the built-in one");
    std::ifstream in(scene.run.chart);
    if (!in)
      throw InputError(scene.source + ": run.chart = \"" + scene.run.chart +
                       "\" cannot be read; give a chart.csv written by panflow chart, or \"\" for "
                       "the built-in one");
    std::stringstream s;
    s << in.rdbuf();
    text = s.str();
    source = scene.run.chart;
  }
  const std::vector<ChartRow> rows = readChart(text, source);
  // The chart's state point nearest to the scene's: f in units of 10 Hz,
  // alpha on the circle in units of 90 degrees.
  const double f = scene.sim.pan.frequency, alpha = scene.sim.pan.phase_shift * 180 / kPi;
  std::string nearest;
  double best = std::numeric_limits<double>::infinity(), nearest_f = 0, nearest_alpha = 0;
  for (const ChartRow& r : rows) {
    const double df = (r.frequency - f) / 10, da = std::remainder(r.alpha_deg - alpha, 360.0) / 90;
    const double d = std::hypot(df, da);
    if (d < best) best = d, nearest = r.point, nearest_f = r.frequency, nearest_alpha = r.alpha_deg;
  }
  if (nearest.empty()) throw InputError(source + ": the chart has no runs");
  const std::vector<ChartSetting> settings = chartSettings(scene, 3, false);
  const ChartRow* pick = nullptr;
  std::string pick_why;
  for (const ChartRow& r : rows) {
    if (r.point != nearest || r.reference) continue;
    std::string why;
    if (!meets(r, scene.run.fidelity, scene.run.error_target, why)) continue;
    bool known = false;
    for (const ChartSetting& s : settings) known = known || isChartSetting(r, s);
    if (!known) continue;
    if (!pick || r.cost < pick->cost) pick = &r, pick_why = why;
  }
  const std::string purpose =
      scene.run.error_target > 0
          ? "error target " + io::formatCsvNumber(scene.run.error_target) + " rad/s"
          : "fidelity \"" + std::string(io::fidelityName(scene.run.fidelity)) + "\"";
  char where[160];
  std::snprintf(where, sizeof where,
                "at the chart's point '%s' (f = %g Hz, alpha = %g deg), the nearest to f = %g Hz, "
                "alpha = %g deg",
                nearest.c_str(), nearest_f, nearest_alpha, f, alpha);
  choice.applied = true;
  if (!pick) {
    choice.setting = "event-driven (exact)";
    choice.reason = purpose + ": no cheaper setting met it " + std::string(where) +
                    "; running the exact event-driven method as the scene gives it";
    return scene;
  }
  choice.setting = pick->setting;  // as the chart spells it
  char cost[64];
  std::snprintf(cost, sizeof cost, "%.3g", pick->cost);
  choice.reason = purpose + ": picked '" + pick->setting + "', the cheapest setting that met it " +
                  where + " (" + pick_why + "; cost " + cost + " wall s per simulated s in " +
                  source + ")";
  for (const ChartSetting& s : settings) {
    if (!isChartSetting(*pick, s)) continue;
    std::vector<std::string> sets = s.sets;
    if (s.duration_factor != 1)
      sets.push_back(io::setting("run.duration", scene.run.duration * s.duration_factor));
    // The resolved scene reads back to the same scene; the overrides go on top.
    io::Scene picked = io::parseScene(io::resolvedSceneToml(scene), scene.source, sets);
    picked.name = scene.name;
    picked.description = scene.description;
    return picked;
  }
  return scene;
}

}  // namespace panflow::app

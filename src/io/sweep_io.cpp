#include "panflow/io/sweep_io.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "panflow/core/error.hpp"
#include "panflow/io/atomic_file.hpp"
#include "panflow/io/csv.hpp"
#include "panflow/io/provenance.hpp"
#include "panflow/io/scene.hpp"

namespace panflow::io {

namespace {

using analysis::StatePointResult;

// One descriptor table for the result file, its reader and the CSV, so the
// three cannot drift apart.
struct NumberField {
  const char* name;
  double StatePointResult::*member;
  bool in_csv;  // false: cost, not reproduced bit for bit (timings CSV)
};
const NumberField kNumbers[] = {
    {"frequency", &StatePointResult::frequency, true},
    {"alpha_deg", &StatePointResult::alpha_deg, true},
    {"confidence", &StatePointResult::confidence, true},
    {"omega_t", &StatePointResult::omega_t, true},
    {"omega_t_se", &StatePointResult::omega_t_se, true},
    {"omega_r", &StatePointResult::omega_r, true},
    {"omega_r_se", &StatePointResult::omega_r_se, true},
    {"omega_t_instant", &StatePointResult::omega_t_instant, true},
    {"omega_r_instant", &StatePointResult::omega_r_instant, true},
    {"com_height", &StatePointResult::com_height, true},
    {"com_height_se", &StatePointResult::com_height_se, true},
    {"height_spread", &StatePointResult::height_spread, true},
    {"far_fraction", &StatePointResult::far_fraction, true},
    {"far_fraction_se", &StatePointResult::far_fraction_se, true},
    {"granular_temperature", &StatePointResult::granular_temperature, true},
    {"granular_temperature_se", &StatePointResult::granular_temperature_se, true},
    {"contact_azimuth_deg", &StatePointResult::contact_azimuth_deg, true},
    {"contact_azimuth_se_deg", &StatePointResult::contact_azimuth_se_deg, true},
    {"simulated_time", &StatePointResult::simulated_time, true},
    {"events", &StatePointResult::events, true},
    // Added later: at the end of the CSV, so older readers' columns keep their places.
    {"replicas", &StatePointResult::replicas, true},
    {"gas_margin", &StatePointResult::gas_margin, true},
    {"fluid_margin", &StatePointResult::fluid_margin, true},
    {"radial_margin", &StatePointResult::radial_margin, true},
    {"two_roll_margin", &StatePointResult::two_roll_margin, true},
    {"omega_t_replica_se", &StatePointResult::omega_t_replica_se, true},
    {"omega_r_replica_se", &StatePointResult::omega_r_replica_se, true},
    {"temperature_g_sigma", &StatePointResult::temperature_g_sigma, true},
    {"temperature_g_sigma_se", &StatePointResult::temperature_g_sigma_se, true},
    {"v_radial_lower_inner", &StatePointResult::v_radial_lower_inner, true},
    {"v_radial_lower_inner_se", &StatePointResult::v_radial_lower_inner_se, true},
    {"v_radial_lower_outer", &StatePointResult::v_radial_lower_outer, true},
    {"v_radial_lower_outer_se", &StatePointResult::v_radial_lower_outer_se, true},
    {"v_radial_middle_inner", &StatePointResult::v_radial_middle_inner, true},
    {"v_radial_middle_inner_se", &StatePointResult::v_radial_middle_inner_se, true},
    {"v_radial_middle_outer", &StatePointResult::v_radial_middle_outer, true},
    {"v_radial_middle_outer_se", &StatePointResult::v_radial_middle_outer_se, true},
    {"v_radial_upper_inner", &StatePointResult::v_radial_upper_inner, true},
    {"v_radial_upper_inner_se", &StatePointResult::v_radial_upper_inner_se, true},
    {"v_radial_upper_outer", &StatePointResult::v_radial_upper_outer, true},
    {"v_radial_upper_outer_se", &StatePointResult::v_radial_upper_outer_se, true},
    {"wall_seconds", &StatePointResult::wall_seconds, false},
};
struct TextField {
  const char* name;
  std::string StatePointResult::*member;
};
const TextField kTexts[] = {
    {"failure", &StatePointResult::failure},
    {"reason", &StatePointResult::reason},
    {"thumbnail", &StatePointResult::thumbnail},
};

// TOML has no NaN literal in every reader's taste; toml++ reads "nan".
std::string tomlNumber(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::string s = formatCsvNumber(v);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";  // keep it a float
  return s;
}

double parseNumber(const std::string& text, const std::string& option, const std::string& whole) {
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(text, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != text.size() || !std::isfinite(v))
    throw InputError(option + " " + whole + ": \"" + text +
                     "\" is not a number; valid: a list like 23.4,25.5,27 or a range "
                     "start:stop:count like 5:55:15");
  return v;
}

}  // namespace

std::vector<double> parseSweepAxis(const std::string& text, const std::string& option,
                                   bool periodic_degrees) {
  std::vector<double> values;
  if (text.find(':') != std::string::npos) {
    std::vector<std::string> parts;
    std::stringstream ss(text);
    for (std::string p; std::getline(ss, p, ':');) parts.push_back(p);
    if (parts.size() != 3)
      throw InputError(option + " " + text +
                       ": a range is start:stop:count (three fields), e.g. 5:55:15");
    const double start = parseNumber(parts[0], option, text);
    const double stop = parseNumber(parts[1], option, text);
    const double count_value = parseNumber(parts[2], option, text);
    if (count_value < 1 || count_value != std::floor(count_value) || count_value > 100000)
      throw InputError(option + " " + text + ": count \"" + parts[2] +
                       "\" must be a whole number from 1 to 100000");
    const long count = static_cast<long>(count_value);
    const double span = stop - start;
    const bool whole_turns =
        periodic_degrees && span != 0 &&
        std::abs(std::remainder(span, 360.0)) < 1e-9 * std::max(1.0, std::abs(span));
    if (count == 1) {
      values.push_back(start);
    } else {
      const double divisions = whole_turns ? count : count - 1;
      for (long i = 0; i < count; ++i) values.push_back(start + span * (i / divisions));
    }
  } else {
    std::stringstream ss(text);
    for (std::string p; std::getline(ss, p, ',');) values.push_back(parseNumber(p, option, text));
    if (values.empty())
      throw InputError(option + " \"" + text + "\": no values; give a list or start:stop:count");
  }
  std::sort(values.begin(), values.end());
  for (std::size_t i = 1; i < values.size(); ++i)
    if (values[i] == values[i - 1])
      throw InputError(option + " " + text + ": the value " + formatCsvNumber(values[i]) +
                       " appears twice; values must be distinct");
  return values;
}

std::string statePointStem(double frequency, double alpha_deg) {
  std::string stem = "f";  // appended piecewise: GCC 12 warns falsely on "f" + string
  stem += formatCsvNumber(frequency);
  stem += "_a";
  stem += formatCsvNumber(alpha_deg);
  return stem;
}

std::uint64_t textHash(const std::string& text) {
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 1099511628211ull;
  }
  return h;
}

void writeStatePointResult(const std::string& path, const StatePointResult& r,
                           std::uint64_t scene_hash) {
  std::ostringstream s;
  s << "# panflow sweep: one state point (docs/sweep.md)\n";
  char hash[32];
  std::snprintf(hash, sizeof hash, "%016llx", static_cast<unsigned long long>(scene_hash));
  s << "scene_hash = \"" << hash << "\"\n";
  s << "periods = " << r.periods << "\n";
  s << "status = " << tomlQuote(analysis::nameOf(r.status)) << "\n";
  s << "regime = " << tomlQuote(analysis::nameOf(r.regime)) << "\n";
  s << "tangential = " << tomlQuote(analysis::nameOf(r.tangential)) << "\n";
  s << "radial = " << tomlQuote(analysis::nameOf(r.radial)) << "\n";
  for (const TextField& f : kTexts) s << f.name << " = " << tomlQuote(r.*f.member) << "\n";
  for (const NumberField& f : kNumbers) s << f.name << " = " << tomlNumber(r.*f.member) << "\n";
  writeFileAtomic(path, s.str());
}

std::optional<StoredResult> readStatePointResult(const std::string& path) {
  if (!std::filesystem::exists(path)) return std::nullopt;
  toml::table t;
  try {
    t = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    throw InputError(path + ": not a sweep result file: " + std::string(e.description()) +
                     "; delete it to have the point simulated again");
  }
  auto missing = [&](const char* key) {
    return InputError(path + ": key '" + key +
                      "' is missing or has the wrong type; delete the file to have the point "
                      "simulated again");
  };
  StoredResult out;
  const auto hash = t["scene_hash"].value<std::string>();
  if (!hash) throw missing("scene_hash");
  out.scene_hash = std::stoull(*hash, nullptr, 16);
  const auto periods = t["periods"].value<std::int64_t>();
  if (!periods) throw missing("periods");
  out.result.periods = static_cast<int>(*periods);
  auto text = [&](const char* key) {
    const auto v = t[key].value<std::string>();
    if (!v) throw missing(key);
    return *v;
  };
  const std::string status = text("status"), regime = text("regime"),
                    tangential = text("tangential"), radial = text("radial");
  try {
    out.result.status = analysis::parseName<analysis::RunStatus>(status, path, "status");
    out.result.regime = analysis::parseOptionalName<analysis::Regime>(regime, path, "regime");
    out.result.tangential =
        analysis::parseOptionalName<analysis::Tangential>(tangential, path, "tangential");
    out.result.radial = analysis::parseOptionalName<analysis::Radial>(radial, path, "radial");
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) + "; delete the file to have the point simulated again");
  }
  for (const TextField& f : kTexts) out.result.*f.member = text(f.name);
  // The file keeps the kind only in the diagnosis' "[kind]" prefix.
  if (out.result.status != analysis::RunStatus::Completed)
    out.result.failure_kind = failureKindOfText(out.result.failure);
  // Numbers a file of an older panflow lacks read as NaN (not measured).
  for (const NumberField& f : kNumbers) {
    const toml::node* node = t.get(f.name);
    if (!node) {
      out.result.*f.member = std::nan("");
      continue;
    }
    const auto v = node->value<double>();
    if (!v) throw missing(f.name);
    out.result.*f.member = *v;
  }
  return out;
}

void writeSweepCsv(const std::string& path, const std::vector<StatePointResult>& points) {
  std::vector<std::string> columns{"frequency",  "alpha_deg", "status", "regime",
                                   "tangential", "radial",    "periods"};
  for (const NumberField& f : kNumbers)
    if (f.in_csv && f.member != &StatePointResult::frequency &&
        f.member != &StatePointResult::alpha_deg)
      columns.push_back(f.name);
  std::ostringstream s;
  s << csvPreamble(columns, provenanceLine());
  for (std::size_t i = 0; i < columns.size(); ++i) s << (i > 0 ? "," : "") << columns[i];
  s << "\n";
  for (const StatePointResult& p : points) {
    s << formatCsvNumber(p.frequency) << "," << formatCsvNumber(p.alpha_deg) << ","
      << csvLabel(analysis::nameOf(p.status)) << "," << csvLabel(analysis::nameOf(p.regime)) << ","
      << csvLabel(analysis::nameOf(p.tangential)) << "," << csvLabel(analysis::nameOf(p.radial))
      << "," << p.periods;
    for (const NumberField& f : kNumbers)
      if (f.in_csv && f.member != &StatePointResult::frequency &&
          f.member != &StatePointResult::alpha_deg)
        s << "," << formatCsvNumber(p.*f.member);
    s << "\n";
  }
  writeFileAtomic(path, s.str());
}

void writeSweepTimingsCsv(const std::string& path, const std::vector<StatePointResult>& points) {
  CsvWriter csv(path, {"frequency", "alpha_deg", "wall_seconds", "simulated_time", "events",
                       "wall_seconds_per_simulated_second"});
  for (const StatePointResult& p : points)
    csv.row({p.frequency, p.alpha_deg, p.wall_seconds, p.simulated_time, p.events,
             p.simulated_time > 0 ? p.wall_seconds / p.simulated_time : std::nan("")});
  csv.commit();
}

}  // namespace panflow::io

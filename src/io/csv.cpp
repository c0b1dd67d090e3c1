#include "panflow/io/csv.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

#include "panflow/core/error.hpp"
#include "panflow/io/provenance.hpp"

namespace panflow::io {

namespace {

// Appends the shortest text that from_chars maps back to exactly v.
void appendNumber(std::string& out, double v) {
  if (std::isnan(v)) {  // to_chars may print "-nan"; one spelling is enough
    out += "nan";
    return;
  }
  char buf[32];  // shortest round-trip double needs at most 24 characters
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

}  // namespace

std::string columnUnit(const std::string& column) {
  // Every column of every CSV panflow writes; docs/outputs.md says what each is.
  static const std::pair<const char*, const char*> kUnits[] = {
      // measures.csv, period_measures.csv
      {"time", "s"},
      {"drive_time", "s"},
      {"pan_phase", "rad"},
      {"omega_t", "rad/s"},
      {"omega_r", "rad/s"},
      {"ke_trans", "J"},
      {"ke_rot", "J"},
      {"com_height", "m"},
      {"max_height", "m"},
      {"events_pair", ""},
      {"events_bottom", ""},
      {"events_wall", ""},
      {"events_lid", ""},
      {"events_rebuild", ""},
      {"events_recheck", ""},
      {"period", ""},
      {"omega_t_period", "rad/s"},
      {"omega_r_period", "rad/s"},
      // figure fields: cell centres, mean velocities, pressure, samples
      {"x", "m"},
      {"y", "m"},
      {"s", "m"},
      {"z", "m"},
      {"vx", "m/s"},
      {"vy", "m/s"},
      {"vs", "m/s"},
      {"vz", "m/s"},
      {"pressure", "Pa"},
      {"count", ""},
      // sweep.csv, timings.csv
      {"frequency", "Hz"},
      {"alpha_deg", "deg"},
      {"status", ""},
      {"regime", ""},
      {"tangential", ""},
      {"radial", ""},
      {"periods", ""},
      {"confidence", ""},
      {"omega_t_se", "rad/s"},
      {"omega_r_se", "rad/s"},
      {"omega_t_instant", "rad/s"},
      {"omega_r_instant", "rad/s"},
      {"com_height_se", "m"},
      {"height_spread", "m"},
      {"far_fraction", ""},
      {"far_fraction_se", ""},
      {"granular_temperature", "m^2/s^2"},
      {"granular_temperature_se", "m^2/s^2"},
      {"contact_azimuth_deg", "deg"},
      {"contact_azimuth_se_deg", "deg"},
      {"simulated_time", "s"},
      {"events", ""},
      {"replicas", ""},
      {"gas_margin", ""},
      {"fluid_margin", ""},
      {"radial_margin", ""},
      {"two_roll_margin", ""},
      {"omega_t_replica_se", "rad/s"},
      {"omega_r_replica_se", "rad/s"},
      {"temperature_g_sigma", ""},
      {"temperature_g_sigma_se", ""},
      {"v_radial_lower_inner", "m/s"},
      {"v_radial_lower_inner_se", "m/s"},
      {"v_radial_lower_outer", "m/s"},
      {"v_radial_lower_outer_se", "m/s"},
      {"v_radial_middle_inner", "m/s"},
      {"v_radial_middle_inner_se", "m/s"},
      {"v_radial_middle_outer", "m/s"},
      {"v_radial_middle_outer_se", "m/s"},
      {"v_radial_upper_inner", "m/s"},
      {"v_radial_upper_inner_se", "m/s"},
      {"v_radial_upper_outer", "m/s"},
      {"v_radial_upper_outer_se", "m/s"},
      {"wall_seconds", "s"},
      {"wall_seconds_per_simulated_second", "s/s"},
      // chart.csv, stability.csv
      {"point", ""},
      {"setting", ""},
      {"method", ""},
      {"is_reference", ""},
      {"failure_kind", ""},
      {"same_regime", ""},
      {"work_per_wall_second", "1/s"},
      {"error_omega_t", "rad/s"},
      {"error_omega_r", "rad/s"},
      {"error_com_height", "m"},
      {"error_azimuth_deg", "deg"},
      {"reference_se_omega_t", "rad/s"},
      {"reference_se_omega_r", "rad/s"},
      {"reference_se_com_height", "m"},
      {"reference_se_azimuth_deg", "deg"},
      {"events_per_particle_per_second", "1/s"},
      {"note", ""},
  };
  for (const auto& [name, unit] : kUnits)
    if (column == name) return unit;
  return "?";  // not a column of panflow's own files
}

std::string csvPreamble(const std::vector<std::string>& columns, const std::string& provenance,
                        const std::vector<std::string>& notes) {
  std::string s;
  if (!provenance.empty()) s += "# " + provenance + "\n";
  for (const std::string& note : notes) s += "# " + note + "\n";
  s += "# units:";
  for (std::size_t i = 0; i < columns.size(); ++i) {
    s += i > 0 ? ", " : " ";
    s += columns[i];
    s += '=';
    s += columnUnit(columns[i]);
  }
  return s + "\n";
}

std::string formatCsvNumber(double v) {
  std::string s;
  appendNumber(s, v);
  return s;
}

CsvWriter::CsvWriter(const std::string& path, std::vector<std::string> columns,
                     const std::string& provenance, const std::vector<std::string>& notes)
    : file_(path), columns_(std::move(columns)) {
  if (columns_.empty()) throw Error("CSV " + path + ": no columns");
  std::string head =
      csvPreamble(columns_, provenance.empty() ? provenanceLine() : provenance, notes);
  for (std::size_t i = 0; i < columns_.size(); ++i) {
    const std::string& c = columns_[i];
    if (c.empty() || c.find_first_of(",\"\r\n") != std::string::npos)
      throw Error("CSV " + path + ": invalid column name \"" + c +
                  "\" (must be non-empty, without comma, quote or line break)");
    if (i > 0) head += ',';
    head += c;
  }
  head += '\n';
  file_.write(head);
}

void CsvWriter::row(std::span<const double> values) {
  if (values.size() != columns_.size())
    throw Error("CSV " + path() + ": row has " + std::to_string(values.size()) +
                " values, expected " + std::to_string(columns_.size()));
  line_.clear();
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i > 0) line_ += ',';
    appendNumber(line_, values[i]);
  }
  line_ += '\n';
  file_.write(line_);
  ++rows_;
}

void CsvWriter::commit() {
  file_.commit();
}

CsvTable readCsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError("cannot open CSV file " + path);
  auto where = [&](long line) {
    return "CSV file " + path + " line " + std::to_string(line) + ": ";
  };
  auto split = [](const std::string& s) {
    std::vector<std::string> cells;
    std::size_t start = 0;
    while (true) {
      std::size_t comma = s.find(',', start);
      cells.push_back(
          s.substr(start, comma == std::string::npos ? std::string::npos : comma - start));
      if (comma == std::string::npos) break;
      start = comma + 1;
    }
    return cells;
  };
  CsvTable t;
  std::string line;
  long lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (t.columns.empty()) {
      if (line.starts_with('#')) continue;  // provenance and units
      t.columns = split(line);
      continue;
    }
    if (line.empty()) continue;
    auto cells = split(line);
    if (cells.size() != t.columns.size())
      throw InputError(where(lineno) + std::to_string(cells.size()) + " cells, header has " +
                       std::to_string(t.columns.size()));
    std::vector<double> row(cells.size());
    for (std::size_t i = 0; i < cells.size(); ++i) {
      const std::string& c = cells[i];
      auto r = std::from_chars(c.data(), c.data() + c.size(), row[i]);
      if (r.ec == std::errc::result_out_of_range)  // the value is then left unset
        throw InputError(where(lineno) + "column " + t.columns[i] + ": out of range: \"" + c +
                         "\"");
      if (c.empty() || r.ec != std::errc() || r.ptr != c.data() + c.size())
        throw InputError(where(lineno) + "column " + t.columns[i] + ": not a number: \"" + c +
                         "\"");
    }
    t.rows.push_back(std::move(row));
  }
  if (t.columns.empty()) throw InputError("CSV file " + path + " is empty (no header line)");
  return t;
}

std::string csvLabel(std::string_view text) {
  if (text.find_first_of(",\"\r\n") == std::string_view::npos) return std::string(text);
  std::string out = "\"";
  for (char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + '"';
}

bool readCsvRecord(std::istream& in, std::vector<std::string>& cells) {
  cells.clear();
  std::string line;
  if (!std::getline(in, line)) return false;
  std::string cell;
  bool quoted = false;
  for (std::size_t i = 0;; ++i) {
    if (i == line.size()) {
      if (!quoted) break;
      // A line break inside quotes belongs to the field.
      if (!std::getline(in, line)) throw InputError("CSV: a quoted field is not closed");
      cell += '\n';
      i = static_cast<std::size_t>(-1);
      continue;
    }
    const char c = line[i];
    if (quoted) {
      if (c != '"') {
        cell += c;
      } else if (i + 1 < line.size() && line[i + 1] == '"') {
        cell += '"';
        ++i;
      } else {
        quoted = false;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      cells.push_back(std::move(cell));
      cell.clear();
    } else if (!(c == '\r' && i + 1 == line.size())) {
      cell += c;
    }
  }
  cells.push_back(std::move(cell));
  return true;
}

std::vector<std::string> splitCsvLine(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> cells;
  readCsvRecord(in, cells);
  return cells;
}

}  // namespace panflow::io

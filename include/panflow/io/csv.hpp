// CSV output of numeric tables (measures, time series). The first line holds
// the column names; every value is printed in the shortest form that reads
// back to the same double (std::to_chars), NaN as "nan", infinities as "inf"
// and "-inf". The file appears only on commit() (AtomicFile).
#pragma once

#include <initializer_list>
#include <istream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "panflow/io/atomic_file.hpp"

namespace panflow::io {

// The unit of a column panflow writes ("s", "rad/s", "m", ...; "" for
// counts, ratios, flags and labels), from one table of every column name
// (docs/outputs.md lists them); "?" for a name the table does not know (the
// tests check that every file panflow writes has none).
std::string columnUnit(const std::string& column);

// The comment lines every CSV panflow writes starts with (pandas skips them
// with comment="#"; readCsv and the Python reader skip them too):
//   # <provenance>                          (io/provenance.hpp, if not empty)
//   # <note>                                (each of `notes`: what the table covers)
//   # units: time=s, omega_t=rad/s, events_pair=, ...
std::string csvPreamble(const std::vector<std::string>& columns, const std::string& provenance,
                        const std::vector<std::string>& notes = {});

class CsvWriter {
 public:
  // Throws panflow::Error if there are no columns or a name is empty or
  // contains a comma, quote or line break (names are written unquoted).
  // `provenance` "" = provenanceLine()
  // (version and command line, no scene hash); `notes`: comment lines
  // between it and the units (csvPreamble).
  CsvWriter(const std::string& path, std::vector<std::string> columns,
            const std::string& provenance = "", const std::vector<std::string>& notes = {});

  // One row; throws panflow::Error if the value count differs from the
  // column count.
  void row(std::initializer_list<double> values) {
    row(std::span<const double>(values.begin(), values.size()));
  }
  void row(std::span<const double> values);
  void row(const std::vector<double>& values) { row(std::span<const double>(values)); }

  void commit();

  const std::vector<std::string>& columns() const { return columns_; }
  std::size_t rowCount() const { return rows_; }
  const std::string& path() const { return file_.path(); }

 private:
  AtomicFile file_;
  std::vector<std::string> columns_;
  std::size_t rows_ = 0;
  std::string line_;  // reused formatting buffer
};

// A text cell of a CSV file as RFC 4180 writes it: a text holding a comma,
// quote or line break in double quotes, each quote doubled; any other text
// as it is (an empty text is an empty cell, which readers take as missing).
std::string csvLabel(std::string_view text);

// Reads one record (RFC 4180: a quoted cell may hold commas, doubled quotes
// and line breaks; a trailing '\r' is dropped) into `cells`. False at the end
// of the input; throws InputError if a quoted cell is not closed.
bool readCsvRecord(std::istream& in, std::vector<std::string>& cells);

// The cells of one record given as one line.
std::vector<std::string> splitCsvLine(const std::string& line);

// Shortest round-trip text of a double as CsvWriter writes it.
std::string formatCsvNumber(double v);

struct CsvTable {
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
};

// Reads a file written by CsvWriter (numeric cells only, no quoting; "nan",
// "inf", "-inf" accepted; leading "#" comment lines skipped). Throws InputError naming file and
// line on a malformed cell or a row with the wrong number of cells.
CsvTable readCsv(const std::string& path);

}  // namespace panflow::io

// panflow chart and panflow stability end to end on tiny configurations:
// the files, the comparison with the reference, and each failure case
// producing its diagnosis.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "cli_helpers.hpp"
#include "panflow/io/csv.hpp"
#include "panflow/io/png.hpp"

using namespace cli_test;

namespace {

// Rows of a CSV, as maps from column name to cell.
std::vector<std::map<std::string, std::string>> table(const fs::path& path) {
  std::istringstream in(csvTable(path));
  std::vector<std::string> header, cells;
  std::vector<std::map<std::string, std::string>> rows;
  panflow::io::readCsvRecord(in, header);
  while (panflow::io::readCsvRecord(in, cells)) {
    EXPECT_EQ(cells.size(), header.size());
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < std::min(cells.size(), header.size()); ++i)
      row[header[i]] = cells[i];
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

TEST(Chart, QuickChartComparesEverySettingWithTheReference) {
  const fs::path out = freshDir("chart");
  const Result r = run(std::string(PANFLOW_BINARY) + " chart --quick -j 2 --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto rows = table(out / "chart.csv");
  ASSERT_EQ(rows.size(), 2u * 6u);  // 2 state points x 6 settings
  int references = 0, dem = 0;
  for (const auto& row : rows) {
    ASSERT_EQ(row.at("status"), "completed") << row.at("setting");
    const double cost = std::stod(row.at("wall_seconds_per_simulated_second"));
    EXPECT_GT(cost, 0);
    if (row.at("is_reference") == "1") {
      ++references;
      // The reference against itself: no error, and a positive standard error.
      EXPECT_EQ(std::stod(row.at("error_omega_t")), 0);
      EXPECT_EQ(std::stod(row.at("error_azimuth_deg")), 0);
      EXPECT_GT(std::stod(row.at("reference_se_omega_t")), 0);
    } else {
      EXPECT_TRUE(std::isfinite(std::stod(row.at("error_omega_r")))) << row.at("setting");
      EXPECT_TRUE(std::isfinite(std::stod(row.at("error_azimuth_deg")))) << row.at("setting");
    }
    if (row.at("method") == "dem") ++dem;
    // Its progress line names the setting: the point's lines differ only there.
    // (chart.csv writes the commas of a label as ';'.)
    std::string setting = row.at("setting");
    std::replace(setting.begin(), setting.end(), ';', ',');
    EXPECT_NE(r.output.find(setting + " at f = " + row.at("frequency") +
                            " Hz, alpha = " + row.at("alpha_deg") + " deg: "),
              std::string::npos)
        << row.at("setting") << "\n"
        << r.output;
  }
  EXPECT_EQ(references, 2);
  EXPECT_EQ(dem, 4);
  // The DEM runs record time steps as their work and ran their own method.
  const std::string dem_summary = slurp(out / "runs" / "heap__dem" / "summary.toml");
  EXPECT_NE(dem_summary.find("method = \"dem\""), std::string::npos);
  const panflow::Image figure = panflow::io::readPng((out / "chart.png").string());
  EXPECT_GT(figure.width, 800);
  EXPECT_NE(slurp(out / "chart.md").find("| DEM (defaults) |"), std::string::npos);
  fs::remove_all(out);
}

TEST(Stability, EachFailureCaseStopsWithItsDiagnosis) {
  const fs::path out = freshDir("stability");
  const Result r = run(std::string(PANFLOW_BINARY) +
                       " stability --quick --f 5,25 --duration 0.6 -j 2 -q --out " + out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  std::map<std::pair<std::string, std::string>, std::map<std::string, std::string>> cell;
  for (const auto& row : table(out / "stability.csv"))
    cell[{row.at("setting"), row.at("frequency")}] = row;
  ASSERT_EQ(cell.size(), 9u * 2u);
  auto status = [&](const std::string& setting, const std::string& f) {
    return cell.at({setting, f}).at("status");
  };
  auto note = [&](const std::string& setting, const std::string& f) {
    return cell.at({setting, f}).at("note");
  };
  // The model's safety nets hold at 25 Hz; at 5 Hz the heap's enduring
  // contacts make the event rate explode (slow, not wrong).
  EXPECT_EQ(status("model: e(v) and TC 2 µs", "25"), "valid");
  EXPECT_EQ(status("model: e(v) and TC 2 µs", "5"), "slow");
  EXPECT_NE(note("model: e(v) and TC 2 µs", "5").find("enduring contacts"), std::string::npos);
  // Constant restitution without the TC model: inelastic collapse.
  EXPECT_EQ(status("constant e and no TC", "25"), "failed");
  EXPECT_EQ(cell.at({"constant e and no TC", "25"}).at("failure_kind"), "storm");
  EXPECT_NE(note("constant e and no TC", "25").find("event storm"), std::string::npos);
  // Low bottom restitution without the TC model: round-off at the bottom.
  EXPECT_EQ(status("ε_b = 0.4 and no TC", "25"), "failed");
  EXPECT_NE(note("ε_b = 0.4 and no TC", "25").find("bottom"), std::string::npos);
  // DEM: a step near the contact time, and a spring too soft for the bed.
  EXPECT_EQ(status("dt = t_c/1.5", "25"), "failed");
  EXPECT_NE(note("dt = t_c/1.5", "25").find("too large"), std::string::npos);
  EXPECT_EQ(status("soft k = 300 N/m", "25"), "failed");
  EXPECT_NE(note("soft k = 300 N/m", "25").find("too soft"), std::string::npos);
  EXPECT_EQ(status("defaults (dt = t_c/25)", "25"), "valid");
  EXPECT_TRUE(fs::exists(out / "stability.png"));
  fs::remove_all(out);
}

// Sweep grid parsing, per-point result files and the combined CSV.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "panflow/core/error.hpp"
#include "panflow/io/sweep_io.hpp"

using namespace panflow;
namespace fs = std::filesystem;

namespace {
std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
std::string errorOf(const std::string& text, bool periodic) {
  try {
    io::parseSweepAxis(text, "--f", periodic);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
// A point written to a temporary file and read back (the file removed).
std::optional<io::StoredResult> roundTrip(const analysis::StatePointResult& r,
                                          const std::string& name) {
  const fs::path path =
      fs::temp_directory_path() / ("panflow_" + name + "_" + std::to_string(getpid()) + ".toml");
  io::writeStatePointResult(path.string(), r, 1);
  auto back = io::readStatePointResult(path.string());
  fs::remove(path);
  return back;
}
}  // namespace

TEST(SweepAxis, RangeIncludesBothEnds) {
  const auto f = io::parseSweepAxis("5:55:15", "--f", false);
  ASSERT_EQ(f.size(), 15u);
  EXPECT_DOUBLE_EQ(f.front(), 5);
  EXPECT_DOUBLE_EQ(f.back(), 55);
  EXPECT_NEAR(f[1] - f[0], 50.0 / 14, 1e-12);
}

TEST(SweepAxis, FullTurnOfAlphaDropsTheRepeatedEnd) {
  const auto a = io::parseSweepAxis("0:360:24", "--alpha", true);
  ASSERT_EQ(a.size(), 24u);
  EXPECT_DOUBLE_EQ(a[1], 15);
  EXPECT_DOUBLE_EQ(a.back(), 345);
  // Not a whole turn: both ends kept.
  const auto b = io::parseSweepAxis("0:180:5", "--alpha", true);
  ASSERT_EQ(b.size(), 5u);
  EXPECT_DOUBLE_EQ(b.back(), 180);
}

TEST(SweepAxis, ListsAreSortedAndSingleCountGivesStart) {
  EXPECT_EQ(io::parseSweepAxis("27,23.4,25.5", "--f", false),
            (std::vector<double>{23.4, 25.5, 27}));
  EXPECT_EQ(io::parseSweepAxis("25.5:99:1", "--f", false), (std::vector<double>{25.5}));
}

TEST(SweepAxis, BadTextNamesOptionAndWhatIsValid) {
  EXPECT_NE(errorOf("5:55", false).find("start:stop:count"), std::string::npos);
  EXPECT_NE(errorOf("5:x:3", false).find("\"x\" is not a number"), std::string::npos);
  EXPECT_NE(errorOf("5:55:2.5", false).find("whole number"), std::string::npos);
  EXPECT_NE(errorOf("1,2,2", false).find("appears twice"), std::string::npos);
  EXPECT_NE(errorOf("1,2,2", false).find("--f"), std::string::npos);
}

TEST(SweepResult, RoundTripsEveryValueExactly) {
  analysis::StatePointResult r;
  r.frequency = 23.4;
  r.alpha_deg = 144;
  r.regime = analysis::Regime::Toroidal;
  r.tangential = analysis::Tangential::Against;
  r.radial = analysis::Radial::Inward;
  r.reason = "omega_r = -1.5 \"quoted\"\nsecond line";
  r.omega_t = -2.2345678901234567;
  r.omega_r_se = 1.0 / 3;
  r.granular_temperature = std::nan("");
  r.periods = 204;
  r.wall_seconds = 12.5;
  r.replicas = 3;
  r.two_roll_margin = -std::numeric_limits<double>::infinity();
  r.v_radial_upper_outer = -0.0123456789;
  r.omega_r_replica_se = 0.25;
  const fs::path path =
      fs::temp_directory_path() / ("panflow_result_" + std::to_string(getpid()) + ".toml");
  io::writeStatePointResult(path.string(), r, 0xfedcba9876543210ull);
  const auto back = io::readStatePointResult(path.string());
  ASSERT_TRUE(back);
  EXPECT_EQ(back->scene_hash, 0xfedcba9876543210ull);
  EXPECT_EQ(back->result.reason, r.reason);
  EXPECT_EQ(back->result.status, analysis::RunStatus::Completed);
  EXPECT_EQ(back->result.regime, analysis::Regime::Toroidal);
  EXPECT_EQ(back->result.tangential, analysis::Tangential::Against);
  EXPECT_EQ(back->result.radial, analysis::Radial::Inward);
  EXPECT_EQ(back->result.omega_t, r.omega_t);  // bit for bit
  EXPECT_EQ(back->result.omega_r_se, r.omega_r_se);
  EXPECT_TRUE(std::isnan(back->result.granular_temperature));
  EXPECT_EQ(back->result.periods, 204);
  EXPECT_EQ(back->result.wall_seconds, 12.5);
  EXPECT_EQ(back->result.replicas, 3);
  EXPECT_EQ(back->result.two_roll_margin, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(back->result.v_radial_upper_outer, r.v_radial_upper_outer);
  EXPECT_EQ(back->result.omega_r_replica_se, 0.25);
  fs::remove(path);
  EXPECT_FALSE(io::readStatePointResult(path.string()));
}

TEST(SweepResult, CorruptFileIsAnErrorNamingIt) {
  const fs::path path =
      fs::temp_directory_path() / ("panflow_bad_" + std::to_string(getpid()) + ".toml");
  std::ofstream(path) << "status = \"completed\"\n";  // no scene_hash
  try {
    io::readStatePointResult(path.string());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(path.string()), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("scene_hash"), std::string::npos);
  }
  fs::remove(path);
}

TEST(SweepResult, AFailedPointReadsBackWithoutARegime) {
  analysis::StatePointResult r;
  r.status = analysis::RunStatus::Failed;
  r.failure = "[storm] too many events";
  const auto back = roundTrip(r, "failed");
  ASSERT_TRUE(back);
  EXPECT_EQ(back->result.status, analysis::RunStatus::Failed);
  EXPECT_FALSE(back->result.regime.has_value());
  EXPECT_FALSE(back->result.tangential.has_value());
  EXPECT_FALSE(back->result.radial.has_value());
  // The kind is kept only in the diagnosis' "[storm]" and read back from it.
  EXPECT_EQ(back->result.failure_kind, FailureKind::Storm);
  EXPECT_EQ(back->result.failure, "[storm] too many events");
}

TEST(SweepResult, AStoredFailureWithoutAKindReadsBackAsTheGenericKind) {
  analysis::StatePointResult r;
  r.status = analysis::RunStatus::Failed;
  r.failure = "replica 2 (seed 8): [storm] too many events";
  const auto back = roundTrip(r, "failed_generic");
  ASSERT_TRUE(back);
  EXPECT_EQ(back->result.failure_kind, FailureKind::Failed);
}

TEST(SweepResult, ACompletedPointHasNoFailureKind) {
  analysis::StatePointResult r;
  const auto back = roundTrip(r, "completed");
  ASSERT_TRUE(back);
  EXPECT_FALSE(back->result.failure_kind.has_value());
}

TEST(SweepResult, AnUnknownRegimeIsAnErrorNamingFileKeyValueAndTheValidNames) {
  analysis::StatePointResult r;
  r.regime = analysis::Regime::Heap;
  const fs::path path =
      fs::temp_directory_path() / ("panflow_regime_" + std::to_string(getpid()) + ".toml");
  io::writeStatePointResult(path.string(), r, 1);
  std::string text = slurp(path);
  const std::string line = "regime = \"heap\"";
  ASSERT_NE(text.find(line), std::string::npos) << text;
  text.replace(text.find(line), line.size(), "regime = \"heaps\"");
  std::ofstream(path) << text;
  try {
    io::readStatePointResult(path.string());
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find(path.string() + ": regime = \"heaps\""), std::string::npos) << what;
    EXPECT_NE(what.find("heap, toroidal, two-roll, gas, borderline"), std::string::npos) << what;
  }
  fs::remove(path);
}

TEST(SweepCsv, HasNoWallTimeAndOneRowPerPoint) {
  std::vector<analysis::StatePointResult> points(2);
  points[0].frequency = 8;
  points[0].regime = analysis::Regime::Heap;
  points[0].wall_seconds = 1.25;
  points[1].frequency = 50;
  points[1].status = analysis::RunStatus::Failed;
  const fs::path path =
      fs::temp_directory_path() / ("panflow_sweep_" + std::to_string(getpid()) + ".csv");
  io::writeSweepCsv(path.string(), points);
  const std::string text = slurp(path);
  EXPECT_EQ(text.find("wall"), std::string::npos);
  std::istringstream lines(text);
  std::string provenance, units, header, row1, row2, extra;
  std::getline(lines, provenance), std::getline(lines, units);
  EXPECT_EQ(provenance.rfind("# panflow ", 0), 0u) << provenance;
  EXPECT_EQ(units.rfind("# units: frequency=Hz, alpha_deg=deg, status=, ", 0), 0u) << units;
  EXPECT_EQ(units.find('?'), std::string::npos) << units;  // every column has its unit
  std::getline(lines, header), std::getline(lines, row1), std::getline(lines, row2);
  EXPECT_FALSE(std::getline(lines, extra));
  EXPECT_EQ(row1.rfind("8,0,completed,heap,", 0), 0u) << row1;
  EXPECT_EQ(row2.rfind("50,0,failed,,", 0), 0u) << row2;  // no regime: an empty cell
  // Same number of cells in every line.
  auto cells = [](const std::string& s) { return std::count(s.begin(), s.end(), ','); };
  EXPECT_EQ(cells(header), cells(row1));
  EXPECT_EQ(cells(header), cells(row2));
  // The columns added later come after the older ones (whose places stay).
  EXPECT_LT(header.find(",events,"), header.find(",replicas,")) << header;
  EXPECT_EQ(header.substr(header.size() - std::string(",v_radial_upper_outer_se").size()),
            ",v_radial_upper_outer_se")
      << header;
  fs::remove(path);
}

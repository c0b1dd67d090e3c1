// run.fidelity / run.error_target: the cheapest chart setting that meets the
// purpose at the nearest chart point is picked, applied and explained.
#include <gtest/gtest.h>
#include <toml++/toml.h>

#include "cli_helpers.hpp"

using namespace cli_test;

namespace {

// A chart with one state point: the DEM is cheapest and within 2 SE, smooth
// spheres cheaper still but in another regime, the exact method dearest.
fs::path writeChart(const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path path = dir / "chart.csv";
  std::ofstream(path)
      << "point,frequency,alpha_deg,setting,method,is_reference,status,failure_kind,same_regime,"
         "wall_seconds_per_simulated_second,work_per_wall_second,error_omega_t,error_omega_r,"
         "error_com_height,error_azimuth_deg,reference_se_omega_t,reference_se_omega_r,"
         "reference_se_com_height,reference_se_azimuth_deg\n"
         "p,25,144,event-driven "
         "reference,event-driven,1,completed,-,1,3,1e6,0,0,0,0,0.1,0.1,1e-4,1\n"
         "p,25,144,event-driven "
         "(exact),event-driven,0,completed,-,1,2,1e6,0.05,0.05,1e-4,1,0.1,0.1,1e-4,1\n"
         "p,25,144,DEM (defaults),dem,0,completed,-,1,1,1e5,0.15,0.15,1e-4,1,0.1,0.1,1e-4,1\n"
         "p,25,144,smooth spheres (no "
         "spin),event-driven,0,completed,-,0,0.5,1e6,3,1,1e-3,5,0.1,0.1,1e-4,1\n"
         "far,80,0,DEM (defaults),dem,0,completed,-,1,0.1,1e5,0,0,0,0,0.1,0.1,1e-4,1\n";
  return path;
}

toml::table simulate(const fs::path& chart, const std::string& purpose, const fs::path& out) {
  const Result r =
      run(std::string(PANFLOW_BINARY) +
          " simulate -q --set physics.particles=200 --set 'physics.pan_radius=\"5 sigma\"' "
          "--duration 0.3 --set drive.frequency=26 --set drive.phase_shift_deg=150 "
          "--set 'run.chart=\"" +
          chart.string() + "\"' " + purpose + " --out " + out.string());
  EXPECT_EQ(r.status, 0) << r.output;
  return toml::parse_file((out / "summary.toml").string());
}

}  // namespace

TEST(Fidelity, PreviewPicksTheCheapestSettingInTheSameRegime) {
  const fs::path dir = freshDir("fidelity_preview");
  const toml::table t = simulate(writeChart(dir), "--set run.fidelity=preview", dir / "run");
  EXPECT_EQ(t["fidelity_choice"].value_or(std::string()), "DEM (defaults)");
  EXPECT_EQ(t["method"].value_or(std::string()), "dem");  // and it was applied
  const std::string reason = t["fidelity_reason"].value_or(std::string());
  EXPECT_NE(reason.find("'p'"), std::string::npos) << reason;  // the nearest point, not 'far'
  fs::remove_all(dir);
}

TEST(Fidelity, MeasurementNeedsTheTwoSeBandAndFallsBackToExact) {
  const fs::path dir = freshDir("fidelity_measure");
  // DEM's 0.15 rad/s errors are inside 2 SE = 0.2 rad/s (and its height
  // error inside 2 SE): the cheaper DEM is picked.
  toml::table t = simulate(writeChart(dir), "--set run.fidelity=measurement", dir / "a");
  EXPECT_EQ(t["fidelity_choice"].value_or(std::string()), "DEM (defaults)");
  // An error target below every setting's error: the exact method as given.
  t = simulate(writeChart(dir), "--set run.error_target=0.01", dir / "b");
  EXPECT_EQ(t["fidelity_choice"].value_or(std::string()), "event-driven (exact)");
  EXPECT_EQ(t["method"].value_or(std::string()), "event-driven");
  EXPECT_NE(t["fidelity_reason"].value_or(std::string()).find("no cheaper setting"),
            std::string::npos);
  // A target the exact run meets but DEM does not.
  t = simulate(writeChart(dir), "--set run.error_target=0.1", dir / "c");
  EXPECT_EQ(t["fidelity_choice"].value_or(std::string()), "event-driven (exact)");
  fs::remove_all(dir);
}

// A setting whose name holds a comma, as chart.csv quotes it (RFC 4180) and as
// charts of earlier versions spelled it (';' for the comma).
TEST(Fidelity, ASettingNamedWithACommaIsFoundInTheChart) {
  const fs::path dir = freshDir("fidelity_comma");
  for (const std::string setting : {"\"DEM, dt = t_c/10\"", "DEM; dt = t_c/10"}) {
    const fs::path chart = writeChart(dir);
    std::ofstream(chart, std::ios::app)
        << "p,25,144," << setting << ",dem,0,completed,,1,0.2,1e5,0.1,0.1,1e-4,1,0.1,0.1,1e-4,1\n";
    const toml::table t = simulate(chart, "--set run.fidelity=preview", dir / "run");
    EXPECT_EQ(t["fidelity_choice"].value_or(std::string()),
              setting == "DEM; dt = t_c/10" ? setting : "DEM, dt = t_c/10");
    EXPECT_EQ(t["method"].value_or(std::string()), "dem");
    fs::remove_all(dir / "run");
  }
  fs::remove_all(dir);
}

TEST(Fidelity, UnreadableChartNamesTheKey) {
  const Result r = run(std::string(PANFLOW_BINARY) +
                       " simulate -q --duration 0.1 --set run.fidelity=figure --set "
                       "'run.chart=\"/nonexistent/c.csv\"'");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("run.chart"), std::string::npos) << r.output;
}

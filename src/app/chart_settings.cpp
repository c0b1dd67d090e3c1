#include "chart_settings.hpp"

#include <cmath>
#include <filesystem>

#include "panflow/io/csv.hpp"

namespace panflow::app {

io::Scene ChartPoint::load() const {
  return io::loadSceneOrDefault(scene, sets);
}

namespace {

const std::vector<std::string> kQuickBed = {"physics.particles=300",
                                            "physics.pan_radius=\"6 sigma\""};

ChartPoint statePoint(const std::string& label, const std::string& slug, double f, double alpha,
                      std::vector<std::string> sets, bool quick) {
  if (quick) sets.insert(sets.begin(), kQuickBed.begin(), kQuickBed.end());
  sets.push_back(io::setting("drive.frequency", f));
  sets.push_back(io::setting("drive.phase_shift_deg", alpha));
  return {label, slug, "", sets};
}

}  // namespace

std::vector<ChartPoint> chartPoints(const std::vector<std::string>& scenes,
                                    const std::vector<std::string>& sets, bool quick) {
  std::vector<ChartPoint> points;
  if (!scenes.empty()) {
    for (const std::string& s : scenes) {
      const std::string stem = std::filesystem::path(s).stem().string();
      std::vector<std::string> all = sets;
      if (quick) all.insert(all.begin(), kQuickBed.begin(), kQuickBed.end());
      points.push_back({stem, stem, s, all});
    }
    return points;
  }
  if (quick) {
    points.push_back(statePoint("heap", "heap", 10, 144, sets, true));
    points.push_back(statePoint("toroidal inward", "toroidal_inward", 25, 144, sets, true));
    return points;
  }
  points.push_back(statePoint("heap", "heap", 10, 144, sets, false));
  points.push_back(statePoint("toroidal inward", "toroidal_inward", 25.5, 144, sets, false));
  points.push_back(statePoint("toroidal outward", "toroidal_outward", 25, 0, sets, false));
  points.push_back(statePoint("gas", "gas", 140, 144, sets, false));
  return points;
}

std::vector<ChartSetting> chartSettings(const io::Scene& base, double reference_factor,
                                        bool quick) {
  const io::Method ed = io::Method::EventDriven, dem = io::Method::Dem;
  std::vector<ChartSetting> s;
  s.push_back({"event-driven reference",
               "reference",
               ed,
               {io::setting("run.seed", base.run.seed + 1000)},
               reference_factor,
               true});
  s.push_back({"event-driven (exact)", "exact", ed, {}, 1, false});
  s.push_back({"root tolerance 1e-6 σ", "root_1e-6", ed, {"engine.root_tolerance=1e-6"}, 1, false});
  if (!quick) {
    s.push_back(
        {"root tolerance 1e-3 σ", "root_1e-3", ed, {"engine.root_tolerance=1e-3"}, 1, false});
    s.push_back(
        {"vertical side wall", "vertical_wall", ed, {"physics.vertical_wall=true"}, 1, false});
    s.push_back(
        {"small-angle bottom", "small_angle", ed, {"physics.small_angle_bottom=true"}, 1, false});
  }
  s.push_back({"smooth spheres (no spin)", "smooth", ed, {"physics.spin=false"}, 1, false});
  // A longer TC time (physics.tc_time, the resting-contact treatment): more
  // collisions of particles in enduring contact are elastic, so a heap costs
  // fewer events (docs/benchmarks.md).
  if (!quick) {
    s.push_back({"TC time 2e-5 s", "tc_2e-5", ed, {"physics.tc_time=2e-5"}, 1, false});
    s.push_back({"TC time 1e-4 s", "tc_1e-4", ed, {"physics.tc_time=1e-4"}, 1, false});
    // The TC lift speed (physics.tc_lift_speed, 1e-5 m/s): what switching it
    // off and a hundred times the default cost (docs/model-choices.md).
    s.push_back({"TC lift speed off", "lift_0", ed, {"physics.tc_lift_speed=0"}, 1, false});
    s.push_back(
        {"TC lift speed 1e-3 m/s", "lift_1e-3", ed, {"physics.tc_lift_speed=1e-3"}, 1, false});
  }
  if (!quick) {
    // Same bed depth with 0.7 R: N scales with the area.
    const long n = std::lround(base.sim.particles * 0.49);
    s.push_back({"smaller pan 0.7 R, same depth",
                 "small_pan",
                 ed,
                 {io::setting("physics.particles", n),
                  io::setting("physics.pan_radius", 0.7 * base.sim.pan.radius)},
                 1,
                 false});
    s.push_back({"shorter run (3/4)", "short", ed, {}, 0.75, false});
  }
  s.push_back({"DEM (defaults)", "dem", dem, {"engine.method=\"dem\""}, 1, false});
  s.push_back({"DEM, dt = t_c/10",
               "dem_dt10",
               dem,
               {"engine.method=\"dem\"", "dem.steps_per_contact=10"},
               1,
               false});
  if (!quick) {
    s.push_back({"DEM, soft k = 5e3",
                 "dem_soft",
                 dem,
                 {"engine.method=\"dem\"", "dem.stiffness=5e3"},
                 1,
                 false});
    s.push_back({"DEM, stiff k = 8e4",
                 "dem_stiff",
                 dem,
                 {"engine.method=\"dem\"", "dem.stiffness=8e4"},
                 1,
                 false});
    s.push_back({"DEM, Hertz",
                 "dem_hertz",
                 dem,
                 {"engine.method=\"dem\"", "dem.model=\"hertz\""},
                 1,
                 false});
  }
  return s;
}

}  // namespace panflow::app

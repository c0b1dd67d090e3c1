// Scene parser (src/io/scene.cpp): defaults (model.md M4), units, inheritance,
// overrides, error messages and the resolved-TOML round trip.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <initializer_list>
#include <iomanip>
#include <random>
#include <sstream>
#include <string>

#include "panflow/core/error.hpp"
#include "panflow/io/scene.hpp"

namespace panflow::io {
namespace {

namespace fs = std::filesystem;

const fs::path kScenes = fs::path(PANFLOW_SOURCE_DIR) / "scenes";

// A fresh directory for scene files that inherit from each other.
class SceneFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    dir_ = fs::temp_directory_path() / ("panflow_test_scene_" + std::to_string(rd()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
  }
  fs::path dir_;
};

// The InputError message of f(), or a test failure if it does not throw one.
std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError";
  return "";
}

void expectContains(const std::string& message, std::initializer_list<std::string> parts) {
  for (const std::string& p : parts)
    EXPECT_NE(message.find(p), std::string::npos) << "'" << p << "' not in: " << message;
}

void expectSameScene(const Scene& a, const Scene& b) {
  EXPECT_EQ(a.name, b.name);
  EXPECT_EQ(a.description, b.description);
  const auto &ma = a.sim.material, &mb = b.sim.material;
  EXPECT_EQ(ma.sigma, mb.sigma);
  EXPECT_EQ(ma.mass, mb.mass);
  EXPECT_EQ(ma.gravity, mb.gravity);
  EXPECT_EQ(ma.restitution, mb.restitution);
  EXPECT_EQ(ma.bottom_restitution, mb.bottom_restitution);
  EXPECT_EQ(ma.wall_restitution, mb.wall_restitution);
  EXPECT_EQ(ma.friction, mb.friction);
  EXPECT_EQ(ma.beta0, mb.beta0);
  EXPECT_EQ(ma.velocity_dependent_restitution, mb.velocity_dependent_restitution);
  const auto &pa = a.sim.pan, &pb = b.sim.pan;
  EXPECT_EQ(pa.radius, pb.radius);
  EXPECT_EQ(pa.orbit_radius, pb.orbit_radius);
  EXPECT_EQ(pa.tilt, pb.tilt);
  EXPECT_EQ(pa.has_lid, pb.has_lid);
  EXPECT_EQ(pa.lid_height, pb.lid_height);
  EXPECT_EQ(pa.frequency, pb.frequency);
  EXPECT_EQ(pa.phase_shift, pb.phase_shift);
  EXPECT_EQ(pa.drive_start, pb.drive_start);
  const auto &ea = a.sim.engine, &eb = b.sim.engine;
  EXPECT_EQ(ea.validate, eb.validate);
  EXPECT_EQ(ea.overlap_tolerance, eb.overlap_tolerance);
  EXPECT_EQ(ea.storm_window, eb.storm_window);
  EXPECT_EQ(ea.storm_events, eb.storm_events);
  EXPECT_EQ(ea.horizon_fraction, eb.horizon_fraction);
  EXPECT_EQ(ea.root_tolerance, eb.root_tolerance);
  EXPECT_EQ(ea.cell_factor, eb.cell_factor);
  EXPECT_EQ(ea.reference_queue, eb.reference_queue);
  EXPECT_EQ(a.sim.particles, b.sim.particles);
  EXPECT_EQ(a.run.settle_time, b.run.settle_time);
  EXPECT_EQ(a.run.duration, b.run.duration);
  EXPECT_EQ(a.run.snapshot_interval, b.run.snapshot_interval);
  EXPECT_EQ(a.run.seed, b.run.seed);
  EXPECT_EQ(a.run.initial, b.run.initial);
  EXPECT_EQ(a.run.initial_frame, b.run.initial_frame);
  EXPECT_EQ(a.run.fill_fraction, b.run.fill_fraction);
  EXPECT_EQ(a.output.snapshots, b.output.snapshots);
  EXPECT_EQ(a.output.snapshot_stride, b.output.snapshot_stride);
  EXPECT_EQ(a.output.measures, b.output.measures);
}

// The struct defaults, with the drive starting after the settle.
Scene structDefaults(const std::string& name) {
  Scene s;
  s.name = name;
  s.sim.pan.drive_start = s.run.settle_time;
  return s;
}

// --- defaults ---------------------------------------------------------------

TEST(Scene, DefaultSceneIsTheStructDefaults) {
  const Scene d = defaultScene();
  Scene expected = structDefaults("default");
  expected.description = d.description;
  expectSameScene(d, expected);
  EXPECT_EQ(d.source, "<built-in default>");
  EXPECT_FALSE(d.description.empty());
}

TEST(Scene, DefaultSceneHasTheM4Values) {
  const Scene d = defaultScene();
  const double sigma = d.sim.material.sigma;
  EXPECT_DOUBLE_EQ(sigma, 0.0115);
  EXPECT_DOUBLE_EQ(d.sim.material.mass, 0.9e-3);
  EXPECT_EQ(d.sim.particles, 2175);
  EXPECT_DOUBLE_EQ(d.sim.pan.radius / sigma, 12.5);
  EXPECT_DOUBLE_EQ(d.sim.pan.orbit_radius / sigma, 0.5);
  EXPECT_DOUBLE_EQ(d.sim.pan.lid_height / sigma, 20.0);
  EXPECT_DOUBLE_EQ(d.sim.pan.tilt, 1.5 * kPi / 180);
  EXPECT_DOUBLE_EQ(d.sim.pan.frequency, 25.5);
  EXPECT_DOUBLE_EQ(d.sim.pan.phase_shift, 144 * kPi / 180);
  EXPECT_DOUBLE_EQ(d.sim.material.restitution, 0.6);
  EXPECT_DOUBLE_EQ(d.sim.material.bottom_restitution, 0.8);
  EXPECT_DOUBLE_EQ(d.sim.material.wall_restitution, 1.0);
  EXPECT_DOUBLE_EQ(d.sim.material.friction, 0.5);
  EXPECT_DOUBLE_EQ(d.sim.material.beta0, 0.35);
  EXPECT_DOUBLE_EQ(d.run.duration, 4.0);  // M4: 2 s transient, then 2 s of averaging
  EXPECT_DOUBLE_EQ(d.run.settle_time, 0.1);
  EXPECT_DOUBLE_EQ(d.sim.pan.drive_start, 0.1);
}

TEST(Scene, EmptySceneGivesTheStructDefaults) {
  expectSameScene(parseScene("", "empty.toml"), structDefaults("empty"));
  expectSameScene(parseScene("[physics]\n[drive]\n[run]\n[engine]\n[output]\n", "sections.toml"),
                  structDefaults("sections"));
}

TEST(Scene, DefaultFileMatchesTheBuiltInDefault) {
  const Scene file = loadScene((kScenes / "default.toml").string());
  const Scene builtin = defaultScene();
  EXPECT_EQ(file.name, "default");
  expectSameScene(file, builtin);
  EXPECT_EQ(resolvedSceneToml(file), resolvedSceneToml(builtin));
}

// --- values and units -------------------------------------------------------

TEST(Scene, LengthUnits) {
  const Scene s = parseScene(
      "[physics]\nsigma = \"1.2 cm\"\npan_radius = \"0.14 m\"\norbit_radius = \"3 mm\"\n"
      "lid_height = 1\n",
      "units.toml");
  EXPECT_EQ(s.sim.material.sigma, 0.012);
  EXPECT_EQ(s.sim.pan.radius, 0.14);
  EXPECT_EQ(s.sim.pan.orbit_radius, 0.003);
  EXPECT_EQ(s.sim.pan.lid_height, 1.0);  // an integer where a float is expected
  EXPECT_EQ(parseScene("physics.sigma = \"11.5 mm\"", "mm.toml").sim.material.sigma, 0.0115);
  const Scene greek = parseScene("physics.pan_radius = \"12.5\xCF\x83\"", "greek.toml");
  EXPECT_EQ(greek.sim.pan.radius, 12.5 * 0.0115);
}

TEST(Scene, SigmaUnitsFollowTheFinalSigma) {
  // Explicit sigma-unit lengths and the sigma-relative defaults (M4) both scale.
  const Scene s =
      parseScene("[physics]\npan_radius = \"10 sigma\"\n", "s.toml", {"physics.sigma=0.02"});
  EXPECT_DOUBLE_EQ(s.sim.pan.radius, 0.2);
  EXPECT_DOUBLE_EQ(s.sim.pan.orbit_radius, 0.01);
  EXPECT_DOUBLE_EQ(s.sim.pan.lid_height, 0.4);
  // Default scene with only sigma overridden: R stays 12.5 sigma.
  const Scene d = defaultScene({"physics.sigma=5 mm"});
  EXPECT_DOUBLE_EQ(d.sim.pan.radius, 12.5 * 0.005);
  // A length in metres does not scale.
  const Scene m = defaultScene({"physics.pan_radius=0.2", "physics.sigma=0.01"});
  EXPECT_EQ(m.sim.pan.radius, 0.2);
}

TEST_F(SceneFiles, SigmaUnitsInABaseFollowTheChildsSigma) {
  write("base.toml", "[physics]\npan_radius = \"20 sigma\"\n");
  const Scene s = loadScene(write("child.toml", "base = \"base.toml\"\nphysics.sigma = 0.01\n"));
  EXPECT_DOUBLE_EQ(s.sim.pan.radius, 0.2);
}

TEST(Scene, AnglesAreDegreesInTheFileAndRadiansInTheScene) {
  const Scene s = parseScene("physics.tilt_deg = 2\ndrive.phase_shift_deg = -216", "a.toml");
  EXPECT_DOUBLE_EQ(s.sim.pan.tilt, 2 * kPi / 180);
  EXPECT_DOUBLE_EQ(s.sim.pan.phase_shift, 144 * kPi / 180);  // normalised to [0, 2 pi)
  EXPECT_EQ(parseScene("drive.phase_shift_deg = 720", "b.toml").sim.pan.phase_shift, 0.0);
  const double p = parseScene("drive.phase_shift_deg = 1000.5", "c.toml").sim.pan.phase_shift;
  EXPECT_GE(p, 0.0);
  EXPECT_LT(p, 2 * kPi);
  EXPECT_NEAR(p, 280.5 * kPi / 180, 1e-12);
}

TEST(Scene, DriveStartsAfterTheSettle) {
  EXPECT_EQ(defaultScene({"run.settle_time=0.25"}).sim.pan.drive_start, 0.25);
}

TEST(Scene, NameIsTheFileStem) {
  EXPECT_EQ(parseScene("", "some/dir/my_scene.toml").name, "my_scene");
  EXPECT_EQ(parseScene("", "some/dir/my_scene.toml").source, "some/dir/my_scene.toml");
}

TEST_F(SceneFiles, InitialPathIsRelativeToTheSceneFile) {
  const Scene s = loadScene(write("sub/s.toml", "run.initial = \"../snap.pfs\"\n"));
  EXPECT_EQ(fs::path(s.run.initial), fs::absolute(dir_ / "snap.pfs").lexically_normal());
  EXPECT_EQ(parseScene("run.initial = \"random\"", "x.toml").run.initial, "random");
}

// --- inheritance and overrides ----------------------------------------------

TEST_F(SceneFiles, InheritanceAndOverrideOrder) {
  write("grand.toml",
        "description = \"grand\"\n[drive]\nfrequency = 10\n[run]\nseed = 1\nduration = 1\n"
        "[physics]\nparticles = 100\n");
  write("parent.toml", "base = \"grand.toml\"\n[drive]\nfrequency = 20\n[run]\nseed = 2\n");
  const std::string child = write(
      "child.toml", "base = \"parent.toml\"\ndescription = \"child\"\ndrive.frequency = 30\n");

  const Scene s = loadScene(child);
  EXPECT_EQ(s.sim.pan.frequency, 30.0);  // child over parent over grandparent
  EXPECT_EQ(s.run.seed, 2u);             // parent over grandparent
  EXPECT_EQ(s.run.duration, 1.0);        // grandparent only
  EXPECT_EQ(s.sim.particles, 100);
  EXPECT_EQ(s.description, "child");
  EXPECT_EQ(s.name, "child");

  // --set over the files, later --set over earlier.
  const Scene o = loadScene(child, {"drive.frequency=40", "run.seed=7", "drive.frequency=23.4"});
  EXPECT_EQ(o.sim.pan.frequency, 23.4);
  EXPECT_EQ(o.run.seed, 7u);
  EXPECT_EQ(o.run.duration, 1.0);
}

TEST_F(SceneFiles, DescriptionIsNotInherited) {
  write("a.toml", "description = \"the base\"\n");
  EXPECT_EQ(loadScene(write("b.toml", "base = \"a.toml\"\n")).description, "");
}

TEST(Scene, OverrideValuesAreTomlOrBareStrings) {
  const Scene s = defaultScene({"physics.pan_radius=33 sigma", "physics.lid=false",
                                "run.initial=\"random\"", "physics.particles = 15000"});
  EXPECT_DOUBLE_EQ(s.sim.pan.radius, 33 * 0.0115);
  EXPECT_FALSE(s.sim.pan.has_lid);
  EXPECT_EQ(s.run.initial, "random");
  EXPECT_EQ(s.sim.particles, 15000);
  EXPECT_EQ(defaultScene({"description=a b c"}).description, "a b c");
}

// --- errors -------------------------------------------------------------------

TEST(SceneErrors, UnknownKeyWithSuggestion) {
  const std::string m =
      errorOf([] { parseScene("[physics]\nsigma = 0.01\nradius = 0.1\n", "scenes/bad.toml"); });
  expectContains(m, {"scenes/bad.toml:3:", "unknown key 'physics.radius'",
                     "did you mean 'pan_radius'?", "valid keys: sigma, mass,"});
  // The right key in the wrong section.
  expectContains(errorOf([] { parseScene("[physics]\nfrequency = 3\n", "w.toml"); }),
                 {"w.toml:2:", "'physics.frequency'", "did you mean 'drive.frequency'?"});
}

TEST(SceneErrors, UnknownSection) {
  const std::string m = errorOf([] { parseScene("[drive]\n\n[render]\nwidth = 3\n", "r.toml"); });
  expectContains(m, {"r.toml:3:", "unknown section '[render]'", "valid sections: physics, drive"});
  expectContains(errorOf([] { parseScene("frequency = 3\n", "t.toml"); }),
                 {"t.toml:1:", "unknown key 'frequency'", "did you mean 'drive.frequency'?"});
}

TEST(SceneErrors, WrongType) {
  const std::string m =
      errorOf([] { parseScene("\n[physics]\nparticles = \"many\"\n", "t.toml"); });
  expectContains(
      m, {"t.toml:3:", "physics.particles = \"many\" has the wrong type: expected an integer"});
  expectContains(errorOf([] { parseScene("physics.particles = 20.5", "f.toml"); }),
                 {"f.toml:1:", "physics.particles = 20.5", "expected an integer"});
  expectContains(errorOf([] { parseScene("physics.lid = 1", "b.toml"); }),
                 {"b.toml:1:", "physics.lid = 1", "expected true or false"});
  expectContains(errorOf([] { parseScene("physics = 3", "p.toml"); }),
                 {"p.toml:1:", "physics = 3", "expected a table"});
  expectContains(errorOf([] { parseScene("physics.pan_radius = \"12 furlongs\"", "l.toml"); }),
                 {"l.toml:1:", "physics.pan_radius = \"12 furlongs\" is not a valid length",
                  "sigma, mm, cm or m"});
  expectContains(errorOf([] { parseScene("physics.sigma = \"1 sigma\"", "s.toml"); }),
                 {"s.toml:1:", "physics.sigma", "cannot be in sigma units"});
}

TEST(SceneErrors, OutOfRange) {
  const std::string m =
      errorOf([] { parseScene("[physics]\n\n\n\n\n\nrestitution = 1.5\n", "scenes/bad.toml"); });
  EXPECT_EQ(m, "scenes/bad.toml:7: physics.restitution = 1.5 is out of range: must be in (0, 1]");
  expectContains(errorOf([] { parseScene("physics.tilt_deg = 30", "t.toml"); }),
                 {"t.toml:1:", "physics.tilt_deg = 30", "must be in [0, 30) deg"});
  expectContains(errorOf([] { parseScene("run.seed = -1", "s.toml"); }),
                 {"s.toml:1:", "run.seed = -1", "must be >= 0"});
  expectContains(errorOf([] { parseScene("run.fill_fraction = 0.6", "f.toml"); }),
                 {"run.fill_fraction = 0.6", "must be in (0, 0.5]"});
  expectContains(errorOf([] { parseScene("drive.frequency = nan", "n.toml"); }),
                 {"drive.frequency = nan", "must be >= 0 Hz"});
  // Bounds in sigma are checked against the final sigma, and name the value's origin.
  expectContains(
      errorOf([] { parseScene("physics.pan_radius = 0.02\n", "r.toml", {"physics.sigma=0.03"}); }),
      {"r.toml:1:", "physics.pan_radius = 0.02", "must be > sigma (sigma = 0.03 m)"});
  expectContains(
      errorOf([] { parseScene("physics.lid_height = \"0.5 sigma\"\n", "h.toml"); }),
      {"h.toml:1:", "physics.lid_height = \"0.5 sigma\" (0.00575 m)", "must be > sigma"});
}

TEST(SceneErrors, BadValueIsAnErrorEvenWhenOverridden) {
  // Each file is checked on its own, not only the merged result.
  EXPECT_THROW(parseScene("physics.restitution = 2", "x.toml", {"physics.restitution=0.5"}),
               InputError);
}

TEST(SceneErrors, SyntaxErrorHasLineAndColumn) {
  const std::string m = errorOf([] { parseScene("[drive]\nfrequency = = 3\n", "syn.toml"); });
  // file:line:column (the second '='), then toml++'s description.
  EXPECT_EQ(m.rfind("syn.toml:2:13: TOML syntax error: ", 0), 0u) << m;
  EXPECT_GT(m.size(), std::string("syn.toml:2:13: TOML syntax error: ").size());
}

TEST_F(SceneFiles, MissingBase) {
  const std::string child = write("child.toml", "# comment\nbase = \"nope.toml\"\n");
  const std::string m = errorOf([&] { loadScene(child); });
  expectContains(m, {child + ":2:", "base = \"nope.toml\"", "cannot open base scene",
                     (dir_ / "nope.toml").generic_string()});
  expectContains(errorOf([&] { loadScene((dir_ / "absent.toml").string()); }),
                 {"cannot open scene file", "absent.toml"});
}

TEST_F(SceneFiles, BaseCycle) {
  write("a.toml", "base = \"b.toml\"\n");
  write("b.toml", "base = \"a.toml\"\n");
  const std::string m = errorOf([&] { loadScene((dir_ / "a.toml").string()); });
  expectContains(m, {"b.toml:1:", "inheritance cycle", "a.toml -> ", "b.toml -> "});
  write("self.toml", "\nbase = \"self.toml\"\n");
  expectContains(errorOf([&] { loadScene((dir_ / "self.toml").string()); }),
                 {"self.toml:2:", "inheritance cycle"});
}

TEST_F(SceneFiles, ErrorsInABaseNameTheBaseFile) {
  write("base.toml", "[drive]\nfrequency = -1\n");
  const std::string child = write("child.toml", "base = \"base.toml\"\n");
  expectContains(errorOf([&] { loadScene(child); }),
                 {"base.toml:2:", "drive.frequency = -1", "must be >= 0 Hz"});
}

TEST(SceneErrors, BadOverride) {
  expectContains(errorOf([] { defaultScene({"drive.frequncy=23.4"}); }),
                 {"--set drive.frequncy=23.4: unknown key 'drive.frequncy'",
                  "did you mean 'frequency'?", "valid keys: frequency, phase_shift_deg"});
  expectContains(
      errorOf([] { defaultScene({"drive.frequency=fast"}); }),
      {"--set drive.frequency=fast:", "drive.frequency = \"fast\"", "expected a number"});
  expectContains(errorOf([] { defaultScene({"physics.restitution=0"}); }),
                 {"--set physics.restitution=0:", "must be in (0, 1]"});
  expectContains(errorOf([] { defaultScene({"drive.frequency"}); }),
                 {"--set drive.frequency:", "expected section.key=value"});
  expectContains(errorOf([] { defaultScene({"render.width=3"}); }),
                 {"--set render.width=3:", "unknown section '[render]'"});
  expectContains(errorOf([] { defaultScene({"phyiscs.sigma=0.01"}); }),
                 {"unknown section '[phyiscs]'", "did you mean 'physics'?"});
  expectContains(errorOf([] { defaultScene({"base=x.toml"}); }),
                 {"--set base=x.toml:", "base cannot be set"});
}

// --- resolved TOML ------------------------------------------------------------

TEST(Scene, ResolvedTomlRoundTrip) {
  const Scene odd = parseScene(
      "description = \"odd \\\"quoted\\\" \\\\ \\ttab \\nline \u00e9\"\n"
      "[physics]\nsigma = 0.0123456789\npan_radius = \"17.3 sigma\"\ntilt_deg = 0.7\n"
      "lid = false\nbeta0 = -0.2\n"
      "[drive]\nphase_shift_deg = -1234.5678\nfrequency = 23.4\n"
      "[run]\nseed = 9007199254740993\ninitial = \"snap.pfs\"\ninitial_frame = 12\n"
      "[engine]\nvalidate = true\nroot_tolerance = 3e-13\n[output]\nsnapshot_stride = 3\n",
      "dir/odd.toml", {"run.settle_time=0.3"});
  EXPECT_EQ(odd.description, "odd \"quoted\" \\ \ttab \nline \u00e9");
  for (const Scene& s : {defaultScene(), odd}) {
    const std::string text = resolvedSceneToml(s);
    const Scene back = parseScene(text, s.name + ".toml");  // name = file stem
    expectSameScene(back, s);
    EXPECT_EQ(resolvedSceneToml(back), text);
  }
}

TEST(Scene, ResolvedAnglesRoundTripExactly) {
  // Degrees -> radians -> degrees must give back the same radians bit for bit.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> tilt(0, 30), phase(-1000, 1000);
  for (int i = 0; i < 300; ++i) {
    std::ostringstream t, p;
    t << std::setprecision(17) << "physics.tilt_deg=" << tilt(rng);
    p << std::setprecision(17) << "drive.phase_shift_deg=" << phase(rng);
    const Scene s = defaultScene({t.str(), p.str()});
    const Scene back = parseScene(resolvedSceneToml(s), "default.toml");
    ASSERT_EQ(back.sim.pan.tilt, s.sim.pan.tilt);
    ASSERT_EQ(back.sim.pan.phase_shift, s.sim.pan.phase_shift);
  }
}

TEST(Scene, ResolvedTomlIsReadable) {
  const std::string text = resolvedSceneToml(defaultScene());
  expectContains(text,
                 {"[physics]\n", "sigma = 0.0115  # 11.5 mm", "pan_radius = 0.14375  # 12.5 sigma",
                  "tilt_deg = 1.5", "phase_shift_deg = 144.0", "[output]\n", "measures = true"});
}

// --- the scenes/ directory ----------------------------------------------------

TEST(Scene, AllSceneFilesLoad) {
  int count = 0;
  for (const auto& entry : fs::directory_iterator(kScenes)) {
    if (entry.path().extension() != ".toml") continue;
    ++count;
    SCOPED_TRACE(entry.path().string());
    Scene s;
    EXPECT_NO_THROW(s = loadScene(entry.path().string()));
    EXPECT_EQ(s.name, entry.path().stem().string());
    EXPECT_FALSE(s.description.empty());
  }
  EXPECT_GE(count, 6);
}

TEST(Scene, PaperScenes) {
  auto load = [](const char* name) { return loadScene((kScenes / name).string()); };
  const double deg = kPi / 180;
  Scene s = load("fig_23p4hz_144.toml");
  EXPECT_EQ(s.sim.pan.frequency, 23.4);
  EXPECT_DOUBLE_EQ(s.sim.pan.phase_shift, 144 * deg);
  s = load("fig_27hz_0.toml");
  EXPECT_EQ(s.sim.pan.frequency, 27.0);
  EXPECT_EQ(s.sim.pan.phase_shift, 0.0);
  EXPECT_EQ(load("low_8hz.toml").sim.pan.frequency, 8.0);
  EXPECT_EQ(load("high_50hz.toml").sim.pan.frequency, 50.0);
  s = load("large_15000.toml");
  EXPECT_EQ(s.sim.particles, 15000);
  EXPECT_DOUBLE_EQ(s.sim.pan.radius / s.sim.material.sigma, 33.0);
  EXPECT_DOUBLE_EQ(s.sim.pan.phase_shift, 144 * deg);
}

}  // namespace
}  // namespace panflow::io

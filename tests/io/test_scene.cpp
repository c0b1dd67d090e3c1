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
#include "scratch_dir.hpp"

namespace panflow::io {
namespace {

namespace fs = std::filesystem;

const fs::path kScenes = fs::path(PANFLOW_SOURCE_DIR) / "scenes";

// A fresh directory for scene files that inherit from each other.
class SceneFiles : public panflow::io::testing::ScratchDirTest {
 protected:
  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    fs::create_directories(p.parent_path());
    std::ofstream(p) << text;
    return p.string();
  }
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
  EXPECT_EQ(ea.record_bottom_hits, eb.record_bottom_hits);
  EXPECT_EQ(ma.tc_time, mb.tc_time);
  EXPECT_EQ(a.sim.approximations.vertical_wall, b.sim.approximations.vertical_wall);
  EXPECT_EQ(a.sim.approximations.small_angle_bottom, b.sim.approximations.small_angle_bottom);
  EXPECT_EQ(ma.spin, mb.spin);
  const auto &ra = a.render, &rb = b.render;
  EXPECT_EQ(ra.width, rb.width);
  EXPECT_EQ(ra.height, rb.height);
  EXPECT_EQ(ra.colour, rb.colour);
  EXPECT_EQ(ra.colour_min, rb.colour_min);
  EXPECT_EQ(ra.colour_max, rb.colour_max);
  EXPECT_EQ(ra.colour_map, rb.colour_map);
  EXPECT_EQ(ra.show_wall, rb.show_wall);
  EXPECT_EQ(ra.show_lid, rb.show_lid);
  EXPECT_EQ(ra.show_guides, rb.show_guides);
  EXPECT_EQ(ra.show_rotation, rb.show_rotation);
  EXPECT_EQ(ra.overlay, rb.overlay);
  EXPECT_EQ(ra.wall_height, rb.wall_height);
  EXPECT_EQ(ra.samples, rb.samples);
  EXPECT_EQ(ra.show_text, rb.show_text);
  EXPECT_EQ(ra.show_colour_bar, rb.show_colour_bar);
  EXPECT_EQ(ra.title, rb.title);
  EXPECT_EQ(ra.fps, rb.fps);
  EXPECT_EQ(ra.crf, rb.crf);
  EXPECT_EQ(ra.time_mapping, rb.time_mapping);
  EXPECT_EQ(ra.slow_motion, rb.slow_motion);
  EXPECT_EQ(ra.time_lapse, rb.time_lapse);
  EXPECT_EQ(ra.strobe_phase_deg, rb.strobe_phase_deg);
  EXPECT_EQ(ra.start, rb.start);
  EXPECT_EQ(ra.length, rb.length);
  EXPECT_EQ(ra.movie, rb.movie);
  EXPECT_EQ(ra.poster, rb.poster);
  const auto &ca = ra.camera, &cb = rb.camera;
  EXPECT_EQ(ca.preset, cb.preset);
  EXPECT_EQ(ca.eye, cb.eye);  // Eigen ==: exact, component by component
  EXPECT_EQ(ca.target, cb.target);
  EXPECT_EQ(ca.up, cb.up);
  EXPECT_EQ(ca.fov_deg, cb.fov_deg);
  EXPECT_EQ(ca.follow_pan, cb.follow_pan);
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
  expectSameScene(parseScene("[physics]\n[drive]\n[run]\n[engine]\n[output]\n[render]\n"
                             "[render.camera]\n",
                             "sections.toml"),
                  structDefaults("sections"));
}

TEST(Scene, DefaultFileMatchesTheBuiltInDefault) {
  const Scene file = loadScene((kScenes / "default.toml").string());
  const Scene builtin = defaultScene();
  EXPECT_EQ(file.name, "default");
  expectSameScene(file, builtin);
  EXPECT_EQ(resolvedSceneToml(file), resolvedSceneToml(builtin));
}

TEST(Scene, SceneOrDefaultLoadsTheFileOrTheBuiltInDefault) {
  const Scene builtin = loadSceneOrDefault("", {"drive.frequency=7"});
  EXPECT_EQ(builtin.source, "<built-in default>");
  EXPECT_EQ(builtin.name, "default");
  EXPECT_EQ(builtin.sim.pan.frequency, 7.0);
  const Scene file = loadSceneOrDefault((kScenes / "low_8hz.toml").string());
  EXPECT_EQ(file.name, "low_8hz");
  EXPECT_EQ(file.sim.pan.frequency, 8.0);
}

// Overrides made in code carry the value itself: a double comes back as the
// same double, a string as the same string (std::to_string would have made
// 1e-7 "0.000000").
TEST(Scene, SettingsSetExactlyTheValueGiven) {
  for (double duration :
       {1e-7, 0.1 + 0.2, 5 + 50.0 / 14, 1.2345678901234567e-3, 3e-300, 1e300, 4.0 / 3})
    EXPECT_EQ(defaultScene({setting("run.duration", duration)}).run.duration, duration)
        << setting("run.duration", duration);
  const double radius = 0.7 * defaultScene().sim.pan.radius;
  EXPECT_EQ(defaultScene({setting("physics.pan_radius", radius)}).sim.pan.radius, radius);
  EXPECT_EQ(defaultScene({setting("run.seed", 1234567890123LL)}).run.seed, 1234567890123u);
  EXPECT_EQ(defaultScene({setting("physics.particles", 300)}).sim.particles, 300);
  EXPECT_FALSE(defaultScene({setting("output.snapshots", false)}).output.snapshots);
  EXPECT_TRUE(defaultScene({setting("engine.validate", true)}).sim.engine.validate);
  const std::string title = "a \"quoted\" title, a back\\slash and = sign";
  EXPECT_EQ(defaultScene({setting("render.title", title)}).render.title, title);
  EXPECT_EQ(defaultScene({setting("engine.method", "dem")}).method, Method::Dem);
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

TEST(Scene, SceneDegreesAreTheShortestThatConvertBack) {
  for (int k = 0; k < 24; ++k) EXPECT_EQ(sceneDegrees(degToRad(15.0 * k)), 15.0 * k) << k;
  std::mt19937_64 rng(5);
  // Any angle a scene holds came from degrees: it converts back exactly.
  std::uniform_real_distribution<double> any(0, 360);
  for (int i = 0; i < 200; ++i) {
    const double rad = degToRad(any(rng));
    ASSERT_EQ(degToRad(sceneDegrees(rad)), rad);
  }
}

TEST(SceneErrors, PhaseShiftBeyondTenTurnsIsRefused) {
  // Reduced to [0, 360) any value would "work", but 1e300 deg has no meaningful
  // remainder: the scene must say so instead of running some other alpha.
  for (const char* bad : {"1e300", "-1e300", "3600.5", "-4000"})
    expectContains(
        errorOf([&] { parseScene(std::string("drive.phase_shift_deg = ") + bad, "p.toml"); }),
        {"p.toml:1:", "drive.phase_shift_deg", "-3600", "3600"});
  EXPECT_NEAR(parseScene("drive.phase_shift_deg = -3600", "q.toml").sim.pan.phase_shift, 0.0,
              1e-12);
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

// --- [render] -----------------------------------------------------------------

TEST(Scene, RenderValues) {
  const Scene s = parseScene(
      "[render]\nwidth = 1920\nheight = 1080\ncolour = \"tracer-radius\"\ncolour_map = "
      "\"viridis\"\n"
      "show_guides = true\nfps = 60\ncrf = 51\ntime_mapping = \"time-lapse\"\ntime_lapse = 4\n"
      "movie = false\nwall_height = \"6 sigma\"\nsamples = 1\nstart = 0.5\nlength = 2\n"
      "[render.camera]\npreset = \"side\"\nfov_deg = 50\nfollow_pan = true\n",
      "r.toml", {"physics.sigma=0.01"});
  const render::RenderConfig& r = s.render;
  EXPECT_EQ(r.width, 1920);
  EXPECT_EQ(r.height, 1080);
  EXPECT_EQ(r.colour, render::ColourMode::TracerRadius);
  EXPECT_EQ(r.colour_map, "viridis");
  EXPECT_TRUE(r.show_guides);
  EXPECT_EQ(r.fps, 60.0);
  EXPECT_EQ(r.crf, 51);
  EXPECT_EQ(r.time_mapping, render::TimeMapping::TimeLapse);
  EXPECT_EQ(r.time_lapse, 4.0);
  EXPECT_FALSE(r.movie);
  EXPECT_DOUBLE_EQ(r.wall_height, 0.06);
  EXPECT_EQ(r.samples, 1);
  EXPECT_EQ(r.start, 0.5);
  EXPECT_EQ(r.length, 2.0);
  EXPECT_EQ(r.camera.preset, render::CameraPreset::Side);
  EXPECT_EQ(r.camera.fov_deg, 50.0);
  EXPECT_TRUE(r.camera.follow_pan);
  // Every name of every enum, in enum order.
  const char* colours[] = {"uniform", "speed", "height",        "tangential",
                           "radial",  "spin",  "tracer-radius", "tracer-height"};
  for (int i = 0; i < 8; ++i)
    EXPECT_EQ(defaultScene({std::string("render.colour=") + colours[i]}).render.colour,
              static_cast<render::ColourMode>(i));
  const char* mappings[] = {"real-time", "slow-motion", "time-lapse", "stroboscopic"};
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(defaultScene({std::string("render.time_mapping=") + mappings[i]}).render.time_mapping,
              static_cast<render::TimeMapping>(i));
  const char* presets[] = {"oblique", "top", "side", "free"};
  for (int i = 0; i < 4; ++i)
    EXPECT_EQ(
        defaultScene({std::string("render.camera.preset=") + presets[i]}).render.camera.preset,
        static_cast<render::CameraPreset>(i));
}

TEST(Scene, CameraVectorsInSigmaUnitsFollowTheFinalSigma) {
  const Scene s = parseScene(
      "[render.camera]\npreset = \"free\"\neye = [\"0 m\", \"-40 sigma\", \"30\xCF\x83\"]\n"
      "target = [0, 0.01, \"2 sigma\"]\nup = [\"1 cm\", \"0 mm\", 1]\n",
      "cam.toml", {"physics.sigma=0.01"});
  const auto& c = s.render.camera;
  EXPECT_EQ(c.eye.x(), 0.0);
  EXPECT_DOUBLE_EQ(c.eye.y(), -0.4);
  EXPECT_DOUBLE_EQ(c.eye.z(), 0.3);
  EXPECT_EQ(c.target, Vec3(0.0, 0.01, 2 * 0.01));
  EXPECT_EQ(c.up, Vec3(0.01, 0.0, 1.0));
  // The default scene with sigma overridden: a sigma-unit eye scales with it.
  const Scene d =
      defaultScene({"render.camera.eye=[0, \"-10 sigma\", \"5 sigma\"]", "physics.sigma=2 cm"});
  EXPECT_EQ(d.render.camera.eye, Vec3(0.0, -10 * 0.02, 5 * 0.02));
}

TEST_F(SceneFiles, CameraVectorInABaseFollowsTheChildsSigma) {
  write("base.toml", "[render.camera]\neye = [0, \"-20 sigma\", \"10 sigma\"]\n");
  const Scene s = loadScene(write("child.toml", "base = \"base.toml\"\nphysics.sigma = 0.01\n"));
  EXPECT_EQ(s.render.camera.eye, Vec3(0.0, -20 * 0.01, 10 * 0.01));
}

TEST(Scene, RenderOverridesOfNestedKeys) {
  const Scene s = defaultScene({"render.colour=height", "render.camera.preset=top",
                                "render.camera.eye=[\"0 m\",\"-40 sigma\",\"30 sigma\"]",
                                "render.camera.fov_deg = 60", "render.title=My run: f = 25.5 Hz",
                                "render.colour_map=", "render.show_text=false", "render.width=640",
                                "render.time_mapping=\"real-time\""});
  const double sigma = 0.0115;
  EXPECT_EQ(s.render.colour, render::ColourMode::Height);
  EXPECT_EQ(s.render.camera.preset, render::CameraPreset::Top);
  EXPECT_EQ(s.render.camera.eye, Vec3(0.0, -40 * sigma, 30 * sigma));
  EXPECT_EQ(s.render.camera.fov_deg, 60.0);
  EXPECT_EQ(s.render.title, "My run: f = 25.5 Hz");  // a bare string
  EXPECT_EQ(s.render.colour_map, "");
  EXPECT_FALSE(s.render.show_text);
  EXPECT_EQ(s.render.width, 640);
  EXPECT_EQ(s.render.time_mapping, render::TimeMapping::RealTime);
  // Later --set over earlier, and over the file.
  EXPECT_EQ(parseScene("render.camera.preset = \"side\"", "p.toml",
                       {"render.camera.preset=free", "render.camera.preset=oblique"})
                .render.camera.preset,
            render::CameraPreset::Oblique);
}

TEST(Scene, RenderTablesMayBeWrittenAnyTomlWay) {
  // Dotted keys, an inline table and the [render.camera] header all set the same keys.
  const Scene a =
      parseScene("render.camera.preset = \"top\"\nrender.camera.fov_deg = 20\n", "a.toml");
  const Scene b = parseScene("[render]\ncamera = { preset = \"top\", fov_deg = 20 }\n", "b.toml");
  const Scene c = parseScene("[render.camera]\npreset = \"top\"\nfov_deg = 20\n", "c.toml");
  for (const Scene* s : {&a, &b, &c}) {
    EXPECT_EQ(s->render.camera.preset, render::CameraPreset::Top);
    EXPECT_EQ(s->render.camera.fov_deg, 20.0);
  }
}

TEST(SceneErrors, RenderEnums) {
  const std::string m =
      errorOf([] { parseScene("[render]\ncolour = \"hieght\"\n", "scenes/bad.toml"); });
  EXPECT_EQ(m,
            "scenes/bad.toml:2: render.colour = \"hieght\" is not valid: must be one of "
            "\"uniform\", \"speed\", \"height\", \"tangential\", \"radial\", \"spin\", "
            "\"tracer-radius\", \"tracer-height\" (did you mean \"height\"?)");
  expectContains(errorOf([] { parseScene("\n[render.camera]\npreset = \"fisheye\"\n", "c.toml"); }),
                 {"c.toml:3:", "render.camera.preset = \"fisheye\" is not valid",
                  "one of \"oblique\", \"top\", \"side\", \"free\""});
  expectContains(errorOf([] { defaultScene({"render.time_mapping=slow_motion"}); }),
                 {"--set render.time_mapping=slow_motion:", "render.time_mapping = \"slow_motion\"",
                  "\"real-time\", \"slow-motion\", \"time-lapse\", \"stroboscopic\"",
                  "did you mean \"slow-motion\"?"});
  expectContains(errorOf([] { parseScene("render.colour_map = \"jet\"", "m.toml"); }),
                 {"m.toml:1:", "render.colour_map = \"jet\" is not valid",
                  "one of \"\", \"viridis\", \"magma\", \"diverging\", \"coolwarm\""});
  expectContains(errorOf([] { parseScene("render.colour = 2", "t.toml"); }),
                 {"t.toml:1:",
                  "render.colour = 2 has the wrong type: expected a string, one of "
                  "\"uniform\", \"speed\""});
  // Names are exact: no case folding.
  EXPECT_THROW(defaultScene({"render.camera.preset=Top"}), InputError);
}

TEST(SceneErrors, RenderRanges) {
  EXPECT_EQ(errorOf([] { parseScene("[render]\nwidth = 1279\n", "w.toml"); }),
            "w.toml:2: render.width = 1279 is out of range: must be even and in [16, 7680] px");
  expectContains(errorOf([] { defaultScene({"render.height=721"}); }),
                 {"--set render.height=721:", "must be even and in [16, 7680] px"});
  expectContains(errorOf([] { parseScene("render.width = 8", "s.toml"); }),
                 {"s.toml:1:", "render.width = 8", "must be even and in [16, 7680] px"});
  expectContains(errorOf([] { parseScene("render.width = 7682", "s.toml"); }),
                 {"render.width = 7682", "in [16, 7680]"});
  expectContains(errorOf([] { parseScene("render.width = 1280.0", "f.toml"); }),
                 {"render.width = 1280.0", "expected an integer"});
  expectContains(errorOf([] { parseScene("render.fps = 0", "f.toml"); }),
                 {"render.fps = 0", "must be in (0, 240] frames/s"});
  expectContains(errorOf([] { parseScene("render.fps = 241", "f.toml"); }),
                 {"render.fps = 241", "must be in (0, 240] frames/s"});
  expectContains(errorOf([] { parseScene("render.crf = 52", "c.toml"); }),
                 {"render.crf = 52", "must be in [0, 51]"});
  expectContains(errorOf([] { parseScene("render.slow_motion = 0.5", "m.toml"); }),
                 {"render.slow_motion = 0.5", "must be >= 1"});
  expectContains(errorOf([] { parseScene("render.time_lapse = 0", "m.toml"); }),
                 {"render.time_lapse = 0", "must be >= 1"});
  expectContains(errorOf([] { parseScene("render.samples = 3", "m.toml"); }),
                 {"render.samples = 3", "must be a power of 2 in [1, 8]"});
  expectContains(errorOf([] { parseScene("render.samples = 16", "m.toml"); }),
                 {"render.samples = 16", "must be a power of 2 in [1, 8]"});
  expectContains(errorOf([] { parseScene("render.samples = 0", "m.toml"); }),
                 {"render.samples = 0", "must be a power of 2 in [1, 8]"});
  expectContains(errorOf([] { parseScene("render.length = -1", "l.toml"); }),
                 {"render.length = -1", "must be >= 0 s"});
  expectContains(errorOf([] { parseScene("render.wall_height = \"-1 sigma\"", "w.toml"); }),
                 {"render.wall_height = \"-1 sigma\" (-0.0115 m)", "must be >= 0 m"});
  expectContains(errorOf([] { parseScene("render.camera.fov_deg = 170", "v.toml"); }),
                 {"render.camera.fov_deg = 170", "must be in (1, 170) deg"});
  expectContains(errorOf([] { parseScene("render.camera.fov_deg = 1", "v.toml"); }),
                 {"render.camera.fov_deg = 1", "must be in (1, 170) deg"});
  EXPECT_NO_THROW(
      parseScene("render.width = 16\nrender.height = 7680\nrender.crf = 0\n"
                 "render.fps = 240\nrender.slow_motion = 1\nrender.time_lapse = 1\n"
                 "render.samples = 8\n",
                 "ok.toml"));
  EXPECT_EQ(defaultScene({"render.samples=2"}).render.samples, 2);
}

TEST(SceneErrors, CameraVectors) {
  expectContains(errorOf([] { parseScene("render.camera.eye = [0, 1]", "e.toml"); }),
                 {"e.toml:1:", "render.camera.eye = [0, 1] has the wrong type",
                  "expected an array of 3 lengths"});
  expectContains(errorOf([] { parseScene("render.camera.eye = 0.3", "e.toml"); }),
                 {"render.camera.eye = 0.3 has the wrong type", "an array of 3 lengths"});
  expectContains(
      errorOf([] { parseScene("render.camera.target = [0, \"3 furlongs\", 1]", "t.toml"); }),
      {"t.toml:1:", "render.camera.target = [0, \"3 furlongs\", 1]: component 2 = \"3 furlongs\"",
       "is not a valid length", "sigma, mm, cm or m"});
  expectContains(errorOf([] { parseScene("render.camera.up = [0, 0, true]", "u.toml"); }),
                 {"component 3 = true", "is not a valid length"});
  expectContains(errorOf([] { parseScene("render.camera.up = [0, \"0 sigma\", 0.0]", "u.toml"); }),
                 {"u.toml:1:", "render.camera.up = [0, \"0 sigma\", 0.0] ([0, 0, 0] m)",
                  "must be 3 finite lengths, not all zero"});
  expectContains(errorOf([] { parseScene("render.camera.eye = [0, nan, 1]", "n.toml"); }),
                 {"render.camera.eye = [0, nan, 1]", "must be 3 finite lengths"});
}

TEST(SceneErrors, RenderKeysTogether) {
  expectContains(
      errorOf([] { parseScene("[render]\ncolour_min = 2\ncolour_max = 1\n", "c.toml"); }),
      {"c.toml:3:", "render.colour_min = 2 > render.colour_max = 1", "min <= max"});
  // A free camera needs eye != target and an up across the view; presets ignore them.
  expectContains(errorOf([] {
                   parseScene(
                       "[render.camera]\npreset = \"free\"\neye = [0, 0, 0.1]\n"
                       "target = [0, 0, \"10 cm\"]\n",
                       "f.toml");
                 }),
                 {"f.toml:4:", "eye != target"});
  expectContains(errorOf([] {
                   defaultScene({"render.camera.preset=free", "render.camera.eye=[0, 0, 1]",
                                 "render.camera.target=[0,0,0]"});
                 }),
                 {"--set render.camera.target=[0,0,0]:", "render.camera.up = [0, 0, 1]",
                  "along the view direction"});
  EXPECT_NO_THROW(defaultScene({"render.camera.eye=[0, 0, 1]", "render.camera.target=[0,0,0]"}));
}

TEST(SceneErrors, RenderUnknownKeysAndSections) {
  expectContains(errorOf([] { parseScene("[render.camera]\nfov = 30\n", "k.toml"); }),
                 {"k.toml:2:", "unknown key 'render.camera.fov'", "did you mean 'fov_deg'?",
                  "valid keys: preset, eye, target, up, fov_deg, follow_pan"});
  expectContains(
      errorOf([] { parseScene("[render]\nwdth = 30\n", "k.toml"); }),
      {"unknown key 'render.wdth'", "did you mean 'width'?", "sub-tables: [render.camera]"});
  expectContains(errorOf([] { parseScene("[render]\npreset = \"top\"\n", "k.toml"); }),
                 {"k.toml:2:", "did you mean 'render.camera.preset'?"});
  expectContains(errorOf([] { parseScene("[render.camra]\npreset = \"top\"\n", "s.toml"); }),
                 {"unknown section '[render.camra]'", "did you mean 'render.camera'?"});
  expectContains(errorOf([] { parseScene("[render]\ncamera = \"top\"\n", "t.toml"); }),
                 {"t.toml:2:", "render.camera = \"top\" has the wrong type",
                  "expected a table [render.camera]"});
  expectContains(
      errorOf([] { defaultScene({"render.camera=top"}); }),
      {"--set render.camera=top:", "section [render.camera], not a key", "preset, eye, target"});
  expectContains(errorOf([] { defaultScene({"camera.preset=top"}); }),
                 {"unknown section '[camera]'", "did you mean 'render.camera'?"});
  expectContains(errorOf([] { defaultScene({"render.camera.fov_dg=3"}); }),
                 {"--set render.camera.fov_dg=3:", "unknown key 'render.camera.fov_dg'",
                  "did you mean 'fov_deg'?"});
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
  const std::string m = errorOf([] { parseScene("[drive]\n\n[graphics]\nwidth = 3\n", "r.toml"); });
  expectContains(
      m, {"r.toml:3:", "unknown section '[graphics]'",
          "valid sections: physics, drive, run, engine, dem, output, render, render.camera"});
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

// The named approximations (model.md M1; sim::MaterialParams): defaults are the
// exact model, each key parses, is written in the resolved scene and read back.
TEST(Scene, ApproximationKeys) {
  const Scene d = defaultScene();
  EXPECT_FALSE(d.sim.approximations.vertical_wall);
  EXPECT_FALSE(d.sim.approximations.small_angle_bottom);
  EXPECT_TRUE(d.sim.material.spin);
  expectContains(resolvedSceneToml(d),
                 {"vertical_wall = false\n", "small_angle_bottom = false\n", "spin = true\n"});
  const Scene s = parseScene(
      "[physics]\nvertical_wall = true\nsmall_angle_bottom = true\nspin = false\n", "a.toml");
  EXPECT_TRUE(s.sim.approximations.vertical_wall);
  EXPECT_TRUE(s.sim.approximations.small_angle_bottom);
  EXPECT_FALSE(s.sim.material.spin);
  const std::string text = resolvedSceneToml(s);
  expectContains(text, {"[physics]\n", "vertical_wall = true\n", "small_angle_bottom = true\n",
                        "spin = false\n"});
  const Scene back = parseScene(text, "a.toml");
  expectSameScene(back, s);
  EXPECT_EQ(resolvedSceneToml(back), text);
  // One at a time, also as --set overrides.
  EXPECT_TRUE(defaultScene({"physics.vertical_wall=true"}).sim.approximations.vertical_wall);
  EXPECT_TRUE(
      defaultScene({"physics.small_angle_bottom=true"}).sim.approximations.small_angle_bottom);
  EXPECT_FALSE(defaultScene({"physics.spin=false"}).sim.material.spin);
}

TEST(SceneErrors, ApproximationKeysAreBooleans) {
  expectContains(
      errorOf([] { parseScene("\n[physics]\nvertical_wall = 1\n", "v.toml"); }),
      {"v.toml:3:", "physics.vertical_wall = 1 has the wrong type", "expected true or false"});
  expectContains(errorOf([] { parseScene("[physics]\nsmall_angle_bottom = \"yes\"\n", "s.toml"); }),
                 {"s.toml:2:", "physics.small_angle_bottom = \"yes\" has the wrong type",
                  "expected true or false"});
  expectContains(errorOf([] { parseScene("physics.spin = 0.0", "w.toml"); }),
                 {"w.toml:1:", "physics.spin = 0.0 has the wrong type", "expected true or false"});
  // The right name in the wrong section.
  expectContains(errorOf([] { parseScene("[engine]\nspin = false\n", "e.toml"); }),
                 {"e.toml:2:", "unknown key 'engine.spin'", "physics.spin"});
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

TEST(SceneErrors, TheFirstErrorInFileOrderIsReported) {
  // toml++ keeps keys sorted; errors still follow the lines of the file.
  expectContains(errorOf([] { parseScene("[run]\nseed = -1\nduration = -1\n", "o.toml"); }),
                 {"o.toml:2:", "run.seed = -1"});
  expectContains(errorOf([] { parseScene("[render]\nwidth = 3\ncrf = 99\n", "o.toml"); }),
                 {"o.toml:2:", "render.width = 3"});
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

TEST_F(SceneFiles, AnEmbeddedSceneReadsNoBase) {
  // A snapshot file's scene text names a file that exists and is a valid
  // scene: parseScene would read it, the embedded-scene parser must not.
  const std::string base = write("base.toml", "[drive]\nfrequency = 40\n");
  const std::string text = "# embedded\nbase = " + tomlQuote(base) + "\n[run]\nseed = 3\n";
  const std::string source = (dir_ / "run.pfs (embedded scene)").string();
  EXPECT_EQ(parseScene(text, source).sim.pan.frequency, 40.0);
  expectContains(errorOf([&] { parseEmbeddedScene(text, source); }),
                 {source + ":2:", "base = ", "base.toml", "must stand alone", "base is not read"});
  // The rest parses as parseScene does.
  EXPECT_EQ(
      parseEmbeddedScene("[run]\nseed = 3\n", source, {"drive.frequency=30"}).sim.pan.frequency,
      30.0);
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
  expectContains(errorOf([] { defaultScene({"graphics.width=3"}); }),
                 {"--set graphics.width=3:", "unknown section '[graphics]'"});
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
      "[engine]\nvalidate = true\nroot_tolerance = 3e-13\n[output]\nsnapshot_stride = 3\n"
      "[render]\nwidth = 642\ncolour = \"tracer-height\"\ncolour_min = -0.1\ncolour_max = 0.3\n"
      "colour_map = \"diverging\"\nshow_lid = true\ntitle = \"a \\\"title\\\"\"\nfps = 23.976\n"
      "crf = 0\ntime_mapping = \"stroboscopic\"\nstrobe_phase_deg = -37.5\nposter = false\n"
      "wall_height = \"4.5 sigma\"\nsamples = 8\nstart = -0.05\nlength = 1.25\n"
      "[render.camera]\npreset = \"free\"\neye = [\"0.1 sigma\", \"-40 sigma\", \"3.3 cm\"]\n"
      "target = [0, 0.1, \"1 mm\"]\nup = [\"1 sigma\", 0.3, 1e-3]\nfov_deg = 12.34\n"
      "follow_pan = true\n",
      "dir/odd.toml", {"run.settle_time=0.3", "render.camera.fov_deg=1.0000001"});
  EXPECT_EQ(odd.description, "odd \"quoted\" \\ \ttab \nline \u00e9");
  EXPECT_EQ(odd.render.title, "a \"title\"");
  EXPECT_EQ(odd.render.camera.eye.y(), -40 * 0.0123456789);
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
  expectContains(
      text,
      {"[physics]\n", "sigma = 0.0115  # 11.5 mm", "pan_radius = 0.14375  # 12.5 sigma",
       "tilt_deg = 1.5", "phase_shift_deg = 144.0", "[output]\n", "measures = true",
       "[render]\nwidth = 1280\n", "colour = \"speed\"\n", "colour_map = \"\"\n",
       "fps = 30.0  # frames/s\n", "time_mapping = \"slow-motion\"\n",
       "[render.camera]\npreset = \"oblique\"\n",
       "eye = [0.0, -0.45, 0.3]  # [0, -39.1304, 26.087] sigma\n", "fov_deg = 35.0  # deg\n"});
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
    // The description titles the movie, above the line of the f and alpha
    // used: a value stated in it would be wrong after a --set.
    EXPECT_EQ(s.description.find('='), std::string::npos) << s.description;
    for (const char* unit : {"Hz", "deg", "sigma"})
      EXPECT_EQ(s.description.find(unit), std::string::npos) << s.description;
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

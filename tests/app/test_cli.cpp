// End-to-end tests of the panflow command line: files, exit codes, messages.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli_helpers.hpp"
#include "panflow/io/csv.hpp"
#include "panflow/io/png.hpp"
#include "panflow/io/snapshot.hpp"
#include "panflow/io/video.hpp"

namespace fs = std::filesystem;

namespace {

using cli_test::freshDir;
using cli_test::Result;
using cli_test::slurp;

// panflow with these arguments.
Result run(const std::string& args) {
  return cli_test::run(std::string(PANFLOW_BINARY) + " " + args);
}

}  // namespace

TEST(Cli, HelpListsSubcommandAndOptions) {
  const Result r = run("simulate --help");
  EXPECT_EQ(r.status, 0);
  for (const char* word : {"SCENE", "--set", "--duration", "--out", "--validate", "measures.csv"})
    EXPECT_NE(r.output.find(word), std::string::npos) << word;
}

TEST(Cli, UnknownCommandIsNamedWithTheValidOnes) {
  const Result r = run("bogus");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("unknown command 'bogus'"), std::string::npos) << r.output;
  for (const char* name :
       {"run", "simulate", "render", "export", "figure", "sweep", "chart", "stability", "report"})
    EXPECT_NE(r.output.find(std::string(" ") + name), std::string::npos) << name;
  EXPECT_EQ(r.output.find("sweep-point"), std::string::npos) << "an internal command listed";
  const Result none = run("");
  EXPECT_EQ(none.status, 1);
  EXPECT_NE(none.output.find("no command given; the commands are simulate, "), std::string::npos)
      << none.output;
}

// The progress line counts lab time, the settle included (docs/model.md M1),
// and says so: 0.01 s of settle and 0.02 s of drive make 0.03 s of t_lab.
TEST(Cli, ProgressLineNamesItsTimeLabTime) {
  const fs::path out = freshDir("progress_clock");
  const Result r =
      run("simulate --duration 0.02 --set run.settle_time=0.01 --set physics.particles=300 "
          "--set 'physics.pan_radius=\"6 sigma\"' --out " +
          out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("t_lab = 0.030 / 0.030 s"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find(" t = "), std::string::npos) << r.output;
  fs::remove_all(out);
}

// libOSMesa (and libLLVM behind it) is opened by the first GL context only:
// a command that never renders does not load it; a rendering one does. The
// dynamic loader's own trace (LD_DEBUG=files) tells which libraries a
// process opened.
TEST(Cli, OnlyRenderingCommandsLoadTheGlLibrary) {
  const fs::path out = freshDir("lazy_gl");
  const Result simulate =
      cli_test::run("LD_DEBUG=files " + std::string(PANFLOW_BINARY) +
                    " simulate -q --duration 0.01 --set run.settle_time=0.01 --out " +
                    (out / "simulate").string());
  ASSERT_EQ(simulate.status, 0) << simulate.output;
  EXPECT_NE(simulate.output.find("libstdc++"), std::string::npos) << "no loader trace";
  EXPECT_EQ(simulate.output.find("libOSMesa"), std::string::npos);
  EXPECT_EQ(simulate.output.find("libLLVM"), std::string::npos);
  const Result render =
      cli_test::run("LD_DEBUG=files " + std::string(PANFLOW_BINARY) +
                    " run -q --duration 0.01 --set run.settle_time=0.01 --set render.width=64 "
                    "--set render.height=48 --set render.movie=false --out " +
                    (out / "run").string());
  ASSERT_EQ(render.status, 0) << render.output;
  EXPECT_NE(render.output.find("libOSMesa"), std::string::npos);
  fs::remove_all(out);
}

TEST(Cli, ShortValidatedRunWritesCompleteOutputs) {
  const fs::path out = freshDir("ok");
  // 20 ms settle + 60 ms driven at 1 ms snapshots: 81 rows; stride 20 -> frames 0,20,40,60,80.
  const Result r =
      run("simulate -q --validate --duration 0.06 --set run.settle_time=0.02 "
          "--set output.snapshot_stride=20 --out " +
          out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto csv = panflow::io::readCsv((out / "measures.csv").string());
  ASSERT_EQ(csv.rows.size(), 81u);
  ASSERT_EQ(csv.columns[3], "omega_t");
  for (const auto& row : csv.rows)
    for (double x : row) ASSERT_TRUE(std::isfinite(x));
  EXPECT_NEAR(csv.rows.back()[0], 0.08, 1e-12);  // time column ends at settle + duration
  panflow::io::SnapshotReader snaps((out / "snapshots.pfs").string());
  EXPECT_EQ(snaps.frameCount(), 5u);
  EXPECT_EQ(snaps.header().particle_count, 2175u);
  EXPECT_NEAR(snaps.read(4).time, 0.08, 1e-12);
  const std::string summary = slurp(out / "summary.toml");
  EXPECT_NE(summary.find("status = \"completed\""), std::string::npos) << summary;
  // The resolved scene lists every value used, including the override.
  const std::string resolved = slurp(out / "scene.resolved.toml");
  EXPECT_NE(resolved.find("settle_time = 0.02"), std::string::npos) << resolved;
  // Nothing temporary left behind.
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().string().find(".tmp."), std::string::npos) << e.path();
  fs::remove_all(out);
}

TEST(Cli, SameSeedSameTrajectoryDifferentSeedDifferent) {
  const fs::path a = freshDir("seed_a"), b = freshDir("seed_b"), c = freshDir("seed_c");
  const std::string common =
      "simulate -q --duration 0.02 --set run.settle_time=0.01 "
      "--set output.snapshot_stride=30 ";
  ASSERT_EQ(run(common + "--out " + a.string()).status, 0);
  ASSERT_EQ(run(common + "--out " + b.string()).status, 0);
  ASSERT_EQ(run(common + "--set run.seed=2 --out " + c.string()).status, 0);
  panflow::io::SnapshotReader ra((a / "snapshots.pfs").string()),
      rb((b / "snapshots.pfs").string()), rc((c / "snapshots.pfs").string());
  const auto fa = ra.read(ra.frameCount() - 1), fb = rb.read(rb.frameCount() - 1),
             fc = rc.read(rc.frameCount() - 1);
  EXPECT_EQ(0, std::memcmp(fa.position.data(), fb.position.data(),
                           fa.position.size() * sizeof(fa.position[0])));
  EXPECT_EQ(0, std::memcmp(fa.velocity.data(), fb.velocity.data(),
                           fa.velocity.size() * sizeof(fa.velocity[0])));
  EXPECT_NE(0, std::memcmp(fa.position.data(), fc.position.data(),
                           fa.position.size() * sizeof(fa.position[0])));
  fs::remove_all(a), fs::remove_all(b), fs::remove_all(c);
}

TEST(Cli, BadSceneValueIsAnInputErrorNamingTheKey) {
  const Result r =
      run("simulate -q --set physics.restitution=1.5 --out " + freshDir("bad").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("physics.restitution"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("1.5"), std::string::npos) << r.output;
  const Result missing = run("simulate -q /nonexistent/scene.toml");
  EXPECT_EQ(missing.status, 1);
  EXPECT_NE(missing.output.find("/nonexistent/scene.toml"), std::string::npos) << missing.output;
}

TEST(Cli, PhysicsFailureStopsWithDiagnosisAndNoCompleteLookingFiles) {
  // Low bottom restitution without the TC safety net: round-off at the bottom (M2.3).
  const fs::path out = freshDir("storm");
  const Result r =
      run("simulate -q --duration 0.5 --set run.settle_time=0.05 "
          "--set physics.bottom_restitution=0.3 --set physics.tc_time=0 "
          "--set engine.storm_events=3000 --out " +
          out.string());
  EXPECT_EQ(r.status, 2) << r.output;
  EXPECT_NE(r.output.find("event storm"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(out / "measures.csv"));
  EXPECT_FALSE(fs::exists(out / "snapshots.pfs"));
  const std::string summary = slurp(out / "summary.toml");
  EXPECT_NE(summary.find("status = \"failed\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("particle"), std::string::npos) << summary;
  fs::remove_all(out);
}

TEST(Cli, ResolvedSceneReproducesTheRunAndSnapshotsRestart) {
  const fs::path a = freshDir("resolved_a"), b = freshDir("resolved_b"), c = freshDir("restart");
  ASSERT_EQ(run("simulate -q --duration 0.02 --set run.settle_time=0.01 --set run.seed=5 "
                "--set output.snapshot_stride=10 --out " +
                a.string())
                .status,
            0);
  // The resolved scene is a scene file: running it gives the identical trajectory.
  ASSERT_EQ(
      run("simulate -q " + (a / "scene.resolved.toml").string() + " --out " + b.string()).status,
      0);
  panflow::io::SnapshotReader ra((a / "snapshots.pfs").string()),
      rb((b / "snapshots.pfs").string());
  ASSERT_EQ(ra.frameCount(), rb.frameCount());
  const auto fa = ra.read(ra.frameCount() - 1), fb = rb.read(rb.frameCount() - 1);
  EXPECT_EQ(0, std::memcmp(fa.position.data(), fb.position.data(),
                           fa.position.size() * sizeof(fa.position[0])));
  // A restart from the last frame continues its clock and pan phase.
  const Result r = run("simulate -q --duration 0.01 --set run.initial=\\\"" +
                       (a / "snapshots.pfs").string() + "\\\" --out " + c.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const auto csv = panflow::io::readCsv((c / "measures.csv").string());
  ASSERT_FALSE(csv.rows.empty());
  EXPECT_NEAR(csv.rows.front()[0], fa.time, 1e-12);        // starts where the snapshot ended
  EXPECT_NEAR(csv.rows.front()[1], fa.drive_time, 1e-12);  // same pan phase
  EXPECT_NEAR(csv.rows.back()[0], fa.time + 0.01, 1e-9);
  fs::remove_all(a), fs::remove_all(b), fs::remove_all(c);
}

TEST(Cli, RunWritesMovieAndPosterThatAgree) {
  const fs::path out = freshDir("run");
  // 0.02 s settle + 0.05 s drive; film drive times 0.01..0.04 at slow motion 10x, 30 fps:
  // 0.03 s * 300 frames/s = 9 intervals -> 10 frames.
  const Result r =
      run("run -q --duration 0.05 --set run.settle_time=0.02 --set render.width=320 "
          "--set render.height=180 --set render.start=0.01 --set render.length=0.03 "
          "--out " +
          out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_FALSE(fs::exists(out / "snapshots.pfs"));  // run streams frames; no trajectory on disk
  EXPECT_TRUE(fs::exists(out / "measures.csv"));
  panflow::io::VideoDecoder video((out / "movie.mp4").string());
  EXPECT_EQ(video.width(), 320);
  EXPECT_EQ(video.height(), 180);
  EXPECT_NEAR(video.fps(), 30.0, 1e-9);
  panflow::Image frame, last;
  long frames = 0;
  while (video.read(frame)) last = frame, ++frames;
  EXPECT_EQ(frames, 10);
  // The poster is the last movie frame (before compression).
  const panflow::Image poster = panflow::io::readPng((out / "poster.png").string());
  ASSERT_EQ(poster.width, 320);
  ASSERT_EQ(poster.height, 180);
  double error = 0;
  for (std::size_t i = 0; i < poster.pixels.size(); i += 4)
    for (int c = 0; c < 3; ++c) error += std::abs(poster.pixels[i + c] - last.pixels[i + c]);
  EXPECT_LT(error / (poster.pixels.size() / 4 * 3), 6.0);
  fs::remove_all(out);
}

TEST(Cli, RenderSnapshotsStroboscopicWithoutSimulating) {
  const fs::path out = freshDir("render");
  // 25.5 Hz: period 39.2 ms. Snapshots every 1 ms over 0.2 s of drive.
  ASSERT_EQ(
      run("simulate -q --duration 0.2 --set run.settle_time=0.01 --set output.snapshot_stride=1 "
          "--out " +
          out.string())
          .status,
      0);
  const Result r =
      run("render -q " + (out / "snapshots.pfs").string() +
          " --set render.time_mapping=stroboscopic --set render.start=0 --set render.length=0"
          " --set render.width=160 --set render.height=120 --set render.camera.preset=top");
  ASSERT_EQ(r.status, 0) << r.output;
  panflow::io::VideoDecoder video((out / "movie.mp4").string());
  EXPECT_EQ(video.width(), 160);
  // Phase-0 instants in drive time [0, 0.2]: 0, T, ..., 5T (5T = 0.196 s): 6 frames.
  EXPECT_EQ(video.countFrames(), 6);
  fs::remove_all(out);
}

// The pressure figure's subtitle gives the maximum's azimuth once (the
// figure adds it to the command's subtitle); its PDF keeps the text.
TEST(Cli, PressureFigureStatesItsMaximumOnce) {
  const fs::path out = freshDir("pressure_subtitle");
  const Result r =
      run("figure -q --kind pressure --revolutions 3 --format pdf --set physics.particles=300 "
          "--set 'physics.pan_radius=\"6 sigma\"' --out " +
          out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const Result text = cli_test::run("pdftotext " + (out / "pressure.pdf").string() + " -");
  ASSERT_EQ(text.status, 0) << text.output;
  std::size_t count = 0;
  for (std::size_t at = text.output.find("maximum at"); at != std::string::npos;
       at = text.output.find("maximum at", at + 1))
    ++count;
  EXPECT_EQ(count, 1u) << text.output;
  EXPECT_NE(text.output.find("3 revolutions"), std::string::npos) << text.output;
  fs::remove_all(out);
}

// The "# window:" line of a figure's CSV: the drive times of the first and
// last frame averaged and their count.
struct FigureWindow {
  double start = NAN, end = NAN;
  long frames = -1;
};
FigureWindow figureWindow(const fs::path& csv) {
  const std::string text = slurp(csv);
  const std::size_t at = text.find("\n# window: ");
  FigureWindow w;
  if (at == std::string::npos) return w;
  std::sscanf(text.c_str() + at,
              "\n# window: drive_time_start=%lf s, drive_time_end=%lf s, frames=%ld", &w.start,
              &w.end, &w.frames);
  return w;
}

TEST(Cli, FigureAveragesTheLastWindowOfItsOwnRun) {
  const fs::path out = freshDir("figure_run");
  // Frames 1 ms apart up to drive time 0.02 s: the last 0.01 s are 10, from 0.011 s.
  const Result r =
      run("figure -q --kind velocity-section --set physics.particles=300 --set "
          "'physics.pan_radius=\"6 sigma\"' --set run.settle_time=0.01 --duration 0.02 --window "
          "0.01 --out " +
          out.string());
  ASSERT_EQ(r.status, 0) << r.output;
  const FigureWindow window = figureWindow(out / "velocity-section.csv");
  EXPECT_NEAR(window.start, 0.011, 1e-12);
  EXPECT_NEAR(window.end, 0.02, 1e-12);
  EXPECT_EQ(window.frames, 10);
  EXPECT_NE(r.output.find("transient"), std::string::npos) << r.output;
  // Pressure averages bottom hits after the transient, not a window: refused.
  const Result pressure = run("figure -q --kind pressure --window 1 --out " + out.string());
  EXPECT_EQ(pressure.status, 1);
  EXPECT_NE(pressure.output.find("--window and --window-end are for the velocity figures"),
            std::string::npos)
      << pressure.output;
  fs::remove_all(out);
}

// Neither a movie nor a poster: nothing to render, refused before any GL
// context (the loader's trace shows no libOSMesa) and any file is written.
TEST(Cli, RenderWithMovieAndPosterOffIsRefused) {
  const fs::path out = freshDir("render_nothing");
  ASSERT_EQ(
      run("simulate -q --duration 0.01 --set run.settle_time=0.01 --out " + out.string()).status,
      0);
  const Result r =
      cli_test::run("LD_DEBUG=files " + std::string(PANFLOW_BINARY) + " render -q " +
                    (out / "snapshots.pfs").string() + " --out " + (out / "render").string() +
                    " --set render.movie=false --set render.poster=false");
  EXPECT_EQ(r.status, 1) << r.output;
  for (const char* word : {"render.movie", "render.poster", "= true"})
    EXPECT_NE(r.output.find(word), std::string::npos) << word << " in " << r.output;
  EXPECT_EQ(r.output.find("outputs in"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("libOSMesa"), std::string::npos);
  EXPECT_FALSE(fs::exists(out / "render"));
  fs::remove_all(out);
}

TEST(Cli, FigureFromSnapshotsWritesImageAndFieldCsv) {
  const fs::path out = freshDir("figure");
  ASSERT_EQ(
      run("simulate -q --duration 0.05 --set run.settle_time=0.01 --set output.snapshot_stride=1 "
          "--out " +
          out.string())
          .status,
      0);
  const std::string snaps = (out / "snapshots.pfs").string();
  // Frames 1 ms apart from drive time -0.01 to 0.05 s: the last 0.03 s are 30.
  const Result r = run("figure --kind velocity-bottom --from " + snaps + " --window 0.03");
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("averaged over drive time 0.021\u20130.05 s (30 snapshots)"),
            std::string::npos)
      << r.output;
  // All of it is in the M4 transient: a warning says so.
  EXPECT_NE(r.output.find("warning: the window (drive time 0.021 to 0.05 s, 30 frames"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("transient"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("settle"), std::string::npos) << r.output;
  const panflow::Image png = panflow::io::readPng((out / "velocity-bottom.png").string());
  EXPECT_GT(png.width, 400);
  const FigureWindow window = figureWindow(out / "velocity-bottom.csv");
  EXPECT_NEAR(window.start, 0.021, 1e-12);
  EXPECT_NEAR(window.end, 0.05, 1e-12);
  EXPECT_EQ(window.frames, 30);
  const auto csv = panflow::io::readCsv((out / "velocity-bottom.csv").string());
  ASSERT_EQ(csv.columns.size(), 5u);
  EXPECT_EQ(csv.columns[4], "count");
  // Every sample is a particle-frame of the bottom layer: the counts add up to
  // at most 30 frames x N, and some cells are filled.
  double samples = 0;
  for (const auto& row : csv.rows) samples += row[4];
  EXPECT_GT(samples, 30 * 100);
  EXPECT_LE(samples, 30 * 2175);
  // Pressure needs bottom hits, which snapshot files don't hold: a clear error.
  const Result p = run("figure --kind pressure --from " + snaps);
  EXPECT_EQ(p.status, 1);
  EXPECT_NE(p.output.find("bottom collisions"), std::string::npos) << p.output;
  // Vector formats beside the PNG from the same drawing.
  const Result v = run("figure --kind slice --from " + snaps + " --window 0.03 --format svg,pdf");
  ASSERT_EQ(v.status, 0) << v.output;
  EXPECT_FALSE(fs::exists(out / "slice.png"));
  EXPECT_EQ(slurp(out / "slice.svg").rfind("<?xml", 0), 0u);
  EXPECT_EQ(slurp(out / "slice.pdf").rfind("%PDF-", 0), 0u);
  EXPECT_TRUE(fs::exists(out / "slice.csv"));
  // The slice's arrows are coloured by speed: its colour bar (viridis from
  // end to end) sits right of the plot.
  ASSERT_EQ(run("figure --kind slice --from " + snaps + " --window 0.03").status, 0);
  const panflow::Image slice = panflow::io::readPng((out / "slice.png").string());
  bool low = false, high = false;
  for (int y = 0; y < slice.height; ++y)
    for (int x = slice.width - 150; x < slice.width; ++x) {
      const panflow::Rgba c = slice.at(x, y);
      low = low || (std::abs(c.r - 68) < 8 && std::abs(c.g - 1) < 8 && std::abs(c.b - 84) < 8);
      high = high || (std::abs(c.r - 253) < 8 && std::abs(c.g - 231) < 8 && std::abs(c.b - 37) < 8);
    }
  EXPECT_TRUE(low && high) << "no colour bar right of the slice";
  // The default window (0.4 s) is longer than the file: it starts at its
  // first frame, in the settle, and says so.
  const Result whole = run("figure --kind velocity-bottom --from " + snaps);
  ASSERT_EQ(whole.status, 0) << whole.output;
  EXPECT_NE(whole.output.find("drive time -0.01 to 0.05 s, 61 frames; --window 0.4 s) starts "
                              "before the first frame"),
            std::string::npos)
      << whole.output;
  EXPECT_NE(whole.output.find("reaches into the settle"), std::string::npos) << whole.output;
  // A window between two frames, or ending after the last: exit 1 saying why.
  const Result empty =
      run("figure --kind velocity-bottom --from " + snaps + " --window 0.0004 --window-end 0.0305");
  EXPECT_EQ(empty.status, 1);
  EXPECT_NE(empty.output.find("no frame has a drive time in (0.0301, 0.0305] s"), std::string::npos)
      << empty.output;
  const Result late = run("figure --kind velocity-bottom --from " + snaps + " --window-end 0.06");
  EXPECT_EQ(late.status, 1);
  EXPECT_NE(late.output.find("after the last frame (drive time 0.05 s)"), std::string::npos)
      << late.output;
  // The old frame count: exit 1 naming what to give instead.
  const Result count = run("figure --kind velocity-bottom --from " + snaps + " --snapshots 30");
  EXPECT_EQ(count.status, 1);
  EXPECT_NE(count.output.find("--window SECONDS"), std::string::npos) << count.output;
  // An unknown format: exit 1 naming the option and the valid ones, before any work.
  const Result bad = run("figure --kind slice --from " + snaps + " --format eps");
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.output.find("--format"), std::string::npos) << bad.output;
  EXPECT_NE(bad.output.find("png, svg, pdf"), std::string::npos) << bad.output;
  fs::remove_all(out);
}

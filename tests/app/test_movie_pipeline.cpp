// The movie of `panflow run` drawn and encoded on threads of their own gives
// the same files as drawing and encoding each frame in turn (--serial), the
// poster of a run without movie is the movie's last frame, and an
// interrupted run leaves no movie behind.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include "cli_helpers.hpp"
#include "panflow/io/png.hpp"
#include "panflow/io/video.hpp"

using namespace cli_test;

namespace {

// 300 particles, 0.15 s of drive filmed from its start: 46 frames of 320x240
// at the default 10x slow motion and 30 frames/s.
const std::string kSmallMovie =
    " -q --set physics.particles=300 --set 'physics.pan_radius=\"6 sigma\"' --duration 0.15"
    " --set run.settle_time=0.05 --set render.start=0 --set render.length=0.15"
    " --set render.width=320 --set render.height=240 --set output.measures=false";

std::vector<panflow::Image> decodeAll(const fs::path& movie) {
  panflow::io::VideoDecoder decoder(movie.string());
  std::vector<panflow::Image> frames;
  panflow::Image frame;
  while (decoder.read(frame)) frames.push_back(frame);
  return frames;
}

// The frames are prepared on the engine's thread (colours, the overlays'
// running field averages, the measures in the text) and drawn on another:
// each overlay and a colour mode with state of its own (the tracer bands
// fixed on the first frame) against the serial run.
struct MovieCase {
  const char* name;
  const char* settings;
};

void PrintTo(const MovieCase& c, std::ostream* os) {
  *os << c.name;
}

class MoviePipeline : public ::testing::TestWithParam<MovieCase> {};

TEST_P(MoviePipeline, SameFramesAndPosterAsTheSerialRun) {
  const std::string name = GetParam().name;
  const std::string movie = kSmallMovie + GetParam().settings;
  const fs::path serial = freshDir("movie_serial_" + name),
                 pipelined = freshDir("movie_pipelined_" + name);
  const Result a =
      run(std::string(PANFLOW_BINARY) + " run" + movie + " --serial --out " + serial.string());
  ASSERT_EQ(a.status, 0) << a.output;
  const Result b =
      run(std::string(PANFLOW_BINARY) + " run" + movie + " --out " + pipelined.string());
  ASSERT_EQ(b.status, 0) << b.output;

  const std::vector<panflow::Image> fa = decodeAll(serial / "movie.mp4");
  const std::vector<panflow::Image> fb = decodeAll(pipelined / "movie.mp4");
  // 0.15 s at 10x slow motion and 30 frames/s, both ends included.
  EXPECT_EQ(fa.size(), 46u);
  ASSERT_EQ(fa.size(), fb.size());
  for (std::size_t k = 0; k < fa.size(); ++k) {
    ASSERT_EQ(fa[k].width, 320);
    ASSERT_EQ(fa[k].height, 240);
    ASSERT_TRUE(fa[k].pixels == fb[k].pixels) << "decoded frame " << k << " differs";
  }
  // Consecutive frames differ (the bed moves), so equal movies mean the same
  // frames in the same order.
  EXPECT_FALSE(fa.front().pixels == fa.back().pixels);
  // The posters' pixels (their bytes differ only in the provenance text
  // chunk, which names each run's command line).
  const panflow::Image poster_a = panflow::io::readPng((serial / "poster.png").string()),
                       poster_b = panflow::io::readPng((pipelined / "poster.png").string());
  EXPECT_EQ(poster_a.width, 320);
  EXPECT_EQ(poster_a.height, poster_b.height);
  EXPECT_TRUE(poster_a.pixels == poster_b.pixels);
  fs::remove_all(serial);
  fs::remove_all(pipelined);
}

// Without the movie (render.movie = false) only the poster's frame is drawn,
// but every movie frame still passes through the state the overlays and
// colours carry from frame to frame: the poster is the movie's last frame,
// pixel for pixel, pipelined and serial. The progress line counts the one
// frame drawn, and ends at 100%.
TEST_P(MoviePipeline, PosterWithoutTheMovieIsTheMoviesLastFrame) {
  const std::string name = GetParam().name;
  const std::string movie = kSmallMovie + GetParam().settings;
  const fs::path with_movie = freshDir("poster_with_movie_" + name),
                 pipelined = freshDir("poster_only_" + name),
                 serial = freshDir("poster_only_serial_" + name);
  const Result a =
      run(std::string(PANFLOW_BINARY) + " run" + movie + " --out " + with_movie.string());
  ASSERT_EQ(a.status, 0) << a.output;
  // Not quiet: the progress line is wanted (it goes to stderr, a plain line
  // when not on a terminal).
  ASSERT_EQ(movie.rfind(" -q ", 0), 0u);
  const std::string loud = movie.substr(3) + " --set render.movie=false";
  const Result b =
      run(std::string(PANFLOW_BINARY) + " run" + loud + " --out " + pipelined.string() + " 2>&1");
  ASSERT_EQ(b.status, 0) << b.output;
  const Result c =
      run(std::string(PANFLOW_BINARY) + " run -q" + loud + " --serial --out " + serial.string());
  ASSERT_EQ(c.status, 0) << c.output;

  EXPECT_FALSE(fs::exists(pipelined / "movie.mp4"));
  EXPECT_FALSE(fs::exists(serial / "movie.mp4"));
  const panflow::Image last = panflow::io::readPng((with_movie / "poster.png").string());
  ASSERT_EQ(last.width, 320);
  for (const fs::path& dir : {pipelined, serial}) {
    const panflow::Image poster = panflow::io::readPng((dir / "poster.png").string());
    ASSERT_EQ(poster.width, last.width) << dir;
    ASSERT_EQ(poster.height, last.height) << dir;
    EXPECT_TRUE(poster.pixels == last.pixels) << dir << ": the poster differs from the movie's";
  }
  EXPECT_NE(b.output.find("100.0%"), std::string::npos) << b.output;
  EXPECT_NE(b.output.find("poster 1/1 frames"), std::string::npos) << b.output;
  EXPECT_EQ(b.output.find("movie "), std::string::npos) << b.output;
  fs::remove_all(with_movie);
  fs::remove_all(pipelined);
  fs::remove_all(serial);
}

INSTANTIATE_TEST_SUITE_P(
    Overlays, MoviePipeline,
    ::testing::Values(MovieCase{"plain", ""},
                      MovieCase{"bottom_arrows", " --set 'render.overlay=\"bottom-arrows\"'"},
                      MovieCase{"section_tracers",
                                " --set 'render.overlay=\"section\"'"
                                " --set 'render.colour=\"tracer-height\"'"}),
    [](const ::testing::TestParamInfo<MovieCase>& info) { return std::string(info.param.name); });

// Neither movie nor poster: nothing is drawn, so no GL context is made. With
// an OpenGL that cannot give panflow a context (Mesa told to offer 2.0 only)
// the run still completes; the same run with a poster fails, so the setting
// does break the renderer.
TEST(MovieOff, NoImageWantedNeedsNoRenderer) {
  const std::string no_gl = "MESA_GL_VERSION_OVERRIDE=2.0 ";
  const fs::path none = freshDir("no_image"), poster = freshDir("no_gl_poster");
  const Result a =
      run(no_gl + PANFLOW_BINARY + " run" + kSmallMovie +
          " --set render.movie=false --set render.poster=false --out " + none.string() + " 2>&1");
  EXPECT_EQ(a.status, 0) << a.output;
  EXPECT_TRUE(fs::exists(none / "summary.toml"));
  EXPECT_FALSE(fs::exists(none / "movie.mp4"));
  EXPECT_FALSE(fs::exists(none / "poster.png"));
  const Result b = run(no_gl + PANFLOW_BINARY + " run" + kSmallMovie +
                       " --set render.movie=false --out " + poster.string() + " 2>&1");
  EXPECT_NE(b.status, 0) << b.output;
  EXPECT_NE(b.output.find("OpenGL"), std::string::npos) << b.output;
  fs::remove_all(none);
  fs::remove_all(poster);
}

TEST(MoviePipelineInterrupt, InterruptedRunLeavesNoMovie) {
  const fs::path out = freshDir("movie_interrupted");
  fs::create_directories(out);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    // Frames from the start of the drive for 5 s: far longer than the wait below.
    execl("/bin/sh", "sh", "-c",
          (std::string("exec ") + PANFLOW_BINARY +
           " run -q --set physics.particles=300 --set 'physics.pan_radius=\"6 sigma\"'"
           " --duration 5 --set run.settle_time=0.02 --set render.start=0 --set render.length=5"
           " --set render.width=320 --set render.height=240 --out " +
           out.string() + " > /dev/null 2>&1")
              .c_str(),
          static_cast<char*>(nullptr));
    _exit(127);
  }
  // Wait until the movie is under way (its temp file exists), then Ctrl-C.
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  bool started = false;
  while (!started && std::chrono::steady_clock::now() < deadline) {
    for (const auto& e : fs::directory_iterator(out))
      started = started || e.path().filename().string().rfind("movie.mp4.tmp", 0) == 0;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  ASSERT_TRUE(started) << "the run never opened its movie";
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  kill(pid, SIGINT);
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 130);
  EXPECT_FALSE(fs::exists(out / "movie.mp4"));
  EXPECT_FALSE(fs::exists(out / "poster.png"));
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos)
        << "left behind: " << e.path();
  fs::remove_all(out);
}

}  // namespace

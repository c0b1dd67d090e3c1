// Fuzz and fault suite (slow, seeded, bounded): mutated scenes, damaged
// snapshot files under a memory limit, signals at random moments, a full
// disk. Each case asserts the contract of the README: exit 0, 1, 2 or 130
// only; an error names what was wrong; a run that did not complete leaves no
// file that looks complete and no temp file. Tallies in docs/stability.md.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/mount.h>
#include <sys/wait.h>

#include <chrono>
#include <cstring>
#include <map>
#include <random>
#include <thread>

#include "cli_helpers.hpp"
#include "panflow/core/error.hpp"
#include "panflow/io/snapshot.hpp"

using namespace cli_test;

namespace {

const std::string kBinary = PANFLOW_BINARY;
// Every run gets a hang guard (timeout sends SIGTERM, then SIGKILL): a run
// killed by it shows up as status 124 or 137 and fails the test.
const std::string kGuard = "timeout -k 5 60 ";
// The scene fuzz uses a shorter guard: a valid but slow scene (g = 1e5 g
// keeps a dense bed colliding) is stopped by its SIGTERM (status 124; a run
// deaf to it would need the SIGKILL: 137).
const std::string kShortGuard = "timeout -k 5 15 ";

bool anyTempFile(const fs::path& dir) {
  std::error_code ec;
  for (auto it = fs::recursive_directory_iterator(dir, ec);
       it != fs::recursive_directory_iterator(); ++it)
    if (it->path().filename().string().find(".tmp.") != std::string::npos) return true;
  return false;
}

std::vector<std::string> splitLines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) out.push_back(line);
  return out;
}

// One mutation of a scene file, in the spirit of a careless or hostile edit.
std::string mutateScene(const std::vector<std::string>& lines, std::mt19937_64& rng) {
  static const char* kPool[] = {"0",
                                "-1",
                                "1e300",
                                "1e-300",
                                "nan",
                                "inf",
                                "-inf",
                                "\"\"",
                                "\"abc\"",
                                "true",
                                "[]",
                                "{}",
                                "9223372036854775807",
                                "-9223372036854775808",
                                "0.5",
                                "1e9",
                                "\"1e9 mm\"",
                                "\"-5 sigma\"",
                                "\"12.5 sigma\"",
                                "0x7fffffff",
                                "1979-05-27T07:32:00Z",
                                "3",
                                "360"};
  std::vector<std::string> ls = lines;
  const int count = 1 + static_cast<int>(rng() % 3);
  for (int m = 0; m < count && !ls.empty(); ++m) {
    const std::size_t i = rng() % ls.size();
    const std::size_t eq = ls[i].find('=');
    switch (rng() % 6) {
      case 0:
        ls.erase(ls.begin() + static_cast<long>(i));
        break;
      case 1:
      case 2:
        if (eq != std::string::npos && ls[i][0] != '#')
          ls[i] = ls[i].substr(0, eq + 1) + " " + kPool[rng() % (sizeof kPool / sizeof *kPool)];
        break;
      case 3:
        if (eq != std::string::npos && ls[i][0] != '#') {
          try {
            const double v = std::stod(ls[i].substr(eq + 1));
            const int k = static_cast<int>(rng() % 25) - 12;
            char b[40];
            std::snprintf(b, sizeof b, "%.6g", v * std::pow(10.0, k));
            ls[i] = ls[i].substr(0, eq + 1) + " " + b;
          } catch (...) {
          }
        }
        break;
      case 4:
        ls.insert(ls.begin() + static_cast<long>(i), ls[i]);
        break;
      default:
        if (!ls[i].empty()) ls[i][rng() % ls[i].size()] ^= static_cast<char>(1 << (rng() % 8));
    }
  }
  std::string text;
  for (const std::string& l : ls) text += l + "\n";
  return text;
}

// The exit code; a death by the signal itself (it came before panflow's
// handlers were installed, while the program was still being loaded) is
// minus the signal number.
int exitStatus(int status) {
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

}  // namespace

// 200 mutated scenes (seed 20261217): each is either run (exit 0 with a
// completed summary, or 2 with a diagnosis), refused (exit 1) with a message
// naming the scene file, or, if valid but slow, stopped by the guard's
// SIGTERM with an "interrupted" summary; never a crash, a deaf hang or
// another code.
TEST(Faults, MutatedScenesAreRunOrRefusedClearly) {
  const fs::path dir = freshDir("scene_fuzz");
  fs::create_directories(dir);
  const auto lines = splitLines(slurp(fs::path(PANFLOW_SOURCE_DIR) / "scenes" / "default.toml"));
  std::mt19937_64 rng(20261217);
  std::map<int, int> tally;
  for (int k = 0; k < 200; ++k) {
    const fs::path scene = dir / ("m" + std::to_string(k) + ".toml");
    { std::ofstream(scene, std::ios::binary) << mutateScene(lines, rng); }
    const fs::path out = dir / ("o" + std::to_string(k));
    // A short run of a smaller bed; the mutation may override either.
    const Result r =
        run(kShortGuard + "sh -c 'ulimit -v 4000000; exec " + kBinary + " simulate -q " +
            scene.string() +
            " --duration 0.01 --set run.settle_time=0.01 --set output.snapshots=false --out " +
            out.string() + "'");
    ++tally[r.status];
    SCOPED_TRACE("case " + std::to_string(k) + ": " + r.output);
    ASSERT_TRUE(r.status == 0 || r.status == 1 || r.status == 2 || r.status == 124) << r.status;
    if (r.status == 124) {
      EXPECT_NE(slurp(out / "summary.toml").find("status = \"interrupted\""), std::string::npos);
    }
    if (r.status == 1) {
      EXPECT_NE(r.output.find("panflow: error: "), std::string::npos);
    }
    if (r.status == 1 && r.output.find("output folder") == std::string::npos) {
      EXPECT_NE(r.output.find(scene.filename().string()), std::string::npos)
          << "the error does not name the file";
    }
    if (r.status != 0) {
      EXPECT_FALSE(fs::exists(out / "measures.csv"));
    }
    if (fs::exists(out)) {
      EXPECT_FALSE(anyTempFile(out));
    }
    if (r.status == 0) {
      EXPECT_NE(slurp(out / "summary.toml").find("status = \"completed\""), std::string::npos);
    }
    fs::remove_all(out);
  }
  std::printf(
      "[ tally    ] mutated scenes: %d run (exit 0), %d refused (exit 1), %d physics failures "
      "(exit 2), %d valid but slow, stopped by SIGTERM\n",
      tally[0], tally[1], tally[2], tally[124]);
  fs::remove_all(dir);
}

// 80 damaged copies of a real snapshot file (seed 7): truncations, bit
// flips, huge particle counts with consistent checksums, header-only files.
// The reader refuses every damaged file on a full read naming the file, and
// `render` and `figure --from` under a 1 GB address-space limit exit 0 or 1,
// never leave a movie or figure after an error, and never exhaust memory.
TEST(Faults, DamagedSnapshotsAreRefusedWithoutExhaustingMemory) {
  const fs::path dir = freshDir("snap_fuzz");
  const Result made =
      run(kBinary +
          " simulate -q --duration 0.03 --set run.settle_time=0.01 --set physics.particles=40 "
          "--set 'physics.pan_radius=\"4 sigma\"' --set output.snapshot_stride=2 --out " +
          (dir / "src").string());
  ASSERT_EQ(made.status, 0) << made.output;
  const std::string good = slurp(dir / "src" / "snapshots.pfs");
  const std::size_t text =
      static_cast<unsigned char>(good[84]) | static_cast<unsigned char>(good[85]) << 8;
  const std::size_t header = 92 + text;
  std::mt19937_64 rng(7);
  std::map<std::string, int> tally;
  for (int k = 0; k < 80; ++k) {
    std::string bad = good;
    std::string kind;
    switch (k % 4) {
      case 0:
        kind = "truncated";
        bad.resize(rng() % good.size());
        break;
      case 1: {
        kind = "bit flips";
        const int flips = 1 + static_cast<int>(rng() % 10);
        for (int f = 0; f < flips; ++f)
          bad[rng() % bad.size()] ^= static_cast<char>(1 << (rng() % 8));
        break;
      }
      case 2: {
        kind = "huge count";
        const std::uint64_t n = (k % 8 == 2) ? 40'000'000ull : (rng() >> (rng() % 60));
        std::memcpy(bad.data() + 16, &n, 8);  // little-endian host
        const std::uint32_t crc = panflow::io::snapshotChecksum(bad.data(), 88 + text);
        std::memcpy(bad.data() + 88 + text, &crc, 4);
        if (k % 8 == 2) bad.resize(header);  // header only
        break;
      }
      default: {
        kind = "value damage";  // a NaN or a decreasing time in one frame, checksums made valid
        const std::size_t n = 40, frame = 40 + 72 * n, frames = (good.size() - header) / frame;
        const std::size_t f = rng() % frames;
        const std::size_t at = header + f * frame + (rng() % 2 ? 4 : 36 + 8 * (rng() % (9 * n)));
        const double v = std::nan("");
        std::memcpy(bad.data() + at, &v, 8);
        const std::uint32_t crc =
            panflow::io::snapshotChecksum(bad.data() + header + f * frame, frame - 4);
        std::memcpy(bad.data() + header + f * frame + frame - 4, &crc, 4);
      }
    }
    if (bad == good) continue;
    const fs::path file = dir / ("d" + std::to_string(k) + ".pfs");
    { std::ofstream(file, std::ios::binary) << bad; }
    SCOPED_TRACE("case " + std::to_string(k) + " (" + kind + ")");
    bool refused = false;
    try {
      panflow::io::SnapshotReader r(file.string());
      for (std::size_t i = 0; i < r.frameCount(); ++i) r.read(i);
      refused = r.frameCount() == 0;  // a header-only file holds nothing to use
    } catch (const panflow::InputError& e) {
      refused = std::string(e.what()).find(file.string()) != std::string::npos;
    }
    EXPECT_TRUE(refused) << "damage not detected";
    ++tally[kind];
    for (const std::string& cmd : {"render -q " + file.string() +
                                       " --set render.width=64 --set render.height=48 "
                                       "--set render.length=0.01 --set render.start=0",
                                   "figure -q --kind velocity-bottom --from " + file.string()}) {
      const fs::path out = dir / "out";
      const Result r = run(kGuard + "sh -c 'ulimit -v 1000000; exec " + kBinary + " " + cmd +
                           " --out " + out.string() + "'");
      EXPECT_TRUE(r.status == 0 || r.status == 1) << cmd << ": " << r.status << " " << r.output;
      EXPECT_EQ(r.output.find("bad_alloc"), std::string::npos) << r.output;
      if (r.status != 0) {
        EXPECT_FALSE(fs::exists(out / "movie.mp4"));
        EXPECT_FALSE(fs::exists(out / "velocity-bottom.png"));
      }
      if (fs::exists(out)) {
        EXPECT_FALSE(anyTempFile(out));
      }
      fs::remove_all(out);
    }
    fs::remove(file);
  }
  std::printf("[ tally    ] damaged snapshots:");
  for (const auto& [kind, n] : tally) std::printf(" %s %d,", kind.c_str(), n);
  std::printf(" every one refused\n");
  fs::remove_all(dir);
}

// SIGINT or SIGTERM at random moments (seed 11) of simulate, run and sweep:
// each ends with 0 (it finished first) or 130; after 130 the summary says
// "interrupted", nothing looks complete, no temp file is left.
TEST(Faults, SignalsAtRandomMomentsLeaveNothingThatLooksComplete) {
  const std::string small =
      " -q --set physics.particles=150 --set 'physics.pan_radius=\"5 sigma\"' --duration 0.6 "
      "--set run.settle_time=0.05";
  const std::vector<std::string> commands = {
      "simulate" + small + " --set output.snapshot_stride=1",
      "run" + small +
          " --snapshots --set render.width=160 --set render.height=120 --set render.start=0",
      "sweep --jobs 2 --f 20,30 --alpha 0 --no-thumbnails" + small};
  std::mt19937_64 rng(11);
  std::map<int, int> tally;
  for (int k = 0; k < 12; ++k) {
    const std::string& command = commands[k % commands.size()];
    const fs::path out = freshDir("signal_" + std::to_string(k));
    const pid_t pid = spawnShell("exec " + kBinary + " " + command + " --out " + out.string() +
                                 " > /dev/null 2>&1");
    ASSERT_GT(pid, 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(100 + rng() % 1500));
    kill(pid, k % 2 ? SIGTERM : SIGINT);
    int status = 0;
    waitpid(pid, &status, 0);
    const int code = exitStatus(status);
    ++tally[code];
    SCOPED_TRACE(command + ", case " + std::to_string(k));
    ASSERT_TRUE(code == 0 || code == 130 || code == -SIGINT || code == -SIGTERM) << code;
    if (code < 0) {  // killed while loading: it had not written anything
      EXPECT_FALSE(fs::exists(out / "summary.toml"));
      EXPECT_FALSE(fs::exists(out / "scene.resolved.toml"));
    }
    EXPECT_FALSE(anyTempFile(out));
    if (code == 130 && command.rfind("sweep", 0) != 0) {
      // Once the run had begun (its resolved scene is written) a summary says so.
      if (fs::exists(out / "scene.resolved.toml")) {
        EXPECT_NE(slurp(out / "summary.toml").find("status = \"interrupted\""), std::string::npos);
      }
      for (const char* name :
           {"measures.csv", "period_measures.csv", "snapshots.pfs", "movie.mp4", "poster.png"})
        EXPECT_FALSE(fs::exists(out / name)) << name;
    }
    if (code == 130 && command.rfind("sweep", 0) == 0) {
      EXPECT_FALSE(fs::exists(out / "sweep.csv"));
    }
    if (fs::exists(out / "snapshots.pfs")) {  // complete-looking, so it must be complete
      panflow::io::SnapshotReader r((out / "snapshots.pfs").string());
      EXPECT_GT(r.frameCount(), 0u);
      EXPECT_NO_THROW(r.read(r.frameCount() - 1));
    }
    fs::remove_all(out);
  }
  std::printf(
      "[ tally    ] signals: %d finished first (exit 0), %d interrupted (exit 130), %d before "
      "start-up ended\n",
      tally[0], tally[130], tally[-SIGINT] + tally[-SIGTERM]);
}

// A full disk (a small tmpfs): the run fails with exit 1 naming the file that
// did not fit, and still leaves a summary saying why (its room was reserved).
TEST(Faults, AFullDiskStillLeavesASummary) {
  const fs::path mnt = freshDir("full_disk");
  fs::create_directories(mnt);
  if (::mount("tmpfs", mnt.c_str(), "tmpfs", 0, "size=192k") != 0) {
    const std::string why = std::strerror(errno);
    fs::remove_all(mnt);
    GTEST_SKIP() << "cannot mount a tmpfs here (" << why << "; needs root or CAP_SYS_ADMIN)";
  }
  const Result r =
      run(kBinary +
          " simulate -q --duration 0.2 --set run.settle_time=0.01 --set physics.particles=300 "
          "--set 'physics.pan_radius=\"6 sigma\"' --set output.snapshot_stride=1 --out " +
          (mnt / "o").string());
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("No space left on device"), std::string::npos) << r.output;
  const std::string summary = slurp(mnt / "o" / "summary.toml");
  EXPECT_NE(summary.find("status = \"failed\""), std::string::npos) << summary;
  EXPECT_NE(summary.find("No space left on device"), std::string::npos) << summary;
  EXPECT_FALSE(fs::exists(mnt / "o" / "snapshots.pfs"));
  EXPECT_FALSE(anyTempFile(mnt / "o"));
  ::umount(mnt.c_str());
  fs::remove_all(mnt);
}

// Memory a setting asks for beyond what the process may have (a 400 MB
// address-space limit: a small run needs about 200 MB of it, the 1000-sigma
// pan's cell grid more than the rest): the error names the keys and values
// that sized the allocation, not std::bad_alloc.
TEST(Faults, OutOfMemoryNamesTheSettingsThatAskedForIt) {
  const fs::path out = freshDir("out_of_memory");
  const Result r = run(kGuard + "sh -c 'ulimit -v 400000; exec " + kBinary +
                       " simulate -q --duration 0.01 --set physics.particles=200 --set "
                       "physics.pan_radius=\\\"1000\\ sigma\\\" --out " +
                       out.string() + "'");
  EXPECT_EQ(r.status, 1) << r.output;
  EXPECT_NE(r.output.find("out of memory"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("physics.pan_radius = 1000 sigma"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("engine.cell_factor = 1"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("bad_alloc"), std::string::npos) << r.output;
  // Nothing of the run looks complete: no measures, no snapshots, no temp file.
  EXPECT_FALSE(fs::exists(out / "measures.csv"));
  EXPECT_FALSE(fs::exists(out / "snapshots.pfs"));
  EXPECT_FALSE(anyTempFile(out));
  fs::remove_all(out);
}

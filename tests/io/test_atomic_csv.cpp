// AtomicFile (all-or-nothing output, Ctrl-C cleanup) and CSV round trips.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <bit>
#include <cmath>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <sstream>

#include "panflow/core/error.hpp"
#include "panflow/io/atomic_file.hpp"
#include "panflow/io/csv.hpp"
#include "scratch_dir.hpp"

namespace fs = std::filesystem;
using namespace panflow;
using panflow::io::AtomicFile;
using panflow::io::CsvWriter;

namespace {

using AtomicCsvTest = panflow::io::testing::ScratchDirTest;

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

}  // namespace

TEST_F(AtomicCsvTest, CommitMakesFileAppearWithContents) {
  const std::string path = file("out.txt");
  {
    AtomicFile f(path);
    EXPECT_EQ(f.tempPath(), tempOf(path));
    f.write("hello ");
    f.stream() << "world " << 42 << '\n';
    std::string big(200000, 'x');  // larger than the internal buffer
    f.write(big.data(), big.size());
    EXPECT_FALSE(fs::exists(path));
    EXPECT_TRUE(fs::exists(f.tempPath()));
    f.commit();
    EXPECT_TRUE(f.committed());
    EXPECT_FALSE(fs::exists(f.tempPath()));
    EXPECT_THROW(f.commit(), Error);
    EXPECT_THROW(f.write("more"), Error);
  }
  EXPECT_EQ(slurp(path), "hello world 42\n" + std::string(200000, 'x'));
}

TEST_F(AtomicCsvTest, DestructorWithoutCommitRemovesTempAndKeepsOldFile) {
  const std::string path = file("out.txt");
  io::writeFileAtomic(path, "old contents");
  {
    AtomicFile f(path);
    f.write("new contents that never get committed");
    EXPECT_TRUE(fs::exists(tempOf(path)));
    EXPECT_EQ(slurp(path), "old contents");  // old file untouched while writing
  }
  EXPECT_FALSE(fs::exists(tempOf(path)));
  EXPECT_EQ(slurp(path), "old contents");
}

TEST_F(AtomicCsvTest, CommitReplacesExistingFile) {
  const std::string path = file("out.txt");
  io::writeFileAtomic(path, "first");
  io::writeFileAtomic(path, "second, longer");
  EXPECT_EQ(slurp(path), "second, longer");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(AtomicCsvTest, ExceptionUnwindingLeavesNothing) {
  const std::string path = file("out.txt");
  try {
    AtomicFile f(path);
    f.write("partial");
    throw std::runtime_error("simulated failure");
  } catch (const std::runtime_error&) {
  }
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(AtomicCsvTest, OpenFailureNamesPath) {
  const std::string path = file("no/such/dir/out.txt");
  try {
    AtomicFile f(path);
    FAIL() << "no error";
  } catch (const Error& e) {
    std::string msg = e.what();
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("No such file or directory"), std::string::npos) << msg;
  }
  // A failed open must not leave the path marked as busy.
  fs::create_directories(file("no/such/dir"));
  EXPECT_NO_THROW(io::writeFileAtomic(path, "x"));
}

TEST_F(AtomicCsvTest, TwoWritersOfOneFileAreRejected) {
  const std::string path = file("out.txt");
  AtomicFile a(path);
  EXPECT_THROW(AtomicFile b(path), Error);
  a.commit();
  EXPECT_NO_THROW(io::writeFileAtomic(path, "again"));  // free again after commit
}

TEST_F(AtomicCsvTest, RemoveAllTempFilesRemovesRegisteredTemps) {
  const int before = io::registeredTempFileCount();
  {
    AtomicFile a(file("a.txt"));
    AtomicFile b(file("b.txt"));
    a.write("aaa");
    b.write("bbb");
    EXPECT_EQ(io::registeredTempFileCount(), before + 2);
    ASSERT_TRUE(fs::exists(a.tempPath()));
    ASSERT_TRUE(fs::exists(b.tempPath()));
    io::removeAllTempFiles();
    EXPECT_FALSE(fs::exists(a.tempPath()));
    EXPECT_FALSE(fs::exists(b.tempPath()));
    // The file is gone, so committing must fail rather than pretend success.
    EXPECT_THROW(a.commit(), Error);
    EXPECT_FALSE(fs::exists(file("a.txt")));
  }
  EXPECT_EQ(io::registeredTempFileCount(), before);
  EXPECT_TRUE(fs::is_empty(dir_));
}

extern "C" void cleanupAndExit(int) {
  io::removeAllTempFiles();
  _exit(3);
}

// The intended use: a SIGINT handler that removes the temp files and exits.
// Runs in a death-test child, so the temp name carries the child's pid; the
// parent checks that the directory is empty afterwards.
TEST_F(AtomicCsvTest, SigintHandlerCleansUp) {
  const std::string path = file("out.pfs");
  EXPECT_EXIT(
      {
        std::signal(SIGINT, cleanupAndExit);
        AtomicFile f(path);
        f.write("half a snapshot");
        if (!fs::exists(f.tempPath())) _exit(1);
        std::raise(SIGINT);
        _exit(2);  // not reached
      },
      ::testing::ExitedWithCode(3), "");
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(AtomicCsvTest, RegistryReleasesSlotsOnCommit) {
  const int before = io::registeredTempFileCount();
  // More files than registry slots, one after another: slots must be reused.
  for (int i = 0; i < io::kMaxTempFiles + 2; ++i)
    io::writeFileAtomic(file("f.txt"), std::to_string(i));
  EXPECT_EQ(io::registeredTempFileCount(), before);
  EXPECT_EQ(slurp(file("f.txt")), std::to_string(io::kMaxTempFiles + 1));
}

TEST_F(AtomicCsvTest, CsvRoundTripIsExact) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::vector<std::vector<double>> rows = {
      {0.1, 1e-300, nan},
      {1.0 / 3.0, -0.0, inf},
      {-inf, std::numeric_limits<double>::denorm_min(), std::numeric_limits<double>::max()},
      {std::nextafter(0.1, 1.0), -2.5e17, 123456789012345678.0},
  };
  {
    CsvWriter w(file("m.csv"), {"time", "energy", "flux"});
    w.row({0.1, 1e-300, nan});
    for (std::size_t i = 1; i < rows.size(); ++i) w.row(rows[i]);
    EXPECT_EQ(w.rowCount(), rows.size());
    EXPECT_FALSE(fs::exists(file("m.csv")));
    w.commit();
  }
  // Shortest forms, one NaN spelling.
  std::string text = slurp(file("m.csv"));
  // The comment lines first: provenance, then the units (energy and flux are
  // not columns of panflow's files, so their unit is unknown).
  const std::size_t table = text.find("\ntime,") + 1;
  EXPECT_EQ(text.rfind("# panflow ", 0), 0u) << text;
  EXPECT_NE(text.find("\n# units: time=s, energy=?, flux=?\n"), std::string::npos) << text;
  EXPECT_EQ(text.substr(table, text.find('\n', text.find('\n', table) + 1) + 1 - table),
            "time,energy,flux\n0.1,1e-300,nan\n");

  io::CsvTable t = io::readCsv(file("m.csv"));
  EXPECT_EQ(t.columns, (std::vector<std::string>{"time", "energy", "flux"}));
  ASSERT_EQ(t.rows.size(), rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i)
    for (std::size_t k = 0; k < 3; ++k) {
      if (std::isnan(rows[i][k]))
        EXPECT_TRUE(std::isnan(t.rows[i][k])) << i << "," << k;
      else
        EXPECT_EQ(std::bit_cast<std::uint64_t>(t.rows[i][k]),
                  std::bit_cast<std::uint64_t>(rows[i][k]))
            << i << "," << k << ": " << t.rows[i][k];
    }
}

TEST_F(AtomicCsvTest, CsvFormatsShortest) {
  EXPECT_EQ(io::formatCsvNumber(0.1), "0.1");
  EXPECT_EQ(io::formatCsvNumber(1e-300), "1e-300");
  EXPECT_EQ(io::formatCsvNumber(-std::numeric_limits<double>::quiet_NaN()), "nan");
  EXPECT_EQ(io::formatCsvNumber(-std::numeric_limits<double>::infinity()), "-inf");
  EXPECT_EQ(io::formatCsvNumber(3.0), "3");
}

TEST_F(AtomicCsvTest, CsvWriterChecksShape) {
  EXPECT_THROW(CsvWriter(file("a.csv"), {}), Error);
  EXPECT_THROW(CsvWriter(file("b.csv"), {"a", "b,c"}), Error);
  CsvWriter w(file("c.csv"), {"a", "b"});
  EXPECT_THROW(w.row({1.0}), Error);
  EXPECT_THROW(w.row({1.0, 2.0, 3.0}), Error);
  EXPECT_EQ(w.rowCount(), 0u);
}

TEST_F(AtomicCsvTest, UncommittedCsvLeavesNothing) {
  {
    CsvWriter w(file("m.csv"), {"t"});
    w.row({1.0});
  }
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(AtomicCsvTest, ReadCsvRejectsMalformed) {
  io::writeFileAtomic(file("bad1.csv"), "a,b\n1,2\n3\n");
  io::writeFileAtomic(file("bad2.csv"), "a,b\n1,x2\n");
  io::writeFileAtomic(file("bad3.csv"), "a,b\n1,\n");
  for (const char* name : {"bad1.csv", "bad2.csv", "bad3.csv"}) {
    try {
      io::readCsv(file(name));
      ADD_FAILURE() << name << " accepted";
    } catch (const InputError& e) {
      std::string msg = e.what();
      EXPECT_NE(msg.find(std::string(name) + " line"), std::string::npos) << msg;
    }
  }
  EXPECT_THROW(io::readCsv(file("missing.csv")), InputError);
}

// Links planted for every temp name the old scheme would use
// ("<path>.tmp.<pid>" and a range of pids after it) redirect nothing: the
// temp name has a random part and is created exclusively without following
// links; the victim keeps its contents.
TEST_F(AtomicCsvTest, PlantedTempLinksDoNotRedirectTheWrite) {
  const std::string victim = file("victim.txt");
  io::writeFileAtomic(victim, "precious");
  const std::string path = file("summary.toml");
  for (int pid = ::getpid() - 5; pid < ::getpid() + 50; ++pid)
    fs::create_symlink(victim, path + ".tmp." + std::to_string(pid));
  io::writeFileAtomic(path, "summary");
  EXPECT_EQ(slurp(victim), "precious");
  EXPECT_EQ(slurp(path), "summary");
  EXPECT_FALSE(fs::is_symlink(path));
}

TEST_F(AtomicCsvTest, SymlinkedOutputFileIsRefused) {
  const std::string victim = file("victim.txt");
  io::writeFileAtomic(victim, "precious");
  const std::string path = file("measures.csv");
  fs::create_symlink(victim, path);
  try {
    io::writeFileAtomic(path, "rows");
    ADD_FAILURE() << "wrote to a symlinked output";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("symbolic link"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_EQ(slurp(victim), "precious");
  EXPECT_TRUE(fs::is_symlink(path));
}

TEST_F(AtomicCsvTest, TempNamesAreFreshEachTime) {
  const std::string path = file("a.txt");
  std::string first, second;
  {
    AtomicFile f(path);
    first = f.tempPath();
  }
  {
    AtomicFile f(path);
    second = f.tempPath();
  }
  EXPECT_EQ(first.rfind(path + ".tmp." + std::to_string(::getpid()) + ".", 0), 0u) << first;
  EXPECT_NE(first, second);
}

namespace {

// A pid that no process has: a child that has exited and been reaped.
pid_t deadPid() {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  int status = 0;
  ::waitpid(child, &status, 0);
  return child;
}

std::set<std::string> namesIn(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

}  // namespace

TEST_F(AtomicCsvTest, ClaimingAnOwnedFolderRemovesOnlyTempFilesOfDeadRuns) {
  const fs::path dir = file("out");
  io::claimOutputFolder(dir.string(), {"measures.csv"});
  const std::string dead = std::to_string(deadPid());
  const std::string self = std::to_string(::getpid());
  const std::string stale = "trajectory.bin.tmp." + dead + ".0123abcd";
  const std::string live = "measures.csv.tmp." + self + ".89abcdef";
  // pid 1 is alive, but started long after this file was last written: its
  // number was reused, so the run that wrote the file is gone.
  const std::string reused = "poster.png.tmp.1.feedbeef";
  const std::vector<std::string> foreign = {
      "notes.txt",                           // another name entirely
      "data.tmp." + dead + ".keep",          // not 8 hex digits
      "data.tmp." + dead + ".0123ABCD",      // AtomicFile writes lowercase only
      "data.tmp.x" + dead + ".0123abcd",     // not a pid
      "data.tmp." + dead + ".0123abcd.bak",  // something after the random part
  };
  for (const std::string& name : foreign) io::writeFileAtomic((dir / name).string(), "x");
  for (const std::string& name : {stale, live, reused}) std::ofstream(dir / name) << "partial";
  const timespec long_ago[2] = {{1000000000, 0}, {1000000000, 0}};  // 2001
  ASSERT_EQ(::utimensat(AT_FDCWD, (dir / reused).c_str(), long_ago, 0), 0);

  io::claimOutputFolder(dir.string(), {"measures.csv"});

  std::set<std::string> expected(foreign.begin(), foreign.end());
  expected.insert({io::kOutputMarker, live});
  EXPECT_EQ(namesIn(dir), expected);
}

TEST_F(AtomicCsvTest, ClaimingAForeignFolderRemovesNothing) {
  const fs::path dir = file("theirs");
  fs::create_directories(dir);
  const std::string stale = "measures.csv.tmp." + std::to_string(deadPid()) + ".0123abcd";
  std::ofstream(dir / stale) << "not ours";
  // The folder holds none of the outputs, so panflow marks it and takes it;
  // a folder it refuses keeps everything.
  EXPECT_THROW(io::claimOutputFolder(dir.string(), {stale}), InputError);
  EXPECT_TRUE(fs::exists(dir / stale));
}

TEST_F(AtomicCsvTest, RemoveStaleTempFilesKeepsALiveAtomicFile) {
  AtomicFile f(file("movie.mp4"));
  f.write("frame");
  EXPECT_TRUE(io::removeStaleTempFiles(file("")).empty());
  EXPECT_TRUE(fs::exists(f.tempPath()));
  f.commit();
}

TEST(CsvLabel, QuotesOnlyWhatRfc4180Needs) {
  EXPECT_EQ(io::csvLabel("heap"), "heap");
  EXPECT_EQ(io::csvLabel(""), "");
  EXPECT_EQ(io::csvLabel("DEM, dt"), "\"DEM, dt\"");
  EXPECT_EQ(io::csvLabel("say \"hi\""), "\"say \"\"hi\"\"\"");
  EXPECT_EQ(io::csvLabel("two\nlines"), "\"two\nlines\"");
}

TEST(CsvLabel, ReadsBackThroughReadCsvRecord) {
  const std::vector<std::string> labels = {"a, \"quoted\" b", "", "plain", "x\ny", ",", "\"\""};
  std::string text;
  for (const std::string& label : labels) {
    if (!text.empty() || &label != &labels.front()) text += ',';
    text += io::csvLabel(label);
  }
  text += "\r\nnext,\n";
  std::istringstream in(text);
  std::vector<std::string> cells;
  ASSERT_TRUE(io::readCsvRecord(in, cells));
  EXPECT_EQ(cells, labels);
  ASSERT_TRUE(io::readCsvRecord(in, cells));
  EXPECT_EQ(cells, (std::vector<std::string>{"next", ""}));  // a trailing empty cell counts
  EXPECT_FALSE(io::readCsvRecord(in, cells));
  std::istringstream open_quote("\"never closed,1\n");
  EXPECT_THROW(io::readCsvRecord(open_quote, cells), InputError);
}

// Python's csv module (what pandas and scripts use) reads the labels back.
TEST_F(AtomicCsvTest, LabelsReadBackByPythonsCsvModule) {
  const char* python = "/usr/bin/python3";
  if (::access(python, X_OK) != 0) GTEST_SKIP() << "no " << python;
  const std::vector<std::string> labels = {"DEM, dt = t_c/10", "say \"hi\", twice", "", "plain"};
  std::string csv = "setting,value\n";
  for (const std::string& label : labels) csv += io::csvLabel(label) + ",1\n";
  io::writeFileAtomic(file("labels.csv"), csv);
  // One line per record: the label's bytes as hex (no quoting questions on the way back).
  const std::string command = std::string(python) +
                              " -c 'import csv, sys\n"
                              "for row in list(csv.reader(open(sys.argv[1], newline=\"\")))[1:]:\n"
                              "    print(len(row), row[0].encode().hex())' " +
                              file("labels.csv");
  FILE* pipe = ::popen(command.c_str(), "r");
  ASSERT_NE(pipe, nullptr);
  std::string out;
  char buf[256];
  while (std::fgets(buf, sizeof buf, pipe)) out += buf;
  ASSERT_EQ(::pclose(pipe), 0) << out;
  std::string expected;
  for (const std::string& label : labels) {
    expected += "2 ";
    for (unsigned char c : label) {
      char hex[3];
      std::snprintf(hex, sizeof hex, "%02x", c);
      expected += hex;
    }
    expected += "\n";
  }
  EXPECT_EQ(out, expected);
}

// panflow_bench: throughput of the event-driven engine on three fixed scenes.
// Prints Markdown tables (docs/benchmarks.md).
//
//   panflow_bench [--quick] [--case a|b|c|d]... [--shell X] [--capacity K]
//                 [--compare OLD_BINARY [--repeat R]]
//
// (a) elastic smooth spheres in a static closed pan, N = 2000 at volume
//     fraction 0.5 (no gravity, no drive): collisions per second.
// (b) the default scene (SimConfig defaults, drive from t = 0.1 s after a
//     settle of makeRandomBed(config, 0.35, seed 1)): driven transient 0.3 s,
//     then 0.2 s measured.
// (c) N = 15000, R = 33 sigma: 0.05 s measured after a settle of 0.1 s, and
//     the peak resident memory.
// (d) the heap: the default scene at f = 8 Hz, alpha = 144 deg (enduring
//     contacts), 0.2 s measured after a driven transient of 0.3 s.
//
// --compare OLD_BINARY runs another panflow_bench (an older engine) on the
// same cases, alternating with this one R times, and prints the ratio of
// CPU time per collision, old / new, pair by pair. Each case also prints one
// machine-readable line, `bench-result case=a cpu=... collisions=... ...`,
// which --compare reads (from binaries older than that line, the Markdown
// table).
//
// Every window is fixed in simulated time, so the hash of the final frame of
// each case is a fingerprint of the trajectory: it must not change when the
// engine is only made faster.

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "panflow/core/error.hpp"
#include "panflow/sim/engine.hpp"
#include "panflow/sim/initial.hpp"

using namespace panflow;
using namespace panflow::sim;

namespace {

double wallNow() {
  using clock = std::chrono::steady_clock;
  return std::chrono::duration<double>(clock::now().time_since_epoch()).count();
}

double cpuNow() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::string trim(std::string s) {
  const auto b = s.find_first_not_of(" \t\r\n");
  const auto e = s.find_last_not_of(" \t\r\n");
  return b == std::string::npos ? std::string() : s.substr(b, e - b + 1);
}

std::string readFirstLine(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  if (in) std::getline(in, line);
  return trim(line);
}

std::string cpuModel() {
  std::ifstream in("/proc/cpuinfo");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("model name", 0) == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return trim(line.substr(colon + 1));
    }
  return "unknown";
}

// The commit, read from .git without running git: HEAD, then the loose ref or
// packed-refs.
std::string gitCommit() {
  std::string git = std::string(PANFLOW_SOURCE_DIR) + "/.git";
  // A linked worktree's .git is a file naming its git directory.
  const std::string link = readFirstLine(git);
  if (link.rfind("gitdir: ", 0) == 0) git = link.substr(8);
  const std::string head = readFirstLine(git + "/HEAD");
  if (head.empty()) return "unknown";
  if (head.rfind("ref: ", 0) != 0) return head.substr(0, 12);
  const std::string ref = head.substr(5);
  // Branches of a linked worktree live in the main repository's directory.
  const std::string common = readFirstLine(git + "/commondir");
  if (!common.empty()) git = common[0] == '/' ? common : git + "/" + common;
  std::string id = readFirstLine(git + "/" + ref);
  if (id.empty()) {
    std::ifstream packed(git + "/packed-refs");
    std::string line;
    while (std::getline(packed, line))
      if (line.size() > 41 && line.compare(41, std::string::npos, ref) == 0)
        id = line.substr(0, 40);
  }
  return id.empty() ? "unknown" : id.substr(0, 12) + " (" + ref.substr(ref.rfind('/') + 1) + ")";
}

// The 1, 5 and 15 minute load averages.
std::string loadAverage() {
  std::istringstream in(readFirstLine("/proc/loadavg"));
  std::string a, b, c;
  in >> a >> b >> c;
  return a.empty() ? "unknown" : a + " " + b + " " + c;
}

// kB from a "Key:   123 kB" line of /proc/self/status.
long statusKb(const char* key) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::size_t n = std::strlen(key);
  while (std::getline(in, line))
    if (line.compare(0, n, key) == 0 && line.size() > n && line[n] == ':')
      return std::stol(line.substr(n + 1));
  return -1;
}

// Resets VmHWM to the current RSS (Linux >= 4.0); false if not possible.
bool resetPeakRss() {
  std::ofstream out("/proc/self/clear_refs");
  if (!out) return false;
  out << "5";
  out.flush();
  return static_cast<bool>(out);
}

// FNV-1a over the bytes of the frame's arrays and time.
std::uint64_t hashFrame(const Frame& f) {
  std::uint64_t h = 1469598103934665603ull;
  auto add = [&](const void* p, std::size_t n) {
    const auto* b = static_cast<const unsigned char*>(p);
    for (std::size_t k = 0; k < n; ++k) h = (h ^ b[k]) * 1099511628211ull;
  };
  add(&f.time, sizeof f.time);
  for (const auto* arr : {&f.position, &f.velocity, &f.spin})
    for (const Vec3& x : *arr) add(x.data(), 3 * sizeof(double));
  return h;
}

// What one measurement window did.
struct Window {
  std::string name;
  long n = 0;
  double sim = 0;      // simulated seconds
  double wall = 0;     // wall-clock seconds
  double cpu = 0;      // process CPU seconds
  EventCounts counts;  // difference over the window
  std::uint64_t root_iterations = 0;
  std::uint64_t hash = 0;
  long peak_kb = -1;  // VmHWM (case c only)
  long rss_before_kb = -1;

  std::uint64_t collisions() const {
    const auto& k = counts.by_kind;
    return k[int(EventKind::Pair)] + k[int(EventKind::Bottom)] + k[int(EventKind::Wall)] +
           k[int(EventKind::Lid)];
  }
  std::uint64_t events() const { return counts.total(); }  // every kind, no stale pops
  std::uint64_t popped() const { return counts.total() + counts.stale; }
};

EventCounts diff(const EventCounts& a, const EventCounts& b) {
  EventCounts d;
  for (int k = 0; k < kEventKinds; ++k) d.by_kind[k] = b.by_kind[k] - a.by_kind[k];
  d.stale = b.stale - a.stale;
  return d;
}

// Runs the engine from its current time to t_end and records the window.
Window measure(const std::string& name, Engine& e, double t_end) {
  Window w;
  w.name = name;
  w.n = static_cast<long>(e.size());
  const EventCounts c0 = e.counts();
  const std::uint64_t r0 = e.rootIterations();
  const double t0 = e.time();
  const double wall0 = wallNow(), cpu0 = cpuNow();
  e.advanceTo(t_end);
  w.wall = wallNow() - wall0;
  w.cpu = cpuNow() - cpu0;
  w.sim = e.time() - t0;
  w.counts = diff(c0, e.counts());
  w.root_iterations = e.rootIterations() - r0;
  w.hash = hashFrame(e.takeFrame());
  return w;
}

// Engine options under test (--shell, --capacity), applied to every case.
EngineOptions g_engine_options;

SimConfig withOptions(SimConfig c) {
  c.engine.neighbour_shell = g_engine_options.neighbour_shell;
  c.engine.neighbour_capacity = g_engine_options.neighbour_capacity;
  return c;
}

// ------------------------------------------------------------------ case (a)

constexpr double kSigma = 0.0115;

// Elastic smooth spheres, static closed pan without gravity.
SimConfig elasticConfig(long n, double phi) {
  SimConfig c;
  c.particles = n;
  auto& m = c.material;
  m.restitution = m.bottom_restitution = m.wall_restitution = 1.0;
  m.friction = 0;
  m.tc_time = 0;
  m.gravity = 0;
  auto& p = c.pan;
  p.frequency = 0;
  p.tilt = 0;
  p.orbit_radius = 0;
  p.phase_shift = 0;
  p.drive_start = 0;
  p.has_lid = true;
  // N pi s^3/6 / (pi Reff^2 Heff) = phi with Reff = R - s/2 = 7.5 s, Heff = H - s.
  const double r_eff = 7.5 * kSigma;
  const double h_eff = n * kSigma * kSigma * kSigma / (6 * phi * r_eff * r_eff);
  p.radius = r_eff + 0.5 * kSigma;
  p.lid_height = h_eff + kSigma;
  return c;
}

// N spheres on a jittered FCC lattice in the cylinder of the centres (radius
// R - s/2, height s/2 .. H - s/2): the largest lattice spacing that holds N
// sites, N sites in random order, Gaussian velocities (v_std per component).
ParticleState jitteredFcc(const SimConfig& c, std::uint64_t seed, double v_std) {
  const double s = c.material.sigma;
  const double r_eff = c.pan.radius - 0.5 * s;
  const double z_lo = 0.5 * s, z_hi = c.pan.lid_height - 0.5 * s;
  const long n = c.particles;
  Rng rng(seed);
  static const double basis[4][3] = {{0, 0, 0}, {0.5, 0.5, 0}, {0.5, 0, 0.5}, {0, 0.5, 0.5}};
  std::vector<Vec3> sites;
  double jitter = 0;
  // Nearest-neighbour distance d = a / sqrt(2); shrink until N sites fit.
  for (double d = 1.6 * s; d > 1.001 * s; d *= 0.995) {
    const double a = d * std::sqrt(2.0);
    jitter = 0.99 * (d - s) / (2 * std::sqrt(3.0));
    const double margin = std::sqrt(3.0) * jitter;
    const double rho_max = r_eff - margin, lo = z_lo + margin, hi = z_hi - margin;
    sites.clear();
    const int kx = static_cast<int>(std::ceil(rho_max / a)) + 1;
    const int kz = static_cast<int>(std::ceil((hi - lo) / a)) + 1;
    for (int iz = 0; iz <= kz; ++iz)
      for (int iy = -kx; iy <= kx; ++iy)
        for (int ix = -kx; ix <= kx; ++ix)
          for (const auto& b : basis) {
            const Vec3 x((ix + b[0]) * a, (iy + b[1]) * a, lo + (iz + b[2]) * a);
            if (x.z() <= hi && std::hypot(x.x(), x.y()) <= rho_max) sites.push_back(x);
          }
    if (static_cast<long>(sites.size()) >= n) break;
  }
  if (static_cast<long>(sites.size()) < n) throw Error("bench: the FCC lattice does not fit");
  for (std::size_t k = sites.size(); k > 1; --k) std::swap(sites[k - 1], sites[rng.next() % k]);
  sites.resize(n);
  ParticleState st;
  for (const Vec3& x : sites) {
    st.position.push_back(x + Vec3(rng.uniform(-jitter, jitter), rng.uniform(-jitter, jitter),
                                   rng.uniform(-jitter, jitter)));
    st.velocity.emplace_back(v_std * rng.normal(), v_std * rng.normal(), v_std * rng.normal());
    st.spin.emplace_back(Vec3::Zero());
  }
  return st;
}

Window caseA(bool quick) {
  const long n = 2000;
  const SimConfig cfg = withOptions(elasticConfig(n, 0.5));
  const double v_std = 1.0;           // m/s per component
  const double tau = kSigma / v_std;  // time unit
  Engine e(cfg, jitteredFcc(cfg, 7, v_std), 0.0);
  e.advanceTo(10 * tau);  // equilibrate: about 240 collisions per particle
  return measure("(a) elastic, static, N=2000, phi=0.5", e, 10 * tau + (quick ? 20 : 100) * tau);
}

// ------------------------------------------------------------- cases (b), (c)

Window caseB(bool quick) {
  SimConfig cfg = withOptions(SimConfig{});  // defaults: N = 2175, f = 25.5 Hz, alpha = 144 deg
  cfg.pan.drive_start = 0.1;
  Engine e(cfg, makeRandomBed(cfg, 0.35, 1), 0.0);
  const double t0 = cfg.pan.drive_start + (quick ? 0.1 : 0.3);
  e.advanceTo(t0);  // settle, then the driven transient
  return measure("(b) default scene, N=2175", e, t0 + (quick ? 0.05 : 0.2));
}

Window caseC(bool quick) {
  Window w;
  const bool reset = resetPeakRss();
  const long rss0 = statusKb("VmRSS");
  {
    SimConfig cfg = withOptions(SimConfig{});
    cfg.particles = 15000;
    cfg.pan.radius = 33 * cfg.material.sigma;
    cfg.pan.drive_start = 0.1;
    Engine e(cfg, makeRandomBed(cfg, 0.35, 1), 0.0);
    e.advanceTo(cfg.pan.drive_start);  // settle
    w = measure("(c) large scene, N=15000, R=33 sigma", e,
                cfg.pan.drive_start + (quick ? 0.01 : 0.05));
  }
  w.peak_kb = statusKb("VmHWM");
  w.rss_before_kb = reset ? rss0 : -1;
  return w;
}

Window caseD(bool quick) {
  SimConfig cfg = withOptions(SimConfig{});
  cfg.pan.frequency = 8;
  cfg.pan.drive_start = 0.1;
  Engine e(cfg, makeRandomBed(cfg, 0.35, 1), 0.0);
  const double t0 = cfg.pan.drive_start + (quick ? 0.1 : 0.3);
  e.advanceTo(t0);
  return measure("(d) heap, f=8 Hz, alpha=144 deg", e, t0 + (quick ? 0.05 : 0.2));
}

// ------------------------------------------------------------------- output

std::string num(double x, int prec = 3) {
  char buf[64];
  if (!std::isfinite(x)) return "–";
  if (std::abs(x) >= std::pow(10.0, prec))
    std::snprintf(buf, sizeof buf, "%.0f", x);  // whole numbers, no exponent
  else
    std::snprintf(buf, sizeof buf, "%.*g", prec, x);
  return buf;
}
std::string mega(double x) {
  return num(x / 1e6, 3) + " M";
}
std::string hex(std::uint64_t h) {
  char buf[20];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

// One line per case for other programs (exact counts, full precision).
void printResultLine(const Window& w) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "bench-result case=%c n=%ld simulated=%.17g wall=%.17g cpu=%.17g collisions=%llu "
                "events=%llu hash=%016llx\n",
                w.name.size() > 1 ? w.name[1] : '?', w.n, w.sim, w.wall, w.cpu,
                static_cast<unsigned long long>(w.collisions()),
                static_cast<unsigned long long>(w.events()),
                static_cast<unsigned long long>(w.hash));
  std::cout << buf;
}

void printTables(const std::vector<Window>& ws) {
  std::cout << "\n### Throughput\n\n"
               "| case | N | simulated [s] | wall [s] | CPU [s] | collisions / wall s | "
               "events / wall s | events / CPU s | wall s per simulated s | stale fraction | "
               "root iterations / event | final-frame hash |\n"
               "|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
  for (const Window& w : ws) {
    const double ev = static_cast<double>(w.events());
    std::cout << "| " << w.name << " | " << w.n << " | " << num(w.sim, 4) << " | " << num(w.wall)
              << " | " << num(w.cpu) << " | " << mega(w.collisions() / w.wall) << " | "
              << mega(ev / w.wall) << " | " << mega(ev / w.cpu) << " | " << num(w.wall / w.sim)
              << " | " << num(static_cast<double>(w.counts.stale) / w.popped()) << " | "
              << num(w.root_iterations / ev) << " | `" << hex(w.hash) << "` |\n";
  }
  std::cout << "\n### Events per simulated second, by kind\n\n| case |";
  for (int k = 0; k < kEventKinds; ++k) std::cout << ' ' << eventKindName(EventKind(k)) << " |";
  std::cout << " stale pops | all (no stale) | collisions |\n|---|";
  for (int k = 0; k <= kEventKinds + 2; ++k) std::cout << "---:|";
  std::cout << '\n';
  for (const Window& w : ws) {
    std::cout << "| " << w.name << " |";
    for (int k = 0; k < kEventKinds; ++k)
      std::cout << ' ' << num(w.counts.by_kind[k] / w.sim) << " |";
    std::cout << ' ' << num(w.counts.stale / w.sim) << " | " << num(w.events() / w.sim) << " | "
              << num(w.collisions() / w.sim) << " |\n";
  }
  for (const Window& w : ws)
    if (w.peak_kb >= 0) {
      std::cout << "\n### Memory\n\n| case | peak resident (VmHWM) | RSS before the case "
                   "|\n|---|---:|---:|\n"
                << "| " << w.name << " | " << num(w.peak_kb / 1024.0) << " MB | "
                << (w.rss_before_kb >= 0 ? num(w.rss_before_kb / 1024.0) + " MB"
                                         : "(peak not reset)")
                << " |\n";
    }
}

// One throughput row of another panflow_bench's output: CPU seconds per
// collision of each case, keyed by the case letter.
struct OldRow {
  double cpu = 0, collisions = 0;
};

std::vector<std::pair<char, OldRow>> runOld(const std::string& binary, const std::string& args) {
  std::vector<std::pair<char, OldRow>> rows;
  const std::string cmd = "'" + binary + "' " + args + " 2>/dev/null";
  FILE* pipe = popen(cmd.c_str(), "r");
  if (!pipe) throw Error("bench: cannot run " + binary);
  char buf[4096];
  std::vector<std::pair<char, OldRow>> table_rows;
  while (std::fgets(buf, sizeof buf, pipe)) {
    const std::string line = buf;
    if (line.rfind("bench-result ", 0) == 0) {
      std::istringstream ss(line.substr(13));
      char name = '?';
      OldRow r;
      for (std::string kv; ss >> kv;) {
        const std::size_t eq = kv.find('=');
        if (eq == std::string::npos) continue;
        const std::string key = kv.substr(0, eq), value = kv.substr(eq + 1);
        if (key == "case" && !value.empty()) name = value[0];
        if (key == "cpu") r.cpu = std::stod(value);
        if (key == "collisions") r.collisions = std::stod(value);
      }
      rows.emplace_back(name, r);
      continue;
    }
    if (line.rfind("| (", 0) != 0) continue;
    std::vector<std::string> col;
    std::istringstream ss(line.substr(1));
    for (std::string c; std::getline(ss, c, '|');) col.push_back(trim(c));
    if (col.size() < 12) continue;  // the by-kind table has another shape
    OldRow r;
    const double wall = std::stod(col[3]);
    r.cpu = std::stod(col[4]);
    r.collisions = std::stod(col[5]) * 1e6 * wall;  // "x.yz M" per wall second
    table_rows.emplace_back(col[0][1], r);
  }
  if (rows.empty()) rows = table_rows;  // an older binary: the table's 3 digits
  const int status = pclose(pipe);
  if (status != 0 || rows.empty()) throw Error("bench: " + binary + " failed or printed no table");
  return rows;
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  std::string cases, compare;
  int repeat = 3;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    if (a == "--quick") {
      quick = true;
    } else if (a == "--case" && k + 1 < argc) {
      cases += argv[++k];
    } else if (a == "--shell" && k + 1 < argc) {
      g_engine_options.neighbour_shell = std::stod(argv[++k]);
    } else if (a == "--capacity" && k + 1 < argc) {
      g_engine_options.neighbour_capacity = std::stol(argv[++k]);
    } else if (a == "--compare" && k + 1 < argc) {
      compare = argv[++k];
    } else if (a == "--repeat" && k + 1 < argc) {
      repeat = std::max(1, std::stoi(argv[++k]));
    } else {
      std::cerr << "usage: panflow_bench [--quick] [--case a|b|c|d]... [--shell X] [--capacity K]\n"
                   "                     [--compare OLD_BINARY [--repeat R]]\n"
                   "  --quick       shorter measurement windows\n"
                   "  --case X      run only case X (a, b, c or d; repeatable; default a, b, c)\n"
                   "  --shell X     neighbour distance / sigma (engine.neighbour_shell)\n"
                   "  --capacity K  neighbours stored per particle (engine.neighbour_capacity)\n"
                   "  --compare B   alternate with the panflow_bench B, R times (default 3), and\n"
                   "                print CPU time per collision, B / this, pair by pair\n";
      return a == "--help" || a == "-h" ? 0 : 2;
    }
  }
  if (cases.empty()) cases = "abc";

  const std::time_t now = std::time(nullptr);
  char date[32];
  std::strftime(date, sizeof date, "%Y-%m-%d %H:%M UTC", std::gmtime(&now));
  std::cout << "## panflow_bench" << (quick ? " --quick" : "") << "\n\n"
            << "- date: " << date << "\n"
            << "- machine: " << sysconf(_SC_NPROCESSORS_ONLN) << " CPUs online, " << cpuModel()
            << "\n- commit: " << gitCommit() << "\n- load average at start: " << loadAverage()
            << " (shared machine: compare within one run)\n"
            << "- single thread; wall and process-CPU time; events exclude stale pops (counted "
               "apart)\n"
            << std::flush;

  auto runCase = [&](char c) {
    std::cerr << "running case (" << c << ") ..." << std::endl;
    if (c == 'a') return caseA(quick);
    if (c == 'b') return caseB(quick);
    if (c == 'c') return caseC(quick);
    if (c == 'd') return caseD(quick);
    throw Error(std::string("unknown case ") + c);
  };
  std::vector<Window> ws;
  try {
    if (!compare.empty()) {
      // Alternate old and new, case by case, and pair the runs.
      std::cout
          << "- compared with: " << compare << ", " << repeat << " alternating pairs per case\n\n"
          << "| case | pair | old CPU s / M collisions | new CPU s / M collisions | old / new |\n"
          << "|---|---:|---:|---:|---:|\n";
      for (char c : cases) {
        std::vector<double> ratios;
        for (int r = 0; r < repeat; ++r) {
          const auto old = runOld(compare, std::string(quick ? "--quick " : "") + "--case " + c);
          const Window w = runCase(c);
          const double old_cost = old.front().second.cpu / old.front().second.collisions * 1e6;
          const double new_cost = w.cpu / static_cast<double>(w.collisions()) * 1e6;
          ratios.push_back(old_cost / new_cost);
          std::cout << "| " << w.name << " | " << r + 1 << " | " << num(old_cost) << " | "
                    << num(new_cost) << " | " << num(old_cost / new_cost) << " |\n"
                    << std::flush;
          ws.push_back(w);
        }
        std::sort(ratios.begin(), ratios.end());
        std::cout << "| " << c << ": median ratio | | | | **" << num(ratios[ratios.size() / 2])
                  << "** |\n";
      }
    } else {
      for (char c : cases) ws.push_back(runCase(c));
    }
  } catch (const std::exception& ex) {
    std::cerr << "panflow_bench: " << ex.what() << '\n';
    return 1;
  }
  std::cout << '\n';
  for (const Window& w : ws) printResultLine(w);
  printTables(ws);
  return 0;
}

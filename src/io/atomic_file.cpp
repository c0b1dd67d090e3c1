#include "panflow/io/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/random.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <random>
#include <set>
#include <sstream>
#include <streambuf>
#include <system_error>
#include <vector>

#include "panflow/core/error.hpp"

namespace panflow::io {

namespace {

// ---- signal-safe registry of temp paths -------------------------------------
// Slot states: 0 free, 1 being filled, 2 live. The handler only reads live
// slots; the path bytes are written before the release store of 2.
static_assert(std::atomic<int>::is_always_lock_free, "registry needs lock-free atomics");

struct Slot {
  std::atomic<int> state{0};
  char path[kMaxTempPathLength];
};
Slot g_slots[kMaxTempFiles];  // constant-initialized: usable before main and from handlers

int registerTemp(const std::string& path) noexcept {
  if (path.size() + 1 > kMaxTempPathLength) return -1;
  for (int i = 0; i < kMaxTempFiles; ++i) {
    int expected = 0;
    if (g_slots[i].state.compare_exchange_strong(expected, 1, std::memory_order_acq_rel)) {
      std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
      g_slots[i].state.store(2, std::memory_order_release);
      return i;
    }
  }
  return -1;
}

void unregisterTemp(int slot) noexcept {
  if (slot >= 0) g_slots[slot].state.store(0, std::memory_order_release);
}

// ---- live final paths (normal code only), to catch two writers of one file --
std::mutex g_live_mutex;
std::set<std::string> g_live_paths;

std::string errText(int err) {
  return std::error_code(err, std::system_category()).message();
}

// Eight hex digits from the kernel's random source (a clock-seeded generator
// if that fails): the part of a temp name nobody can predict.
std::string randomSuffix() {
  std::uint32_t r = 0;
  if (::getrandom(&r, sizeof r, GRND_NONBLOCK) != static_cast<ssize_t>(sizeof r)) {
    static std::mt19937 fallback(static_cast<std::uint32_t>(
        std::chrono::steady_clock::now().time_since_epoch().count() ^ ::getpid()));
    r = fallback();
  }
  char b[16];
  std::snprintf(b, sizeof b, "%08x", r);
  return b;
}

bool writeAll(int fd, const char* p, std::size_t n, int& err) {
  while (n > 0) {
    ssize_t w = ::write(fd, p, n);
    if (w < 0) {
      if (errno == EINTR) continue;
      err = errno;
      return false;
    }
    p += w;
    n -= static_cast<std::size_t>(w);
  }
  return true;
}

// The pid of a temp name "<name>.tmp.<pid>.<8 hex digits>" (AtomicFile), or 0
// for any other name.
pid_t tempFileOwner(const std::string& name) {
  constexpr std::size_t kRandomDigits = 8;
  if (name.size() < kRandomDigits + 1) return 0;
  const std::size_t dot = name.size() - kRandomDigits - 1;
  if (name[dot] != '.') return 0;
  for (std::size_t i = dot + 1; i < name.size(); ++i)
    if (!std::isxdigit(static_cast<unsigned char>(name[i])) ||
        std::isupper(static_cast<unsigned char>(name[i])))
      return 0;
  const std::size_t tmp = name.rfind(".tmp.", dot);
  if (tmp == std::string::npos || tmp == 0) return 0;
  const std::string digits = name.substr(tmp + 5, dot - tmp - 5);
  if (digits.empty() || digits.size() > 9 || digits[0] == '0') return 0;
  long pid = 0;
  for (char c : digits) {
    if (c < '0' || c > '9') return 0;
    pid = pid * 10 + (c - '0');
  }
  return static_cast<pid_t>(pid);
}

// When process `pid` started, in seconds since the epoch (from /proc), or a
// negative number if unknown.
double processStartTime(pid_t pid) {
  std::ifstream stat("/proc/" + std::to_string(pid) + "/stat");
  std::string text;
  std::getline(stat, text);
  // Field 2 (the command) is in parentheses and may hold spaces: count from
  // the last ')'. starttime is field 22, in clock ticks after boot.
  const std::size_t paren = text.rfind(')');
  if (paren == std::string::npos) return -1;
  std::istringstream rest(text.substr(paren + 1));
  std::string field;
  for (int i = 3; i <= 22 && rest >> field; ++i)
    if (i == 22) {
      std::ifstream sys("/proc/stat");
      for (std::string key; sys >> key;)
        if (key == "btime") {
          double boot = 0;
          sys >> boot;
          const long ticks = ::sysconf(_SC_CLK_TCK);
          return ticks > 0 ? boot + std::stod(field) / static_cast<double>(ticks) : -1;
        }
    }
  return -1;
}

// Whether the temp file `path`, named with `pid`, may still be written by a
// live run: the process exists and started before the file was last written
// (a process that started later only reuses the number of a dead one).
bool mayBeLiveTemp(const std::string& path, pid_t pid) {
  if (pid == ::getpid()) return true;
  if (::kill(pid, 0) != 0 && errno == ESRCH) return false;
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) return true;
  const double start = processStartTime(pid);
  if (start < 0) return true;  // cannot tell: keep it
  const double written = static_cast<double>(st.st_mtim.tv_sec) + st.st_mtim.tv_nsec * 1e-9;
  // btime is whole seconds: allow for its rounding.
  return written + 1.0 >= start;
}

}  // namespace

// Buffered streambuf over a POSIX fd: std::ofstream cannot be fsync'ed.
class AtomicFile::Buf : public std::streambuf {
 public:
  explicit Buf(int file) : fd(file), data_(kSize) {
    setp(data_.data(), data_.data() + data_.size());
  }

  bool flushBuffer() {
    if (err != 0) return false;
    std::size_t n = static_cast<std::size_t>(pptr() - pbase());
    setp(data_.data(), data_.data() + data_.size());
    return writeAll(fd, data_.data(), n, err);
  }

  bool put(const char* s, std::size_t n) {
    if (err != 0) return false;
    std::size_t room = static_cast<std::size_t>(epptr() - pptr());
    if (n <= room) {
      std::memcpy(pptr(), s, n);
      pbump(static_cast<int>(n));
      return true;
    }
    if (!flushBuffer()) return false;
    if (n >= kSize) return writeAll(fd, s, n, err);  // large block: skip the copy
    std::memcpy(pptr(), s, n);
    pbump(static_cast<int>(n));
    return true;
  }

  int fd;
  int err = 0;  // first errno seen; later writes are refused

 protected:
  int_type overflow(int_type ch) override {
    if (!flushBuffer()) return traits_type::eof();
    if (!traits_type::eq_int_type(ch, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(ch);
      pbump(1);
    }
    return traits_type::not_eof(ch);
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    return put(s, static_cast<std::size_t>(n)) ? n : 0;
  }
  int sync() override { return flushBuffer() ? 0 : -1; }

 private:
  static constexpr std::size_t kSize = 1 << 16;
  std::vector<char> data_;
};

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  if (path_.empty()) throw Error("cannot create output file: empty path");
  {
    std::lock_guard lock(g_live_mutex);
    if (!g_live_paths.insert(path_).second)
      throw Error("cannot create " + path_ + ": another output to the same file is already open");
  }
  auto release = [this] {
    std::lock_guard lock(g_live_mutex);
    g_live_paths.erase(path_);
  };
  // The final name must not be a symbolic link: rename would replace the link
  // (harmless), but a link there means someone else arranged this folder.
  struct stat st {};
  if (::lstat(path_.c_str(), &st) == 0 && S_ISLNK(st.st_mode)) {
    release();
    throw Error("cannot write " + path_ +
                ": it is a symbolic link; panflow does not write through "
                "links (remove it, or choose another output folder)");
  }
  // A fresh name with a random part, created exclusively and never through a
  // symlink, so a link planted for a predictable name cannot redirect it.
  int fd = -1;
  int e = 0;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    temp_path_ = path_ + ".tmp." + std::to_string(::getpid()) + "." + randomSuffix();
    fd = ::open(temp_path_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
    e = errno;
    if (fd < 0 && e != EEXIST) break;
  }
  if (fd < 0) {
    release();
    throw Error("cannot create " + temp_path_ + " (temporary file for " + path_ +
                "): " + errText(e));
  }
  buf_ = std::make_unique<Buf>(fd);
  os_ = std::make_unique<std::ostream>(buf_.get());
  // Absolute, so a later chdir does not make the handler miss the file.
  std::string reg = temp_path_;
  std::error_code ec;
  auto abs = std::filesystem::absolute(temp_path_, ec);
  if (!ec) reg = abs.string();
  slot_ = registerTemp(reg);
}

AtomicFile::~AtomicFile() {
  if (buf_ && buf_->fd >= 0) ::close(buf_->fd);
  if (!committed_) ::unlink(temp_path_.c_str());
  unregisterTemp(slot_);
  if (!committed_) {
    std::lock_guard lock(g_live_mutex);
    g_live_paths.erase(path_);
  }
}

void AtomicFile::fail(const char* what, int err) const {
  std::string msg = std::string(what) + " " + path_ + " (temporary file " + temp_path_ + ")";
  if (err != 0) msg += ": " + errText(err);
  throw Error(msg);
}

void AtomicFile::write(const void* data, std::size_t size) {
  if (committed_) throw Error("write to " + path_ + " after commit()");
  if (!buf_->put(static_cast<const char*>(data), size)) fail("cannot write", buf_->err);
}

std::ostream& AtomicFile::stream() {
  return *os_;
}

void AtomicFile::reserve(std::size_t bytes) {
  if (buf_ && buf_->fd >= 0 && bytes > 0)
    (void)::fallocate(buf_->fd, FALLOC_FL_KEEP_SIZE, 0, static_cast<off_t>(bytes));
}

void AtomicFile::commit() {
  if (committed_) throw Error("commit() of " + path_ + " called twice");
  if (!buf_->flushBuffer()) fail("cannot write", buf_->err);
  if (os_->bad()) fail("stream error while writing", 0);
  while (::fsync(buf_->fd) != 0) {
    if (errno != EINTR) fail("cannot sync", errno);
  }
  int fd = buf_->fd;
  buf_->fd = -1;  // never retry close (the fd may already be reused)
  if (::close(fd) != 0) fail("cannot close", errno);
  if (::rename(temp_path_.c_str(), path_.c_str()) != 0) fail("cannot rename to", errno);
  committed_ = true;
  unregisterTemp(slot_);
  slot_ = -1;
  {
    std::lock_guard lock(g_live_mutex);
    g_live_paths.erase(path_);
  }
  // Make the rename itself durable. Best effort: the file is already complete,
  // and some file systems refuse fsync on directories.
  std::filesystem::path dir = std::filesystem::path(path_).parent_path();
  if (dir.empty()) dir = ".";
  int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

void writeFileAtomic(const std::string& path, const std::string& contents) {
  AtomicFile f(path);
  f.write(contents);
  f.commit();
}

void claimOutputFolder(const std::string& dir, const std::vector<std::string>& outputs) {
  namespace fs = std::filesystem;
  const fs::path folder = dir.empty() ? fs::path(".") : fs::path(dir);
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw Error("cannot create output folder " + folder.string() + ": " + ec.message());
  if (!fs::is_directory(folder))
    throw InputError("output folder " + folder.string() + " is not a folder");
  const fs::path marker = folder / kOutputMarker;
  if (fs::is_regular_file(fs::symlink_status(marker))) {
    removeStaleTempFiles(folder.string());
    return;
  }
  std::string taken;
  for (const std::string& name : outputs)
    if (fs::exists(fs::symlink_status(folder / name))) taken += (taken.empty() ? "" : ", ") + name;
  if (!taken.empty()) {
    // An output folder of an earlier panflow version: its summary says so.
    std::ifstream summary(folder / "summary.toml");
    std::string first;
    std::getline(summary, first);
    if (first.rfind("# panflow run summary", 0) != 0)
      throw InputError("output folder " + folder.string() + " holds " + taken +
                       ", which panflow did not write (the folder has no " + kOutputMarker +
                       " marker); panflow never replaces other files: choose a new or empty folder "
                       "with --out, or move them away");
  }
  writeFileAtomic(marker.string(),
                  "This folder holds panflow outputs; a new run replaces them one by one as each "
                  "new file is complete.\n");
  removeStaleTempFiles(folder.string());
}

std::vector<std::string> removeStaleTempFiles(const std::string& dir) {
  namespace fs = std::filesystem;
  std::vector<std::string> removed;
  std::error_code ec;
  for (fs::directory_iterator it(dir.empty() ? "." : dir, ec), end; !ec && it != end;
       it.increment(ec)) {
    const std::string name = it->path().filename().string();
    const pid_t pid = tempFileOwner(name);
    if (pid <= 0) continue;
    std::error_code status_ec;
    if (!fs::is_regular_file(it->symlink_status(status_ec)) || status_ec) continue;
    const std::string path = it->path().string();
    if (mayBeLiveTemp(path, pid)) continue;
    if (::unlink(path.c_str()) == 0) removed.push_back(name);
  }
  return removed;
}

void removeAllTempFiles() noexcept {
  // Only atomics and unlink(): both async-signal-safe. Slots stay registered;
  // the owning AtomicFile unregisters itself as usual.
  for (auto& s : g_slots) {
    if (s.state.load(std::memory_order_acquire) == 2) ::unlink(s.path);
  }
}

int registeredTempFileCount() noexcept {
  int n = 0;
  for (auto& s : g_slots) n += s.state.load(std::memory_order_acquire) == 2 ? 1 : 0;
  return n;
}

}  // namespace panflow::io

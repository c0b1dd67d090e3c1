// Atomic output files. Standard: a failed or interrupted run never leaves a
// file that looks complete. Everything is written to a fresh temp file
// "<path>.tmp.<pid>.<random>" (created with O_CREAT | O_EXCL | O_NOFOLLOW, so
// a link planted in a shared folder cannot redirect it) and renamed onto
// <path> only by commit(), after flush + fsync; an AtomicFile destroyed
// without commit() (exception, early return) removes its temp file.
// POSIX only (rename is atomic within one file system, and the temp file sits
// next to the final one, so it is on the same file system).
#pragma once

#include <cstddef>
#include <memory>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace panflow::io {

class AtomicFile {
 public:
  // Creates "<path>.tmp.<pid>.<random>" exclusively. Throws panflow::Error
  // naming the path and the system error if it cannot be created, if <path>
  // is a symbolic link, or if this process already has a live AtomicFile for
  // the same path.
  explicit AtomicFile(std::string path);
  ~AtomicFile();  // without commit(): closes and removes the temp file
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  // Raw bytes (binary and text are the same on POSIX). Throws panflow::Error
  // at once on a write error (e.g. disk full), so a long run stops early
  // instead of failing only at commit().
  void write(const void* data, std::size_t size);
  void write(std::string_view text) { write(text.data(), text.size()); }

  // Reserves disk space for the first `bytes` bytes (fallocate, keeping the
  // size), so that a later write of up to that size does not fail on a full
  // disk. Best effort: file systems without fallocate reserve nothing.
  void reserve(std::size_t bytes);

  // Formatted output into the same buffer. Stream errors cannot throw through
  // iostreams; they are remembered and reported by commit().
  std::ostream& stream();

  // Flushes, fsyncs, closes and renames onto path(), then fsyncs the
  // directory. Throws panflow::Error (path + strerror) on any failure, in
  // which case the final path is untouched and the temp file is removed by
  // the destructor. Calling it twice, or writing after it, throws.
  void commit();

  const std::string& path() const { return path_; }
  const std::string& tempPath() const { return temp_path_; }
  bool committed() const { return committed_; }

 private:
  class Buf;
  void fail(const char* what, int err) const;  // throws

  std::string path_;
  std::string temp_path_;
  std::unique_ptr<Buf> buf_;
  std::unique_ptr<std::ostream> os_;
  int slot_ = -1;  // temp-file registry slot, -1 if not registered
  bool committed_ = false;
};

// Writes `contents` to `path` via an AtomicFile (all or nothing).
void writeFileAtomic(const std::string& path, const std::string& contents);

// Output folders. panflow never deletes a file it did not write and replaces
// a file only in a folder it marked as its own: claimOutputFolder() creates
// `dir` if needed and writes the marker file kOutputMarker into it. A folder
// without the marker that already holds one of `outputs` (files of these
// names would be replaced) is refused with an InputError naming the folder
// and the files; a folder of an earlier panflow version (a summary.toml
// written by panflow) counts as marked. Earlier outputs are never removed up
// front: each is replaced when the new one is complete (rename).
// Once the folder is panflow's, the temp files an earlier run left behind when
// it was killed (SIGKILL, power loss) are removed: removeStaleTempFiles().
inline constexpr const char* kOutputMarker = ".panflow-output";
void claimOutputFolder(const std::string& dir, const std::vector<std::string>& outputs);

// Removes from `dir` the regular files named like AtomicFile's temp files,
// "<name>.tmp.<pid>.<8 lowercase hex digits>", whose process is gone: no
// process has that pid, or the one that has it started after the file was
// last written (the pid was reused). This process's own temp files and those
// of any live writer are kept, and so is every file of another name. Returns
// the names removed. Call it only on a folder panflow owns (kOutputMarker).
std::vector<std::string> removeStaleTempFiles(const std::string& dir);

// Temp-file registry for Ctrl-C cleanup. Every live AtomicFile registers its
// (absolute) temp path in a fixed table of kMaxTempFiles slots of
// kMaxTempPathLength bytes (no allocation, lock-free atomics), and
// removeAllTempFiles() unlink()s every registered path, so it is safe to call
// from a SIGINT/SIGTERM handler (then _exit). A file that finds no free slot,
// or whose absolute temp path is too long, is still written and still cleaned
// up by its destructor, only not by removeAllTempFiles().
inline constexpr int kMaxTempFiles = 64;
inline constexpr std::size_t kMaxTempPathLength = 4096;  // including the NUL

// Async-signal-safe. Removes the temp files of all live AtomicFiles; the
// objects stay usable but their commit() will then fail (file gone).
void removeAllTempFiles() noexcept;

// Number of registered temp files (for tests and diagnostics).
int registeredTempFileCount() noexcept;

}  // namespace panflow::io

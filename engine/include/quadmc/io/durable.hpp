#pragma once
// Durable file operations for the results files: a file is renamed into place only after it was
// closed and fsynced, and the directory is fsynced after every rename or removal, so a crash or
// power loss leaves either the old state or the new one. Plus the lock that keeps two runs off
// one output. Each rename and removal is a fault point (fault.hpp) for the tests.

#include <filesystem>
#include <stdexcept>
#include <string>

namespace quadmc::io {

// An operating-system error on a results file (errno named in the message).
struct IoError : std::runtime_error {
  IoError(const std::string& what, int errnum);
  int errnum;
};

// fsync of a file (`p` read-only opened) or of a directory.
void fsync_file(const std::filesystem::path& p);
void fsync_dir(const std::filesystem::path& dir);
// fsync(from); rename(from, to); fsync(directory of to).
void durable_rename(const std::filesystem::path& from, const std::filesystem::path& to);
// Removes a file or a directory tree (if present), then fsyncs the parent directory.
void durable_remove(const std::filesystem::path& p);

// An exclusive lock on `target` (NAME.h5): the file NAME.h5.lock, flock()ed for the lifetime of
// this object and holding "pid P on host H since T". Acquiring fails with LockHeld naming the
// holder. The lock file is removed when released.
struct LockHeld : std::runtime_error {
  using std::runtime_error::runtime_error;
};
class OutputLock {
 public:
  explicit OutputLock(const std::filesystem::path& target);
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;
  OutputLock(OutputLock&& o) noexcept : path_(std::move(o.path_)), fd_(o.fd_) { o.fd_ = -1; }
  ~OutputLock();
  static std::filesystem::path lock_path(const std::filesystem::path& target);
  // Who holds the lock on `target` now ("" when nobody does).
  static std::string holder(const std::filesystem::path& target);

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

}  // namespace quadmc::io

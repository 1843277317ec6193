#include "quadmc/io/durable.hpp"

#include "quadmc/io/fault.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <iostream>

namespace quadmc::io {
namespace fs = std::filesystem;
namespace {

void fsync_fd_of(const fs::path& p, int flags, const char* what) {
  const int fd = ::open(p.c_str(), flags | O_CLOEXEC);
  if (fd < 0)
    throw IoError(std::string("cannot open ") + what + " " + p.string() + " to sync", errno);
  const int rc = ::fsync(fd);
  const int e = errno;
  ::close(fd);
  if (rc != 0) throw IoError(std::string("fsync of ") + what + " " + p.string() + " failed", e);
}

fs::path parent_of(const fs::path& p) {
  const auto d = p.parent_path();
  return d.empty() ? fs::path(".") : d;
}

// The holder writes its name just after it locks: give it a moment (up to 0.5 s) to do so.
std::string read_holder(int fd) {
  for (int attempt = 0; attempt < 100; ++attempt) {
    char buf[256] = {};
    const auto n = ::pread(fd, buf, sizeof buf - 1, 0);
    std::string s(buf, n > 0 ? static_cast<std::size_t>(n) : 0);
    if (!s.empty() && s.back() == '\n') {
      s.pop_back();
      return s;
    }
    ::usleep(5000);
  }
  return "a process that has not written its name";
}

}  // namespace

IoError::IoError(const std::string& what, int e)
    : std::runtime_error(what + ": " + std::strerror(e)), errnum(e) {}

void fsync_file(const fs::path& p) {
  fsync_fd_of(p, O_RDONLY, "file");
}

void fsync_dir(const fs::path& dir) {
  fsync_fd_of(dir, O_RDONLY | O_DIRECTORY, "directory");
}

void durable_rename(const fs::path& from, const fs::path& to) {
  fsync_file(from);
  fault::point(("before rename to " + to.filename().string()).c_str());
  if (std::rename(from.c_str(), to.c_str()) != 0)
    throw IoError("cannot rename " + from.string() + " to " + to.string(), errno);
  fsync_dir(parent_of(to));
  fault::point(("after rename to " + to.filename().string()).c_str());
}

void durable_remove(const fs::path& p) {
  std::error_code ec;
  if (!fs::exists(fs::symlink_status(p, ec))) return;
  fault::point(("before removing " + p.filename().string()).c_str());
  fs::remove_all(p, ec);
  if (ec) throw IoError("cannot remove " + p.string(), ec.value());
  fsync_dir(parent_of(p));
}

fs::path OutputLock::lock_path(const fs::path& target) {
  return fs::path(target.string() + ".lock");
}

OutputLock::OutputLock(const fs::path& target) : path_(lock_path(target)) {
  // Retry when the lock file we locked was removed (and perhaps recreated) by the previous
  // holder between our open and our flock: only the file currently at the path counts.
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw IoError("cannot create the lock file " + path_.string(), errno);
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int e = errno;
      const std::string who = read_holder(fd);
      ::close(fd);
      if (e == EWOULDBLOCK)
        throw LockHeld(target.string() + " is being written by another quadmc run (" + who +
                       "; lock " + path_.string() +
                       "): wait for it to finish, or choose another -o");
      throw IoError("cannot lock " + path_.string(), e);
    }
    struct stat by_fd {
    }, by_path{};
    if (::fstat(fd, &by_fd) != 0 || ::stat(path_.c_str(), &by_path) != 0 ||
        by_fd.st_ino != by_path.st_ino || by_fd.st_dev != by_path.st_dev) {
      ::close(fd);
      continue;
    }
    char host[256] = {};
    ::gethostname(host, sizeof host - 1);
    const auto now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
    std::tm tm{};
    gmtime_r(&now, &tm);
    char when[32];
    std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", &tm);
    const std::string who =
        "pid " + std::to_string(::getpid()) + " on host " + host + " since " + when + "\n";
    if (::ftruncate(fd, 0) != 0 ||
        ::pwrite(fd, who.data(), who.size(), 0) != static_cast<ssize_t>(who.size())) {
      const int e = errno;
      ::close(fd);
      throw IoError("cannot write the lock file " + path_.string(), e);
    }
    fd_ = fd;
    return;
  }
  throw std::runtime_error("cannot lock " + path_.string() + ": it keeps being replaced");
}

OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());  // while still locked: a waiting process then retries (see above)
  ::close(fd_);
}

std::string OutputLock::holder(const fs::path& target) {
  const int fd = ::open(lock_path(target).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return "";
  std::string who;
  if (::flock(fd, LOCK_SH | LOCK_NB) != 0) who = read_holder(fd);
  ::close(fd);
  return who;
}

}  // namespace quadmc::io

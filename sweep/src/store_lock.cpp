#include <rocksweep/sweep/store.hpp>
#include <rocksweep/sweep/store_lock.hpp>

#include <cerrno>
#include <cstring>
#include <string>

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

namespace rocksweep::sweep {
namespace {

std::string readHolder(int fd) {
  char buf[512] = {};
  const ssize_t n = pread(fd, buf, sizeof buf - 1, 0);
  std::string s = n > 0 ? std::string(buf, static_cast<std::size_t>(n)) : std::string("an unknown process");
  while (!s.empty() && (s.back() == '\n' || s.back() == ' ')) s.pop_back();
  return s;
}

}  // namespace

std::filesystem::path StoreLock::lockPath(const std::filesystem::path& store_path) {
  return std::filesystem::path(store_path.string() + "-lock");
}

StoreLock::StoreLock(const std::filesystem::path& store_path) {
  const auto path = lockPath(store_path);
  fd_ = ::open(path.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (fd_ < 0) throw std::runtime_error("cannot open lock file " + path.string() + ": " + std::strerror(errno));
  if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const std::string who = readHolder(fd_);
    ::close(fd_);
    fd_ = -1;
    throw StoreBusy("store " + store_path.string() + " is in use by another rocksweep run (" + who +
                    "); wait for it to finish or stop it, then run again");
  }
  char host[256] = {};
  gethostname(host, sizeof host - 1);
  const std::string who = "pid " + std::to_string(getpid()) + " on " + host + " since " + utcNow() + "\n";
  if (ftruncate(fd_, 0) != 0 || pwrite(fd_, who.data(), who.size(), 0) != static_cast<ssize_t>(who.size())) {
    // The lock itself is held; only the courtesy text is missing.
  }
}

StoreLock::~StoreLock() {
  if (fd_ >= 0) {
    // Leave the file (unlinking would race with a process that just opened it); drop the lock.
    flock(fd_, LOCK_UN);
    ::close(fd_);
  }
}

std::optional<std::string> StoreLock::holder(const std::filesystem::path& store_path) {
  const int fd = ::open(lockPath(store_path).c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return std::nullopt;
  std::optional<std::string> out;
  if (flock(fd, LOCK_SH | LOCK_NB) != 0)
    out = readHolder(fd);
  else
    flock(fd, LOCK_UN);
  ::close(fd);
  return out;
}

}  // namespace rocksweep::sweep

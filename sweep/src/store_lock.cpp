#include <rocksweep/sweep/store.hpp>
#include <rocksweep/sweep/store_lock.hpp>

#include <cerrno>
#include <cstring>
#include <string>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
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

StoreLock::StoreLock(const std::filesystem::path& store_path) : path_(lockPath(store_path)) {
  for (;;) {
    fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd_ < 0) throw std::runtime_error("cannot open lock file " + path_.string() + ": " + std::strerror(errno));
    if (flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      const std::string who = readHolder(fd_);
      ::close(fd_);
      fd_ = -1;
      throw StoreBusy("store " + store_path.string() + " is in use by another rocksweep run (" + who +
                      "); wait for it to finish or stop it, then run again");
    }
    // A holder that let go between our open and flock removed the file we locked: a lock on a
    // removed file guards nothing, so lock the file now at the path instead.
    struct stat locked = {};
    struct stat named = {};
    if (fstat(fd_, &locked) == 0 && ::stat(path_.c_str(), &named) == 0 && locked.st_dev == named.st_dev &&
        locked.st_ino == named.st_ino)
      break;
    ::close(fd_);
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
    // Removed while still locked: a process that opened it meanwhile finds, once it has the lock,
    // that the path no longer names its file, and retries (the constructor's check).
    ::unlink(path_.c_str());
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

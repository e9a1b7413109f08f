#pragma once
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

namespace rocksweep::sweep {

// Exclusive advisory lock (flock) on "<store>-lock", held for the whole of a `run`. The kernel
// drops it when the process dies, even by SIGKILL, so a killed run never leaves a stale lock.
// The file holds "pid host started_at" of the holder for the refusal message and `status`; the
// holder removes it when it lets go, so a finished run leaves only the store (a killed run leaves
// the file, unlocked: the next run takes it over).
// flock is per host: keep stores on a local disk (not NFS), as SQLite itself requires.
class StoreLock {
 public:
  // Throws StoreBusy when another process holds the lock.
  explicit StoreLock(const std::filesystem::path& store_path);
  ~StoreLock();
  StoreLock(const StoreLock&) = delete;
  StoreLock& operator=(const StoreLock&) = delete;

  static std::filesystem::path lockPath(const std::filesystem::path& store_path);
  // "pid 123 on host since T" when a run holds the store, std::nullopt otherwise. Creates nothing.
  static std::optional<std::string> holder(const std::filesystem::path& store_path);

 private:
  std::filesystem::path path_;
  int fd_ = -1;
};

class StoreBusy : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace rocksweep::sweep

#pragma once
#include <filesystem>
#include <optional>
#include <string>

namespace rocksweep::sweep {

// A store must sit on a node-local file system: SQLite's WAL needs shared memory between its
// connections and POSIX locks that work, and the store lock is a flock; on NFS, Lustre, GPFS,
// CIFS and the like these are missing, emulated per client or silently ignored, so two writers
// on two nodes can both "hold" the store and corrupt it (sweep/STORE.md, "Shared file systems").
struct FilesystemKind {
  std::string name;         // "nfs", "lustre", "gpfs", ... or "fuse"
  unsigned long magic = 0;  // statfs f_type
  bool network = false;     // a known network/cluster file system: refused for writing
};

// The kind of file system `f_type` (statfs) names, if it is one a store must not be written on
// (network = true) or one that may be (FUSE: sshfs, GlusterFS, but also local overlays; network =
// false, a warning). std::nullopt for everything else (ext4, xfs, btrfs, tmpfs, ...).
std::optional<FilesystemKind> classifyFilesystem(unsigned long f_type);

// classifyFilesystem of the directory that holds (or will hold) `path`: statfs on the nearest
// existing ancestor. std::nullopt when statfs fails or the file system is an ordinary one.
std::optional<FilesystemKind> storeFilesystem(const std::filesystem::path& path);

// Throws common::InputError(`option`) when `path` is on a network file system and `allow` is
// false; returns a warning line for FUSE (or for a network FS allowed by the override), else "".
std::string checkStoreFilesystem(const std::filesystem::path& path, bool allow, const std::string& option);

}  // namespace rocksweep::sweep

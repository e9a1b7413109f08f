#include <rocksweep/sweep/network_fs.hpp>

#include <rocksweep/common/input_error.hpp>

#include <array>
#include <cstdio>

#include <sys/vfs.h>

namespace rocksweep::sweep {
namespace {

struct Known {
  unsigned long magic;
  const char* name;
  bool network;
};
// statfs(2) f_type values (linux/magic.h and each file system's own headers).
constexpr std::array<Known, 16> kKnown{{
    {0x6969, "nfs", true},
    {0x517B, "smb", true},
    {0xFF534D42, "cifs", true},
    {0xFE534D42, "smb2", true},
    {0x0BD00BD0, "lustre", true},
    {0x47504653, "gpfs", true},
    {0x5346414F, "afs", true},
    {0x6B414653, "kafs", true},
    {0x00C36400, "ceph", true},
    {0x19830326, "beegfs", true},
    {0xAAD7AAEA, "panfs", true},
    {0x73757245, "coda", true},
    {0x7461636F, "ocfs2", true},
    {0x01161970, "gfs2", true},
    {0x013111A8, "ibrix", true},
    {0x65735546, "fuse", false},
}};

std::string hex(unsigned long v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "0x%lX", v);
  return buf;
}

}  // namespace

std::optional<FilesystemKind> classifyFilesystem(unsigned long f_type) {
  for (const auto& k : kKnown)
    if (k.magic == (f_type & 0xFFFFFFFFUL)) return FilesystemKind{k.name, k.magic, k.network};
  return std::nullopt;
}

std::optional<FilesystemKind> storeFilesystem(const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::path dir = std::filesystem::absolute(path, ec);
  if (ec) return std::nullopt;
  // The store file may not exist yet (nor its directory): ask about the nearest ancestor that does.
  while (!dir.empty() && !std::filesystem::is_directory(dir, ec)) {
    if (dir == dir.parent_path()) return std::nullopt;
    dir = dir.parent_path();
  }
  struct statfs fs {};
  if (statfs(dir.c_str(), &fs) != 0) return std::nullopt;
  return classifyFilesystem(static_cast<unsigned long>(fs.f_type));
}

std::string checkStoreFilesystem(const std::filesystem::path& path, bool allow, const std::string& option) {
  const auto kind = storeFilesystem(path);
  if (!kind) return "";
  const std::string what =
      "store " + path.string() + " is on a " + kind->name + " file system (statfs f_type " + hex(kind->magic) + ")";
  if (kind->network && !allow)
    throw common::InputError(option,
                             what +
                                 ": SQLite's locking and the store lock are not reliable there, so a store on it can be "
                                 "corrupted. Put the store on a node-local disk (e.g. $TMPDIR) and copy it back when the run "
                                 "ends, or run shards (`run --shard K/N`) on local disks and `rocksweep merge` them "
                                 "(sweep/README.md, Slurm). --allow-network-fs writes there anyway");
  return "rocksweep: warning: " + what +
         (kind->network ? "; writing there anyway (--allow-network-fs)"
                        : "; if it is a network file system (sshfs, GlusterFS, ...) the store is not "
                          "safe there: use a node-local disk") +
         "\n";
}

}  // namespace rocksweep::sweep

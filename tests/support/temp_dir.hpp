#pragma once
// A fresh directory per test, unique across processes and threads (tests run under ctest -j),
// removed with everything in it at the end of the test.
#include <filesystem>
#include <string>

namespace rocksweep::testing {

class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace rocksweep::testing

// libFuzzer harness: the read paths of a store file (`rocksweep check`, `status`, and the results
// reader behind `charts`/`predict`) on fuzzed SQLite file bytes. Seed: a small real store
// (fuzz/corpus/store/, 512-byte pages so mutations reach every table).
// A damaged store must be refused with a message (any std::exception: the CLI prints it and exits
// 1) or reported by check; a crash, sanitizer report, hang or OOM is a finding.
#include "fuzz_common.hpp"

#include <rocksweep/sweep/store_contents.hpp>
#include <rocksweep/sweep/status.hpp>
#include <rocksweep/sweep/store_check.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>

#include <unistd.h>

namespace {

void removeStore(const std::filesystem::path& db) {
  std::error_code ec;
  for (const char* suffix : {"", "-wal", "-shm", "-journal", "-lock"}) std::filesystem::remove(db.string() + suffix, ec);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rocksweep;
  static const auto db = std::filesystem::temp_directory_path() / ("rocksweep-fuzz-store-" + std::to_string(getpid()) + ".db");
  removeStore(db);
  {
    std::ofstream out(db, std::ios::binary);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try {
    const auto report = sweep::checkStore(db);
    (void)sweep::formatCheck(report);
  } catch (const std::exception&) {
    // Refused with a message.
  }
  try {
    const auto status = sweep::storeStatus(db);
    (void)sweep::formatStatus(status);
  } catch (const std::exception&) {
  }
  try {
    (void)sweep::readFinishedJobs(db);
  } catch (const std::exception&) {
  }
  removeStore(db);
  return 0;
}

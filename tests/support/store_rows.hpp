#pragma once
// Reading a store from a test, outside rocksweep (the store's schema: sweep/STORE.md).
#include <filesystem>
#include <string>
#include <vector>

namespace rocksweep::testing {

// Every job as "job_id state result_json" (result_json "-" when absent), by job id. Opens
// read-write: a read-only connection cannot recover a hot WAL right after a SIGKILL.
std::vector<std::string> storeRows(const std::filesystem::path& db);
// "job_id result_json" of every done job, by job id.
std::vector<std::string> doneResults(const std::filesystem::path& db);
long long countRows(const std::filesystem::path& db, const std::string& sql);
// countRows, or -1 when the store is missing or has no such table yet (polling a starting run).
long long tryCountRows(const std::filesystem::path& db, const std::string& sql);
// Runs SQL on a store (read-write): the corruption tools.
void execSql(const std::filesystem::path& db, const std::string& sql);

}  // namespace rocksweep::testing

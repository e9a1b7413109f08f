#include "support/store_rows.hpp"

#include <SQLiteCpp/Database.h>
#include <SQLiteCpp/Statement.h>

namespace rocksweep::testing {

std::vector<std::string> storeRows(const std::filesystem::path& db) {
  SQLite::Database d(db.string(), SQLite::OPEN_READWRITE);
  SQLite::Statement q(
      d,
      "SELECT j.job_id, j.state, coalesce(r.result_json, '-') FROM jobs j LEFT JOIN results r USING(job_id) ORDER BY j.job_id");
  std::vector<std::string> out;
  while (q.executeStep())
    out.push_back(q.getColumn(0).getString() + " " + q.getColumn(1).getString() + " " + q.getColumn(2).getString());
  return out;
}

std::vector<std::string> doneResults(const std::filesystem::path& db) {
  SQLite::Database d(db.string(), SQLite::OPEN_READWRITE);
  SQLite::Statement q(
      d, "SELECT j.job_id, r.result_json FROM jobs j JOIN results r USING(job_id) WHERE j.state='done' ORDER BY j.job_id");
  std::vector<std::string> out;
  while (q.executeStep()) out.push_back(q.getColumn(0).getString() + " " + q.getColumn(1).getString());
  return out;
}

long long countRows(const std::filesystem::path& db, const std::string& sql) {
  SQLite::Database d(db.string(), SQLite::OPEN_READWRITE);
  return d.execAndGet(sql).getInt64();
}

long long tryCountRows(const std::filesystem::path& db, const std::string& sql) {
  try {
    return std::filesystem::exists(db) ? countRows(db, sql) : -1;
  } catch (const std::exception&) {
    return -1;
  }
}

void execSql(const std::filesystem::path& db, const std::string& sql) {
  SQLite::Database d(db.string(), SQLite::OPEN_READWRITE);
  d.exec(sql);
}

}  // namespace rocksweep::testing

#include <rocksweep/sweep/shard.hpp>

#include <rocksweep/common/input_error.hpp>
#include <rocksweep/common/output_paths.hpp>

#include <charconv>

namespace rocksweep::sweep {
namespace {

bool parseInt(std::string_view s, int& out) {
  if (s.empty()) return false;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), out);
  return ec == std::errc() && end == s.data() + s.size();
}

}  // namespace

Shard Shard::parse(const std::string& text, const std::string& option) {
  const auto slash = text.find('/');
  Shard s;
  if (slash == std::string::npos || !parseInt(std::string_view(text).substr(0, slash), s.index) ||
      !parseInt(std::string_view(text).substr(slash + 1), s.count))
    throw common::InputError(option, "'" + text + "' is not K/N (shard K of N, e.g. 2/3)");
  if (s.count < 1 || s.count > 100000 || s.index < 1 || s.index > s.count)
    throw common::InputError(option, "'" + text + "': need 1 <= K <= N <= 100000");
  return s;
}

SweepPlan shardOf(const SweepPlan& plan, const Shard& shard) {
  SweepPlan out;
  out.name = plan.name;
  out.spec = plan.spec;
  out.spec_json = plan.spec_json;
  out.spec_hash = plan.spec_hash;
  out.grid_jobs = plan.grid_jobs;
  out.adaptive = plan.adaptive;
  out.points = plan.points;
  out.make_replicate = plan.make_replicate;
  for (const auto& j : plan.jobs)
    if (shard.holds(j.point)) out.jobs.push_back(j);
  if (out.jobs.empty()) {
    const std::size_t points = plan.jobs.empty() ? 0 : plan.jobs.back().point + 1;
    throw common::InputError("--shard", "shard " + shard.text() + " holds no job: the sweep has only " + std::to_string(points) +
                                            " parameter points; use at most that many shards");
  }
  return out;
}

std::filesystem::path defaultShardStorePath(const std::string& sweep_name, const Shard& shard) {
  return common::kOutputFolder /
         (sweep_name + ".shard-" + std::to_string(shard.index) + "-of-" + std::to_string(shard.count) + ".db");
}

}  // namespace rocksweep::sweep

// libFuzzer harness: sweep spec text -> parseJsonText -> planSweep (schema, semantic checks,
// expansion, derived expressions, constraints, SHA-256 job ids, per-job scene validation).
// The harness caps max_jobs at 64 (inserting it when absent) so one input costs milliseconds;
// the refusal of bigger grids before expansion is what the cap exercises.
// base_scene paths resolve against an empty directory.
// Finding: anything but InputError escaping, a crash, a sanitizer report, a timeout, an OOM.
#include "fuzz_common.hpp"

#include <rocksweep/common/json_validation.hpp>
#include <rocksweep/sweep/sweep_spec.hpp>

#include <cstddef>
#include <cstdint>
#include <filesystem>

#include <unistd.h>

namespace {

const std::filesystem::path& emptyDir() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("rocksweep-fuzz-spec-" + std::to_string(getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace rocksweep;
  constexpr std::int64_t kMaxJobs = 64;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    auto spec = common::parseJsonText(text, "fuzz input");
    if (spec.is_object()) {
      const auto it = spec.find("max_jobs");
      if (it == spec.end() || !it->is_number_integer() || it->get<std::int64_t>() > kMaxJobs) spec["max_jobs"] = kMaxJobs;
    }
    const auto plan = sweep::planSweep(spec, emptyDir());
    if (plan.jobs.empty() || plan.jobs.size() > static_cast<std::size_t>(kMaxJobs))
      fuzz::finding("plan size", std::to_string(plan.jobs.size()) + " jobs");
    for (const auto& j : plan.jobs)
      if (j.job_id.size() != 64) fuzz::finding("job id", j.job_id);
  } catch (const common::InputError&) {
    // Expected: bad spec, reported with its JSON path.
  } catch (const std::exception& e) {
    fuzz::finding("non-InputError exception from planSweep", e.what());
  }
  return 0;
}

#include <rocksweep/common/canonical_json.hpp>
#include <rocksweep/sweep/job_id.hpp>

#include <rocksweep/common/sha256.hpp>

namespace rocksweep::sweep {

std::string jobId(const nlohmann::json& resolved_scene, std::string_view model_version) {
  // The separator cannot occur in canonical JSON text outside a string, so no two
  // (scene, version) pairs share an input.
  std::string input = common::canonicalDump(resolved_scene);
  input += "\n#model_version=";
  input += model_version;
  return common::sha256Hex(input);
}

std::uint64_t replicateSeed(const nlohmann::json& scene_without_seed, std::int64_t replicate) {
  std::string input = common::canonicalDump(scene_without_seed) + "\n#replicate=" + std::to_string(replicate);
  const auto d = common::sha256Digest(input);
  std::uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | d[static_cast<std::size_t>(i)];
  return v >> 11;  // 53 bits: exact in a double and inside the schema's seed range
}

}  // namespace rocksweep::sweep

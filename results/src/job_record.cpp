#include <rocksweep/results/job_record.hpp>

#include <rocksweep/common/scene_facts.hpp>

namespace rocksweep::results {

std::optional<JobRecord> makeJobRecord(std::string job_id, const nlohmann::json& scene, nlohmann::json params,
                                       nlohmann::json result) {
  if (!scene.is_object() || !scene.contains("drop_height_m")) return std::nullopt;
  JobRecord rec;
  rec.job_id = std::move(job_id);
  const auto rockfall = result.is_object() ? result.find("rockfall") : result.end();
  if (result.is_object() && rockfall != result.end() && rockfall->is_object()) {
    rec.block_diameter_m = rockfall->at("block_diameter_m").get<double>();
    rec.drop_height_m = rockfall->at("drop_height_m").get<double>();
  } else {
    const auto d = common::blockDiameter_m(scene);
    if (!d) return std::nullopt;
    rec.block_diameter_m = *d;
    rec.drop_height_m = scene.at("drop_height_m").get<double>();
  }
  rec.seed = scene.contains("seed") ? scene.at("seed").get<std::uint64_t>() : 0;
  nlohmann::json variant = scene;
  variant.erase("seed");
  variant.erase("drop_height_m");
  if (variant.contains("block")) {
    variant["block"].erase("diameter_m");
    variant["block"].erase("volume_m3");
  }
  rec.scene_variant = variant.dump();  // nlohmann objects are key-sorted: canonical
  rec.params = std::move(params);
  rec.result = std::move(result);
  if (!(rec.block_diameter_m > 0.0 && rec.drop_height_m > 0.0)) return std::nullopt;
  return rec;
}

}  // namespace rocksweep::results

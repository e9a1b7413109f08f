#pragma once
// Values a scene accepts that most likely were meant in another unit: a density of 2.7 (g/cm3),
// a Young's modulus of 50e3 (MPa), a t10_max of 0.04 (a fraction). They are valid input, so they
// warn (on stderr) and the command goes on.
#include <iosfwd>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace rocksweep::common {

struct UnitWarning {
  std::string path;     // JSON path of the value, e.g. "$.materials.rock.density_kg_m3"
  std::string message;  // what it looks like and what was probably meant
};

// The warnings of one scene document; `root` replaces "$" in the paths (e.g. "$.base_scene").
std::vector<UnitWarning> unitWarnings(const nlohmann::json& scene, const std::string& root = "$");

// One line each: "rocksweep: warning: PATH: MESSAGE".
void printUnitWarnings(const std::vector<UnitWarning>& warnings, std::ostream& err);

}  // namespace rocksweep::common

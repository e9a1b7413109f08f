#include <rocksweep/common/unit_warnings.hpp>

#include <cstdio>
#include <ostream>

namespace rocksweep::common {
namespace {

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// Each rule: below `below`, the value looks like `looks_like`. The thresholds sit far under any
// rock or engineering material (densities 1000-20000 kg/m3, moduli 1e7-1e12 Pa) and any t10_max in
// use (0.125-47.5 %: the held-out validation's grid reaches 0.125 %, the field set is 0.25 %); a
// t10_max of 1-10 % typed as a fraction (0.01-0.1) is caught.
struct Rule {
  const char* key;
  double below;
  const char* looks_like;
};
constexpr Rule kMaterialRules[] = {
    {"density_kg_m3", 100.0, "looks like g/cm3 or t/m3: the key is in kg/m3 (rock: 2000-3000, e.g. 2700)"},
    {"youngs_modulus_Pa", 1e6, "looks like MPa or kPa: the key is in Pa (rock: 1e9-1e11, e.g. 5e10 for 50 GPa)"},
};
constexpr Rule kBreakageRules[] = {
    {"t10_max_pct", 0.1, "looks like a fraction: the key is in percent (4 % is 4, not 0.04)"},
};

template <std::size_t N>
void check(const nlohmann::json& object, const std::string& at, const Rule (&rules)[N], std::vector<UnitWarning>& out) {
  if (!object.is_object()) return;
  for (const Rule& r : rules) {
    const auto it = object.find(r.key);
    if (it == object.end() || !it->is_number()) continue;
    const double v = it->get<double>();
    if (v > 0.0 && v < r.below) out.push_back({at + "." + r.key, number(v) + " " + r.looks_like});
  }
}

}  // namespace

std::vector<UnitWarning> unitWarnings(const nlohmann::json& scene, const std::string& root) {
  std::vector<UnitWarning> out;
  if (!scene.is_object()) return out;
  if (const auto m = scene.find("materials"); m != scene.end() && m->is_object())
    for (const auto& [name, material] : m->items()) check(material, root + ".materials." + name, kMaterialRules, out);
  if (const auto b = scene.find("breakage"); b != scene.end()) check(*b, root + ".breakage", kBreakageRules, out);
  return out;
}

void printUnitWarnings(const std::vector<UnitWarning>& warnings, std::ostream& err) {
  for (const auto& w : warnings) err << "rocksweep: warning: " << w.path << ": " << w.message << "\n";
  err << std::flush;
}

}  // namespace rocksweep::common

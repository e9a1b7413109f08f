#include <rocksweep/results/parameter_set.hpp>

#include <rocksweep/common/embedded_schemas.hpp>

#include "csv_format.hpp"

#include <algorithm>
#include <set>

namespace rocksweep::results {
namespace {

// Distinct values in first-seen order, compared by their JSON text.
void addDistinct(nlohmann::json& values, const std::string& key, const nlohmann::json& v) {
  auto& list = values[key];
  if (!list.is_array()) list = nlohmann::json::array();
  for (const auto& x : list)
    if (x == v) return;
  list.push_back(v);
}

std::string valueText(const nlohmann::json& v) {
  if (v.is_number_float()) return detail::formatNumber(v.get<double>());
  if (v.is_string()) return v.get<std::string>();
  return v.dump();
}

// "0.002" or "0.002 | 4e-05" (a value, or the distinct values of a key that differs between jobs).
std::string valuesOf(const nlohmann::json& v) {
  if (!v.is_array() || v.empty() || !v.front().is_primitive()) return valueText(v);
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : " | ") + valueText(x);
  return s;
}

// The breakage keys that define a set, in the order an engineer reads them, with their units
// (scene.schema.json); any other key the scenes set follows as "key = value".
struct KeyLabel {
  const char* key;
  const char* label;
  const char* unit;
};
constexpr KeyLabel kBreakageLabels[] = {
    {"selection_S_kg_J", "S", " kg/J"}, {"t10_max_pct", "t10_max", " %"},         {"e_min_ref_J_kg", "e_min_ref", " J/kg"},
    {"d_ref_m", "d_ref", " m"},         {"d_min_fraction", "d_min_fraction", ""}, {"d_min_m", "d_min", " m"},
};
// Numerical knobs, not part of what a set means (still listed in charts.json).
constexpr const char* kNotInText[] = {"laguerre_iterations"};

}  // namespace

ParameterSet describeParameterSet(const StoreContents& contents) {
  ParameterSet ps;
  std::set<std::string> names, versions, variants;
  for (const auto& j : contents.jobs) {
    const auto sw = contents.sweeps.find(j.sweep_id);
    names.insert(sw == contents.sweeps.end() ? std::string() : sw->second.parameter_set);
    versions.insert(j.model_version.empty() ? std::string("unknown") : j.model_version);
    variants.insert(j.scene_variant);
  }
  ps.names.assign(names.begin(), names.end());
  ps.model_versions.assign(versions.begin(), versions.end());
  nlohmann::json lists = nlohmann::json::object();
  for (const auto& text : variants) {
    nlohmann::json scene;
    try {
      scene = nlohmann::json::parse(text);
    } catch (const nlohmann::json::exception&) {
      continue;  // scene_variant is a dump of a parsed scene: cannot happen
    }
    const nlohmann::json breakage = scene.value("breakage", nlohmann::json::object());
    for (const auto& [k, v] : breakage.items())
      if (k != "fragment_shape") addDistinct(lists, k, v);  // the effective one is added below
    const nlohmann::json block = scene.value("block", nlohmann::json::object());
    // The rock: the block's material (the scene's only one when the block names none), so that a
    // granite sweep's charts never read like limestone's.
    const nlohmann::json mats = scene.value("materials", nlohmann::json::object());
    if (mats.is_object() && !mats.empty()) {
      const std::string name = block.value("material", mats.begin().key());
      if (mats.contains(name) && mats[name].is_object()) {
        const auto& m = mats[name];
        std::string props;
        if (m.contains("youngs_modulus_Pa") && m["youngs_modulus_Pa"].is_number())
          props += "E = " + detail::formatNumber(m["youngs_modulus_Pa"].get<double>() / 1e9) + " GPa";
        if (m.contains("density_kg_m3") && m["density_kg_m3"].is_number())
          props += (props.empty() ? "" : ", ") + std::string("rho = ") + detail::formatNumber(m["density_kg_m3"].get<double>()) +
                   " kg/m3";
        addDistinct(lists, "rock", props.empty() ? name : name + " (" + props + ")");
      }
    }
    const std::string block_shape =
        block.contains("shape") && block["shape"].is_object() ? block["shape"].value("type", "sphere") : "sphere";
    addDistinct(lists, "block_shape", block_shape);
    // A sphere always breaks into sphere proxies; a polyhedron into what fragment_shape says.
    addDistinct(lists, "fragment_shape",
                block_shape == "sphere"
                    ? "sphere"
                    : breakage.value(
                          "fragment_shape",
                          common::schemaDefault("scene", "/definitions/breakage/properties/fragment_shape").get<std::string>()));
    if (scene.contains("ground") && scene["ground"].is_object())
      for (const auto& [k, v] : scene["ground"].items()) addDistinct(lists, "ground." + k, v);
  }
  for (auto& [k, list] : lists.items()) {
    if (list.size() == 1) {
      ps.values[k] = list.front();
    } else {
      std::vector<nlohmann::json> sorted(list.begin(), list.end());
      std::sort(sorted.begin(), sorted.end());
      ps.values[k] = sorted;
    }
  }
  return ps;
}

std::string ParameterSet::label() const {
  if (names.empty()) return "unnamed set";
  std::string s;
  for (const auto& n : names) s += (s.empty() ? "" : " + ") + (n.empty() ? std::string("unnamed set") : n);
  return names.size() > 1 ? s + " (pooled)" : s;
}

std::string ParameterSet::valuesText() const {
  std::vector<std::string> parts;
  std::set<std::string> done{"block_shape", "fragment_shape", "rock"};
  if (values.contains("rock")) parts.push_back("rock: " + valuesOf(values["rock"]));
  for (const char* k : kNotInText) done.insert(k);
  for (const auto& l : kBreakageLabels) {
    done.insert(l.key);
    if (values.contains(l.key)) parts.push_back(std::string(l.label) + " = " + valuesOf(values[l.key]) + l.unit);
  }
  for (const auto& [k, v] : values.items())
    if (!done.count(k)) parts.push_back(k + " = " + valuesOf(v));
  if (values.contains("block_shape"))
    parts.push_back(valuesOf(values["block_shape"]) + " block, " + valuesOf(values["fragment_shape"]) + " fragments");
  std::string s;
  for (const auto& p : parts) s += (s.empty() ? "" : ", ") + p;
  return s;
}

std::string ParameterSet::versionText() const {
  if (model_versions.empty()) return "engine model unknown";
  if (model_versions.size() == 1) return "engine model " + model_versions.front();
  std::string s;
  for (const auto& v : model_versions) s += (s.empty() ? "" : ", ") + v;
  return "engine models " + s + " (mixed)";
}

std::string ParameterSet::text() const {
  const std::string v = valuesText();
  return label() + (v.empty() ? "" : " (" + v + ")") + "; " + versionText();
}

nlohmann::json ParameterSet::toJson() const {
  nlohmann::json named = nlohmann::json::array();
  for (const auto& n : names) named.push_back(n.empty() ? nlohmann::json(nullptr) : nlohmann::json(n));
  return {
      {"label", label()}, {"names", named}, {"values", values}, {"values_text", valuesText()}, {"model_versions", model_versions},
      {"text", text()}};
}

}  // namespace rocksweep::results

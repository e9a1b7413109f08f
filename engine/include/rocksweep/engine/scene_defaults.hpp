#pragma once
// Scene defaults, read from schemas/scene.schema.json: the one home of every input default
// (CONTRIBUTING.md). The engine's config structs initialise their fields from here, so a struct
// built in code and a scene that omits the key get the same value.
#include <string>

#include <rocksweep/common/embedded_schemas.hpp>

namespace rocksweep::engine {

// The scene schema's `default` at a JSON pointer into it, e.g.
// sceneDefault<double>("/properties/numerics/properties/dt_fraction").
template <class T>
T sceneDefault(const std::string& pointer) {
  return common::schemaDefault("scene", pointer).get<T>();
}

// The same for a key of the numerics block, a material and the breakage block.
template <class T>
T numericsDefault(const std::string& key) {
  return sceneDefault<T>("/properties/numerics/properties/" + key);
}
template <class T>
T materialDefault(const std::string& key) {
  return sceneDefault<T>("/definitions/material/properties/" + key);
}
template <class T>
T breakageDefault(const std::string& key) {
  return sceneDefault<T>("/definitions/breakage/properties/" + key);
}

}  // namespace rocksweep::engine

#pragma once
// The `shape` and `orientation` keys of a block or particle (schemas/scene.schema.json,
// docs/POLYHEDRA.md §8), resolved into a body-frame polyhedron and its world orientation.
#include <map>
#include <memory>
#include <string>

#include <nlohmann/json.hpp>

#include <rocksweep/engine/particle_store.hpp>

namespace rocksweep::engine {

struct ShapeInput {
  std::string type = "sphere";
  std::shared_ptr<const shape::ConvexPolyhedron> polyhedron;  // null for a sphere
  Quat orientation = Quat::Identity();                        // body (principal) frame -> world
};

// Shapes already built in this scene, by their JSON text: equal shape documents share one object.
using ShapeCache = std::map<std::string, ShapeInput>;

// Reads `object.shape` and `object.orientation` (object at JSON path `path`). Throws InputError
// naming the offending key.
ShapeInput parseShapeInput(const nlohmann::json& object, const std::string& path, ShapeCache& cache);

// The lowest vertex of a polyhedron at orientation q, relative to its centroid (z).
double lowestVertexZ_m(const shape::ConvexPolyhedron& body, const Quat& q);

}  // namespace rocksweep::engine

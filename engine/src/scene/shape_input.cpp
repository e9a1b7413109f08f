#include "shape_input.hpp"

#include <cmath>
#include <limits>
#include <map>
#include <stdexcept>
#include <vector>

#include <rocksweep/common/input_error.hpp>

namespace rocksweep::engine {

namespace {
Vec3 shapeVec3(const nlohmann::json& a) { return Vec3(a.at(0).get<double>(), a.at(1).get<double>(), a.at(2).get<double>()); }
}  // namespace

ShapeInput parseShapeInput(const nlohmann::json& object, const std::string& path, ShapeCache& cache) {
  ShapeInput out;
  if (object.contains("shape")) {
    const nlohmann::json& sh = object.at("shape");
    const std::string sp = path + ".shape";
    out.type = sh.at("type").get<std::string>();
    const bool box = out.type == "box", poly = out.type == "polyhedron";
    if (sh.contains("size_m") && !box) throw common::InputError(sp + ".size_m", "only for \"type\": \"box\"");
    if (sh.contains("vertices_m") && !poly) throw common::InputError(sp + ".vertices_m", "only for \"type\": \"polyhedron\"");
    if (box && !sh.contains("size_m")) throw common::InputError(sp + ".size_m", "required for a box: [a, b, c] > 0, m");
    if (poly && !sh.contains("vertices_m"))
      throw common::InputError(sp + ".vertices_m", "required for a polyhedron: at least 4 points [x, y, z], m");
    if (box || poly) {
      const std::string key = sh.dump();
      const auto it = cache.find(key);
      if (it != cache.end()) {
        out.polyhedron = it->second.polyhedron;
        out.orientation = it->second.orientation;
      } else {
        if (box) {
          out.polyhedron =
              std::make_shared<const shape::ConvexPolyhedron>(shape::ConvexPolyhedron::box(shapeVec3(sh.at("size_m"))));
        } else {
          std::vector<Vec3> pts;
          for (const auto& v : sh.at("vertices_m")) pts.push_back(shapeVec3(v));
          try {
            shape::PlacedPolyhedron placed = shape::ConvexPolyhedron::fromPoints(pts);
            out.polyhedron = std::make_shared<const shape::ConvexPolyhedron>(std::move(placed.shape));
            out.orientation = placed.orientation;  // principal axes in the frame of the vertices
          } catch (const std::invalid_argument& e) {
            throw common::InputError(sp + ".vertices_m", std::string("not a solid convex polyhedron: ") + e.what());
          }
        }
        cache.emplace(key, out);
      }
    }
  }
  if (object.contains("orientation")) {
    const std::string op = path + ".orientation";
    if (!out.polyhedron) throw common::InputError(op, "only for a box or polyhedron shape");
    const auto& q = object.at("orientation");
    const Quat user(q.at(0).get<double>(), q.at(1).get<double>(), q.at(2).get<double>(), q.at(3).get<double>());
    if (!(std::abs(user.norm() - 1.0) <= 1e-6))
      throw common::InputError(
          op, "must be a unit quaternion [w, x, y, z] (norm " + std::to_string(user.norm()) + ", allowed 1 +- 1e-6)");
    out.orientation = (user.normalized() * out.orientation).normalized();
  }
  return out;
}

double lowestVertexZ_m(const shape::ConvexPolyhedron& body, const Quat& q) {
  double lo = std::numeric_limits<double>::infinity();
  for (const Vec3& v : body.vertices()) lo = std::min(lo, (q * v).z());
  return lo;
}

}  // namespace rocksweep::engine

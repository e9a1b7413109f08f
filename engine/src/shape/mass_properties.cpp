#include <rocksweep/engine/shape/mass_properties.hpp>

#include <cstddef>

#include <Eigen/Geometry>

namespace rocksweep::engine::shape {

MassProperties massProperties(std::span<const Eigen::Vector3d> vertices, std::span<const int> faces) {
  MassProperties out;
  if (vertices.empty()) return out;
  const Eigen::Vector3d o = vertices[0];
  double vol = 0.0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d second = Eigen::Matrix3d::Zero();
  for (std::size_t k = 0; k < faces.size();) {
    const int n = faces[k];
    const Eigen::Vector3d a = vertices[static_cast<std::size_t>(faces[k + 1])] - o;
    for (int j = 1; j + 1 < n; ++j) {
      const Eigen::Vector3d b = vertices[static_cast<std::size_t>(faces[k + 1 + static_cast<std::size_t>(j)])] - o;
      const Eigen::Vector3d c = vertices[static_cast<std::size_t>(faces[k + 2 + static_cast<std::size_t>(j)])] - o;
      const double vt = a.dot(b.cross(c)) / 6.0;
      const Eigen::Vector3d s = a + b + c;
      vol += vt;
      first += vt * s / 4.0;
      Eigen::Matrix3d m = s * s.transpose();
      m += a * a.transpose() + b * b.transpose() + c * c.transpose();
      second += vt / 20.0 * m;
    }
    k += static_cast<std::size_t>(n) + 1;
  }
  if (vol < 0.0) vol = -vol, first = -first, second = -second;  // inward winding
  out.volume_m3 = vol;
  if (!(vol > 0.0)) return out;
  const Eigen::Vector3d c = first / vol;  // relative to o
  out.centroid_m = o + c;
  out.second_moment_m5 = second - vol * c * c.transpose();
  return out;
}

}  // namespace rocksweep::engine::shape

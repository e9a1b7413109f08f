#pragma once
// Exact mass properties of a closed polyhedron bounded by planar polygons (docs/POLYHEDRA.md §1).
#include <span>

#include <Eigen/Core>

namespace rocksweep::engine::shape {

// Unit density: multiply volume by the density for the mass, the inertia by the density for kg m^2.
struct MassProperties {
  double volume_m3 = 0.0;
  Eigen::Vector3d centroid_m = Eigen::Vector3d::Zero();
  // Second moment about the centroid, integral of (x - c)(x - c)^T dV.
  Eigen::Matrix3d second_moment_m5 = Eigen::Matrix3d::Zero();
  // Inertia tensor per unit density about the centroid: tr(M) 1 - M.
  Eigen::Matrix3d inertiaPerDensity_m5() const {
    return Eigen::Matrix3d::Identity() * second_moment_m5.trace() - second_moment_m5;
  }
};

// Faces in the voro++ layout [n, i_1 .. i_n, n, ...], each loop wound counter-clockwise seen from
// outside (either consistent winding works: the sign of the volume is taken at the end). The
// divergence theorem on a tetrahedral fan from one vertex (Mirtich 1996; Tonon 2005):
// each face triangle (a, b, c) with the apex o adds the signed volume V_t = (a-o).((b-o)x(c-o))/6,
// first moment V_t (a+b+c)/4 and second moment V_t/20 (sum v v^T + s s^T), s = a+b+c (relative
// to o) - exact for planar faces, with no cancellation from a far-away origin.
MassProperties massProperties(std::span<const Eigen::Vector3d> vertices, std::span<const int> faces);

}  // namespace rocksweep::engine::shape

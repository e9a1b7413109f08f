#pragma once
// A convex polyhedron in its body frame: centroid at the origin, axes along the principal axes of
// inertia (docs/POLYHEDRA.md §1). Immutable once built; phase B keeps one per shape in a table and
// each particle refers to it by index, so fragments of fragments add shapes, never copy them.
#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace rocksweep::engine::shape {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

// Half-space {x : normal . x <= offset_m}; normal is a unit vector pointing out of the body.
struct Plane {
  Vec3 normal = Vec3::UnitZ();
  double offset_m = 0.0;
  double signedDistance(const Vec3& x) const { return normal.dot(x) - offset_m; }
};

class ConvexPolyhedron;

// A shape and where its body frame sits in the frame the input was given in:
// x_input = position_m + orientation * x_body.
struct PlacedPolyhedron;

class ConvexPolyhedron {
 public:
  // Convex hull of a point cloud (qhull; throws std::invalid_argument for fewer than 4 points or a
  // flat cloud). Coplanar hull facets form one polygonal face.
  static PlacedPolyhedron fromPoints(std::span<const Vec3> points);
  // A convex polyhedron given by its vertices and face loops in the voro++ layout
  // [n, i_1 .. i_n, n, ...] (a voro++ cell's face_vertices()); any consistent winding. Vertices
  // closer than 1e-12 of the size are merged and faces that collapse to no area are dropped.
  static PlacedPolyhedron fromFaceLoops(std::span<const Vec3> vertices, std::span<const int> faces);
  // Axis-aligned box centred on the origin: the body frame is the box frame.
  static ConvexPolyhedron box(const Vec3& size_m);
  static ConvexPolyhedron regularTetrahedron(double edge_m);
  static ConvexPolyhedron regularOctahedron(double edge_m);
  // The same body scaled by `factor` > 0 about its centroid (same frame and faces; volume x f^3,
  // moments x f^5): a polyhedral fragment that leaves part of its cell's mass to fines.
  ConvexPolyhedron scaled(double factor) const;

  // Body-frame geometry.
  std::span<const Vec3> vertices() const { return vertices_; }
  std::size_t faceCount() const { return planes_.size(); }
  std::span<const Plane> planes() const { return planes_; }
  // Vertex indices of face f, counter-clockwise seen from outside.
  std::span<const int> face(std::size_t f) const {
    return std::span<const int>(face_indices_).subspan(face_offsets_[f], face_offsets_[f + 1] - face_offsets_[f]);
  }
  std::span<const std::uint32_t> faceOffsets() const { return face_offsets_; }
  std::span<const int> faceIndices() const { return face_indices_; }
  std::span<const std::array<int, 2>> edges() const { return edges_; }
  // The two faces that meet at each edge (indices into planes(), per edges() entry).
  std::span<const std::array<int, 2>> edgeFaces() const { return edge_faces_; }

  // Mass properties per unit density (multiply by the density for kg and kg m^2).
  double volume_m3() const { return volume_m3_; }
  // Principal moments about the body axes x, y, z (the inertia tensor is diagonal in this frame).
  const Vec3& principalInertiaPerDensity_m5() const { return principal_inertia_m5_; }
  // Largest vertex distance from the centroid: the radius for the neighbour grid.
  double boundingRadius_m() const { return bounding_radius_m_; }
  // Radius of the sphere of equal volume (the contact law's size, docs/POLYHEDRA.md §4).
  double equivalentRadius_m() const { return equivalent_radius_m_; }
  // beta >= 1: how much a lever arm can lower a contact's effective mass, exactly the largest
  // m/m_eff over contact points on the body and normals (1/m_eff <= beta/m); divides the mass in
  // the time-step bound (docs/POLYHEDRA.md §1).
  double rotationalMassFactor() const;
  // The most vertices on one face: the Hertz points of a face landing flat on the ground.
  std::size_t maxFaceVertices() const;

 private:
  static PlacedPolyhedron build(std::span<const Vec3> vertices, std::span<const int> faces);
  std::vector<Vec3> vertices_;
  std::vector<std::uint32_t> face_offsets_{0};
  std::vector<int> face_indices_;
  std::vector<Plane> planes_;
  std::vector<std::array<int, 2>> edges_, edge_faces_;
  double volume_m3_ = 0.0;
  Vec3 principal_inertia_m5_ = Vec3::Zero();
  double rotational_mass_factor_ = 1.0;
  double bounding_radius_m_ = 0.0;
  double equivalent_radius_m_ = 0.0;
};

struct PlacedPolyhedron {
  ConvexPolyhedron shape;
  Vec3 position_m = Vec3::Zero();
  Quat orientation = Quat::Identity();
  Vec3 toInput(const Vec3& body) const { return position_m + orientation * body; }
};

}  // namespace rocksweep::engine::shape

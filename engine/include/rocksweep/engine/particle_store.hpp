#pragma once
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Dense>

#include <rocksweep/engine/shape/convex_polyhedron.hpp>

namespace rocksweep::engine {

using Vec3 = Eigen::Vector3d;
using Quat = Eigen::Quaterniond;

// Everything needed to create one particle: a sphere, a fragment's sphere proxy, or a convex
// polyhedron (a rigid body with a full inertia tensor, docs/POLYHEDRA.md §8).
struct ParticleInit {
  Vec3 position_m = Vec3::Zero();
  Vec3 velocity_m_s = Vec3::Zero();
  Vec3 angular_velocity_rad_s = Vec3::Zero();
  double radius_m = 0.0;  // > 0: contact radius
  double mass_kg = 0.0;   // > 0: may differ from the sphere's mass (a polyhedral fragment's cell mass)
  int material = 0;       // index into the scene's material table
  int generation = 0;     // 0 = initial particle; fragments of generation g have g + 1
  bool breakable = true;  // not an input default: a block or fragment breaks (the scene key is read in scene/scene_parser.cpp)
  // Moment of inertia about any axis through the centre, kg m^2; 0 = solid sphere (2/5 m r^2).
  // A fragment's sphere proxy takes its cell's mean principal moment.
  double inertia_kg_m2 = 0.0;
  // A convex polyhedron in its body frame (centroid at the origin, principal axes); null: a sphere.
  // For a polyhedron radius_m is ignored (the store keeps the bounding radius), the inertia is the
  // shape's at the density mass / volume, position_m is the centroid, angular_velocity_rad_s is
  // in world axes, and `orientation` turns the body frame into the world frame.
  std::shared_ptr<const shape::ConvexPolyhedron> polyhedron;
  Quat orientation = Quat::Identity();
};

// Handle of a typed column (ParticleStore::addTypedColumn); default-constructed: no column.
template <class T>
struct Column {
  static constexpr std::size_t kNone = static_cast<std::size_t>(-1);
  std::size_t slot = kNone;
  bool valid() const noexcept { return slot != kNone; }
};

// Structure-of-arrays particle storage. Every column has size() entries; index i refers to the
// same particle in every column until the next remove() or permute() (append() never moves
// existing entries).
// Stable ids (never reused within a run) identify particles across removals.
//
// Extra columns: named per-particle doubles that other modules (breakage) register once with
// addColumn(); they are carried through remove() like every built-in column, and set to the
// column's default value for appended particles. This is the recommended place for per-particle
// breakage state (strength, cumulative specific energy, e_max, ...).
//
// Typed columns: per-particle values of any copyable type (the engine's contact state with the
// ground, sleep flags, loading-work books, a polyhedron's world pose, ...), registered with
// addTypedColumn() by whoever needs them and carried through append(), remove() and permute()
// like the built-in columns, so that one permute() reorders every per-particle value there is.
//
// The rotational inertia of a sphere is scalar: a solid sphere's 2/5 m r^2 unless ParticleInit gives
// another. Polyhedra (docs/POLYHEDRA.md §8) add columns that a sphere-only store never allocates:
// shape index (-1 for a sphere) into a table of shared shapes, orientation (body -> world), world
// angular momentum L (the state; angularVelocity() holds omega = R I^-1 R^T L, kept in step by the
// integrator) and principal moments I (kg m^2). radius() of a polyhedron is its bounding radius,
// invInertia() 1 / its largest principal moment (so 0.5 |omega|^2 / invInertia bounds its
// rotational energy from above; exact values: rotationalEnergy_J, spinMomentum).
class ParticleStore {
 public:
  std::size_t size() const noexcept { return id_.size(); }
  bool empty() const noexcept { return id_.empty(); }

  // Appends one particle and returns its index (== size() - 1 afterwards). Assigns a new stable id.
  std::size_t append(const ParticleInit& p);

  // Removes the particles at `indices` (any order, duplicates allowed). Survivors keep their
  // relative order (compaction is stable). Returns the map old index -> new index (-1 = removed),
  // with one entry per particle before the call.
  std::vector<std::int64_t> remove(std::span<const std::size_t> indices);

  // Reorders the particles: new index k holds the particle that was at order[k] (order is a
  // permutation of 0..size()-1). Used for spatial sorting (cache locality).
  void permute(std::span<const std::uint32_t> order);

  void reserve(std::size_t n);

  // Registers an extra column (idempotent for the same name) and returns its handle.
  std::size_t addColumn(const std::string& name, double default_value = 0.0);
  // Handle of a column, or -1 if none has that name.
  std::int64_t findColumn(const std::string& name) const;
  std::span<double> column(std::size_t handle) { return extra_[handle]; }
  std::span<const double> column(std::size_t handle) const { return extra_[handle]; }

  // Registers a typed column (every particle, present and future, starts at default_value).
  template <class T>
  Column<T> addTypedColumn(T default_value = T{}) {
    auto c = std::make_unique<TypedColumn<T>>();
    c->fill = std::move(default_value);
    c->data.assign(size(), c->fill);
    typed_.push_back(std::move(c));
    return Column<T>{typed_.size() - 1};
  }
  template <class T>
  std::span<T> column(Column<T> c) {
    return static_cast<TypedColumn<T>&>(*typed_[c.slot]).data;
  }
  template <class T>
  std::span<const T> column(Column<T> c) const {
    return static_cast<const TypedColumn<T>&>(*typed_[c.slot]).data;
  }

  // Column access. Spans stay valid until the next append()/remove()/reserve().
  std::span<const std::uint64_t> id() const { return id_; }
  std::span<Vec3> position() { return position_; }
  std::span<const Vec3> position() const { return position_; }
  std::span<Vec3> velocity() { return velocity_; }
  std::span<const Vec3> velocity() const { return velocity_; }
  std::span<Vec3> angularVelocity() { return angular_velocity_; }
  std::span<const Vec3> angularVelocity() const { return angular_velocity_; }
  std::span<Vec3> force() { return force_; }
  std::span<const Vec3> force() const { return force_; }
  std::span<Vec3> torque() { return torque_; }
  std::span<const Vec3> torque() const { return torque_; }
  std::span<const double> radius() const { return radius_; }
  std::span<const double> mass() const { return mass_; }
  std::span<const double> invMass() const { return inv_mass_; }
  std::span<const double> invInertia() const { return inv_inertia_; }
  std::span<const int> material() const { return material_; }
  std::span<const int> generation() const { return generation_; }
  std::span<const std::uint8_t> breakable() const { return breakable_; }
  std::span<std::uint8_t> breakable() { return breakable_; }

  // Polyhedra. The spans below are empty until the first polyhedron is appended.
  bool hasPolyhedra() const noexcept { return polyhedra_; }
  bool isPolyhedron(std::size_t i) const { return polyhedra_ && shape_[i] >= 0; }
  // Every particle is a polyhedron (none in an empty store): the sphere kernels have nothing to do.
  bool allPolyhedra() const noexcept {
    return polyhedra_ && !shape_.empty() && std::ranges::none_of(shape_, [](std::int32_t k) { return k < 0; });
  }
  std::span<const std::int32_t> shapeIndex() const { return shape_; }
  const shape::ConvexPolyhedron& polyhedron(std::size_t i) const { return *shapes_[static_cast<std::size_t>(shape_[i])]; }
  const std::shared_ptr<const shape::ConvexPolyhedron>& polyhedronPointer(std::size_t i) const {
    return shapes_[static_cast<std::size_t>(shape_[i])];
  }
  std::size_t shapeCount() const noexcept { return shapes_.size(); }
  std::span<Quat> orientation() { return orientation_; }
  std::span<const Quat> orientation() const { return orientation_; }
  std::span<Vec3> angularMomentum() { return angular_momentum_; }
  std::span<const Vec3> angularMomentum() const { return angular_momentum_; }
  std::span<const Vec3> principalInertia() const { return principal_inertia_; }
  // Either kind: rotational kinetic energy, J, and spin angular momentum about the centre (world).
  double rotationalEnergy_J(std::size_t i) const;
  Vec3 spinMomentum(std::size_t i) const;
  // Sets the angular velocity (world); for a polyhedron also its angular momentum.
  void setAngularVelocity(std::size_t i, const Vec3& omega);
  // World inertia tensor about the centre, kg m^2 (a sphere: I times the identity).
  Eigen::Matrix3d inertiaWorld(std::size_t i) const;

  // Index of the particle with stable id `id`, or -1 (linear search: for tests and rare lookups).
  std::int64_t indexOf(std::uint64_t id) const;
  std::uint64_t nextId() const noexcept { return next_id_; }

 private:
  std::vector<std::uint64_t> id_;
  std::vector<Vec3> position_, velocity_, angular_velocity_, force_, torque_;
  std::vector<double> radius_, mass_, inv_mass_, inv_inertia_;
  std::vector<int> material_, generation_;
  std::vector<std::uint8_t> breakable_;
  bool polyhedra_ = false;
  std::vector<std::int32_t> shape_;
  std::vector<Quat> orientation_;
  std::vector<Vec3> angular_momentum_, principal_inertia_;
  std::vector<std::shared_ptr<const shape::ConvexPolyhedron>> shapes_;  // the shape table
  void enablePolyhedra();
  std::size_t appendPolyhedron(const ParticleInit& p);
  void dropUnusedShapes();
  struct AnyColumn {
    virtual ~AnyColumn() = default;
    virtual void appendDefault() = 0;
    virtual void compact(const std::vector<std::int64_t>& map, std::size_t kept) = 0;
    virtual void permute(std::span<const std::uint32_t> order) = 0;
    virtual void reserve(std::size_t n) = 0;
  };
  template <class T>
  struct TypedColumn final : AnyColumn {
    std::vector<T> data;
    T fill{};
    void appendDefault() override { data.push_back(fill); }
    void compact(const std::vector<std::int64_t>& map, std::size_t kept) override {
      for (std::size_t i = 0; i < map.size(); ++i)
        if (map[i] >= 0) data[static_cast<std::size_t>(map[i])] = data[i];
      data.resize(kept);
    }
    void permute(std::span<const std::uint32_t> order) override {
      std::vector<T> next;
      next.reserve(order.size());
      for (std::uint32_t k : order) next.push_back(data[k]);
      data.swap(next);
    }
    void reserve(std::size_t n) override { data.reserve(n); }
  };
  std::vector<std::unique_ptr<AnyColumn>> typed_;
  std::vector<std::string> extra_names_;
  std::vector<double> extra_defaults_;
  std::vector<std::vector<double>> extra_;
  std::uint64_t next_id_ = 0;
};

}  // namespace rocksweep::engine

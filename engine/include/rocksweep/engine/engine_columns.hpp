#pragma once
// The engine's per-particle state beyond the store's built-in columns, as typed ParticleStore
// columns (particle_store.hpp): one permute() or remove() carries all of it, so no kernel keeps a
// per-particle vector of its own. A column a scene does not need is never registered (invalid
// handle): sleeping, rolling resistance, a breakage hook and polyhedra each add only their own.
#include <cstdint>

#include <Eigen/Core>

#include <rocksweep/engine/neighbor_list.hpp>
#include <rocksweep/engine/particle_store.hpp>
#include <rocksweep/engine/shape/narrow_phase.hpp>
#include <rocksweep/engine/shape_contact.hpp>

namespace rocksweep::engine {

struct EngineColumns {
  Column<Vec3> x_at_build;             // position at the last neighbour build (the skin rule)
  Column<PairState> ground_history;    // a sphere's contact state against the ground
  Column<std::uint8_t> ground_active;  // 1 where ground_history holds a contact
  // Sleeping only: 1 = frozen; calm counts stop checks in a row below the sleep speed.
  Column<std::uint8_t> asleep, calm;
  Column<Vec3> rolling_torque;  // rolling resistance only: this evaluation's rolling torque
  // Breakage hook only: this step's loading work, its largest single-contact share and where.
  Column<double> loading_work, max_contact_work;
  Column<Vec3> max_contact_point;
  // Polyhedra only: the contact with the ground, the body at its pose and R I^-1 R^T.
  Column<ShapeContact> shape_ground;
  Column<shape::WorldPolyhedron> world;
  Column<Eigen::Matrix3d> inv_inertia_world;
};

}  // namespace rocksweep::engine

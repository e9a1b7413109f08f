#pragma once
// Breakage of a polyhedral particle into polyhedral fragments (docs/POLYHEDRA.md §9): the
// progeny curve's volumes, the Laguerre tessellation of the parent itself (its cells tile it),
// each kept cell a fragment body with its own vertices, mass, centroid, inertia and orientation,
// moving with the parent's rigid-body motion. What is not resolved (the curve's mass below d_min,
// the fragment cap, cells below half of V(d_min)) is the fines: the rest of the parent's
// material, which carries the rest of its momentum, angular momentum and energy exactly.
#include <cstddef>
#include <random>
#include <span>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <rocksweep/engine/breakage/fragmentation.hpp>
#include <rocksweep/engine/gravity.hpp>
#include <rocksweep/engine/particle_store.hpp>

namespace rocksweep::engine::breakage {

// The parent when it breaks (after the virtual unloading), world frame.
struct PolyhedralParent {
  const shape::ConvexPolyhedron* shape = nullptr;  // body frame: centroid at the origin, principal axes
  double mass_kg = 0.0;
  Vec3 position_m = Vec3::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
  Vec3 velocity_m_s = Vec3::Zero();
  Vec3 angular_velocity_rad_s = Vec3::Zero();
  Vec3 spin_momentum_kg_m2_s = Vec3::Zero();  // I omega about the centroid (world)
};

// The surface of a body the parent pressed into, as a plane the fragments must stay behind:
// normal . (y - x) <= offset_m for every fragment point y, x the parent's centre (before the push).
struct RoomPlane {
  Vec3 normal = Vec3::UnitZ();  // into the obstacle
  double offset_m = 0.0;
};

struct PolyhedralCut {
  std::vector<ParticleInit> fragments;  // material, generation and breakable left to the caller
  FinesRecord fines;                    // everything not in a fragment (mass_kg: parent - fragments)
  double cap_mass_kg = 0.0;             // part of the fines sent there by max_fragments_per_event
  std::size_t small_cells = 0;          // cells below half of V(d_min), sent to fines
  double cell_scale = 1.0;              // (1 - the curve's fines fraction)^(1/3): fragment = cell x this
  double t10_pct = 0.0, fit_error = 0.0;
  // The fines' share of the parent's rigid-body motion, and the event's items (J):
  Vec3 fines_momentum_kg_m_s = Vec3::Zero();
  Vec3 fines_angular_momentum_kg_m2_s = Vec3::Zero();  // about the world origin
  double fines_kinetic_J = 0.0;
  double fines_potential_J = 0.0;     // m_f g (z_f - z_ref) at the fines' centre of mass
  double velocity_factor_J = 0.0;     // (1 - f^2) of the fragments' rigid-body kinetic energy
  double push_out_J = 0.0;            // potential energy the push gave the fragments (< 0 if lowered)
  double push_spin_J = 0.0;           // spin energy the push's angular-momentum correction removed (< 0: added)
  std::size_t room_shrunk_cells = 0;  // cells shrunk to the room the parent's contacts leave them
  double min_room_scale = 1.0;        // the smallest of those shrink factors
};

// Cuts the parent into polyhedral cells (small ones near `contact_point_m`, world) and releases
// them with v + omega x c and omega (times fragment_velocity_factor), shifted by `push_m` (the
// translation that takes the parent out of what it touches: siblings stay tiled). Kept cells are
// scaled about their centroids by (1 - fines fraction of the curve)^(1/3), so each fragment has
// the rock's density and sum(fragments) + fines = parent to 1e-12; siblings do not overlap.
// Deterministic for the same generator state.
// A cell that would still reach past a `room` plane after the push (the parent was pressed from
// opposite sides, so the push clears only part of its overlaps) is shrunk about its centroid until
// it does not, keeping its mass: the parent's pieces take the room the parent had under its load,
// as a sphere proxy takes its room-limited radius (docs/POLYHEDRA.md §9). Its spin angular momentum
// is kept by the push's common spin correction.
PolyhedralCut cutPolyhedron(const BreakageParams& p, double d_min_m, const PolyhedralParent& parent, const Vec3& contact_point_m,
                            double breakage_probability, const Vec3& push_m, const Gravity& gravity, double z_ref_m,
                            std::mt19937_64& rng, std::span<const RoomPlane> room = {});

}  // namespace rocksweep::engine::breakage

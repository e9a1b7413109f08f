#pragma once
// Per-contact state of a contact that involves a polyhedron (docs/POLYHEDRA.md §8): a pair of
// the neighbour list with a polyhedron in it, or a polyhedron on the ground.
#include <cstdint>

#include <rocksweep/engine/neighbor_list.hpp>
#include <rocksweep/engine/shape/narrow_phase.hpp>

namespace rocksweep::engine {

struct alignas(64) ShapeContact {
  // Body A and body B (current indices). A is the polyhedron of a polyhedron-sphere pair, else the
  // body with the smaller stable id, so that the state's orientation never depends on the indices.
  std::uint32_t a = 0, b = 0;
  // First, in one cache line, what a pair that stays apart is asked every step.
  std::uint8_t active = 0;    // 1: the state holds a contact (its forces start the next trapezoid)
  std::uint8_t touching = 0;  // 1: touching at the last evaluation (elastic energy, partners)
  // How long the pair stays apart (PolyhedralContacts::stillApart): the separation test's gap, and
  // when it was measured the two bodies' turn odometers, their lever and B's centre relative to A's.
  double apart_gap_m = 0.0, apart_turn_rad = 0.0, apart_lever_m = 0.0;
  Vec3 apart_offset_m = Vec3::Zero();
  std::uint64_t id_a = 0, id_b = 0;  // stable ids: the state follows the pair over rebuilds
  // Tangential spring (B relative to A) and the last forces on B, booked as for spheres.
  PairState state;
  double elastic_J = 0.0;       // normal elastic energy at the last evaluation
  Vec3 normal = Vec3::UnitZ();  // from A towards B (the ground: downwards), last evaluation
  double depth_m = 0.0;         // penetration along the normal, last evaluation
  Vec3 point_m = Vec3::Zero();  // where the force acted (world), last evaluation
  double r_star_m = 0.0;        // the law's equivalent radius
  // The single Hertz spring with the contact's energy and force (ContactResponse), last evaluation.
  double hertz_depth_m = 0.0, hertz_r_star_m = 0.0;
  shape::SeparationCache cache;  // what separated the pair last time (pairs of polyhedra)
  // The elastic force on B and torques about the centres, last evaluation (zero when apart; after
  // the fields every step reads).
  Vec3 elastic_force_N = Vec3::Zero(), elastic_torque_a_N_m = Vec3::Zero(), elastic_torque_b_N_m = Vec3::Zero();
};

}  // namespace rocksweep::engine

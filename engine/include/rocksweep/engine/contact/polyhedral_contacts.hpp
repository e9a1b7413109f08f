#pragma once
// The contacts of polyhedra (docs/POLYHEDRA.md §3, §4, §8): polyhedron-ground, polyhedron-
// polyhedron and polyhedron-sphere, through the narrow phase and PolyhedralHertzLaw, booked in
// the tally and the breakage loading work as the sphere kernels book theirs. A small class over
// explicit state: it owns the pair contacts (state carried by stable ids over neighbour
// rebuilds), the list of polyhedra and the narrow phase's scratch; the per-particle parts (ground
// contact, world pose) are store columns. Only scenes with polyhedra create one.
#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <vector>

#include <rocksweep/engine/contact/contact_setup.hpp>
#include <rocksweep/engine/engine_columns.hpp>
#include <rocksweep/engine/neighbor_list.hpp>
#include <rocksweep/engine/particle_store.hpp>
#include <rocksweep/engine/shape/narrow_phase.hpp>
#include <rocksweep/engine/shape_contact.hpp>

namespace rocksweep::engine {

class PolyhedralContacts {
 public:
  PolyhedralContacts();
  // After the particle set changed (or was re-sorted): the index list; every pose is set again.
  void refresh(const ParticleStore& store);
  // After a neighbour build: the list's pairs with a polyhedron become kShapePair contacts here,
  // each keeping its state by stable ids.
  void rebuildPairs(const ParticleStore& store, NeighborList& nl);
  // The polyhedra's world poses (sleepers keep theirs unless every pose is stale). `remember`:
  // first keep each body's spin at the last pose (old_spin_), for the ledger's step errors.
  void updatePoses(ParticleStore& store, const EngineColumns& cols, const std::uint8_t* asleep, bool remember = false);
  void markPosesStale() { poses_stale_ = true; }
  // Forces of every polyhedral contact, added to the store's forces and torques (after the sphere
  // kernels, which skip these contacts); the same kCommit / kBreakage meaning as theirs.
  template <bool kBreakage, bool kCommit>
  void forces(ParticleStore& store, const EngineColumns& cols, const ContactSetup& setup, const StepContext& step,
              ContactTally& tally);
  // Normal + tangential spring energy of the contacts with a selected body, J.
  double elasticEnergy_J(const ParticleStore& store, const EngineColumns& cols, std::span<const std::uint8_t> selected) const;
  // A translation that takes polyhedron i out of the ground and the bodies it touches
  // (BreakageHost::pushOut_m).
  Vec3 pushOut_m(std::size_t i, const ParticleStore& store, const EngineColumns& cols, bool has_ground) const;
  // What polyhedron i touches, as (unit direction away from it, depth): the push-out's constraints
  // u . direction >= depth (BreakageHost::contactLimits).
  std::vector<std::pair<Vec3, double>> contactLimits(std::size_t i, const ParticleStore& store, const EngineColumns& cols,
                                                     bool has_ground) const;

  std::span<const std::uint32_t> indices() const { return poly_index_; }  // the particles that are polyhedra
  std::span<const ShapeContact> pairs() const { return pairs_; }
  shape::NarrowPhase& narrowPhase() const { return *narrow_; }   // scratch only: results depend on the poses alone
  std::uint64_t skippedTests() const { return skipped_tests_; }  // pair tests left out while a gap stood

 private:
  std::vector<std::uint32_t> poly_index_;
  std::vector<ShapeContact> pairs_;      // neighbour pairs with a polyhedron
  std::vector<ShapeContact> old_pairs_;  // rebuildPairs' scratch (kept: no allocation per rebuild)
  // Conservative advancement of separated pairs (docs/POLYHEDRA.md §13): per polyhedron, a bound
  // on how far it has turned since the last neighbour build (a sum over its steps); a pair whose
  // separation test left a gap is not tested again until the bodies, by their relative
  // displacement and their turns, could have closed it. The skipped tests would have found the
  // same separation, so nothing changes.
  void advanceOdometers(const ParticleStore& store, double dt_s, const std::uint8_t* asleep);
  bool stillApart(const ShapeContact& c, const Vec3* x) const;
  void rememberGap(ShapeContact& c, const Vec3* x, std::span<const shape::WorldPolyhedron> world) const;
  std::vector<double> turn_rad_;
  // Before updatePoses: what the ledger's step errors need of the last pose (below).
  void rememberLastPose(const ParticleStore& store, const EngineColumns& cols, const ContactSetup& setup,
                        const StepContext& step);
  void groundSpringError_J(std::size_t i, const ParticleStore& store, const ContactSetup& setup,
                           const shape::WorldPolyhedron& world, double& integ_J) const;
  // The last pose's vertex heights of the bodies near the ground (the ground springs' step error).
  std::vector<double> old_vertex_z_m_;
  std::vector<std::int64_t> old_vertex_at_;
  // Per polyhedron, its spin at the last pose with its present (half-step) angular momentum (the
  // contacts' spring step errors; a sphere's is its angular velocity).
  std::vector<Vec3> old_spin_;
  std::uint64_t skipped_tests_ = 0;
  std::unique_ptr<shape::NarrowPhase> narrow_;
  bool poses_stale_ = true;
};

}  // namespace rocksweep::engine

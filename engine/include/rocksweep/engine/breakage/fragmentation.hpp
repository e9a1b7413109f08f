#pragma once
// One breakage event, engine-independent: progeny curve -> sampled volumes -> Laguerre cells ->
// fragments with exact mass bookkeeping.
#include <cstddef>
#include <random>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include <rocksweep/engine/breakage/ab_t10.hpp>
#include <rocksweep/engine/breakage/fragment_sizes.hpp>
#include <rocksweep/engine/breakage/laguerre_fragmenter.hpp>
#include <rocksweep/engine/breakage/progeny_curve.hpp>
#include <rocksweep/engine/scene_defaults.hpp>

namespace rocksweep::engine::breakage {

// Which t10 an event uses (docs/MODEL.md §3). kEpisode: a particle whose P(e_cum) passed its
// strength U breaks at the end of that loading episode (its largest overlap), with
// t10 = A P(e_cum of the whole episode). kStrength: it breaks in the step P passes U, with
// t10 = A U (engine model 0.4.x).
enum class T10Rule { kEpisode, kStrength };
// Fracture work booked per event (docs/MODEL.md §6): kThreshold = m E_min(d) (Vogel & Peukert
// 2004: the minimum specific energy for breakage), taken from the energy the contacts give back.
enum class FractureEnergy { kThreshold, kNone, kSurface };

// The settings the breakage block's names stand for.
inline T10Rule t10RuleNamed(const std::string& t10_rule) {
  return t10_rule == "strength" ? T10Rule::kStrength : T10Rule::kEpisode;
}
inline FractureEnergy fractureEnergyNamed(const std::string& fracture_energy) {
  if (fracture_energy == "surface") return FractureEnergy::kSurface;
  return fracture_energy == "none" ? FractureEnergy::kNone : FractureEnergy::kThreshold;
}
inline bool siblingsPassThrough(const std::string& sibling_contacts) { return sibling_contacts != "shrink"; }
inline bool polyhedralFragments(const std::string& fragment_shape) { return fragment_shape != "sphere"; }
inline bool crushedChainRelaxes(const std::string& crushed_chain) { return crushed_chain != "hold"; }

// The scene's `breakage` block (schemas/scene.schema.json #/definitions/breakage), with the
// schema's defaults (scene_defaults.hpp).
struct BreakageParams {
  AbT10Params rule;
  TnFamily family;
  double d_min_m = breakageDefault<double>("d_min_m");  // absolute minimum fragment size
  double d_min_fraction = 0.0;                          // relative to the initial block; 0 = not given
  int laguerre_iterations = breakageDefault<int>("laguerre_iterations");
  std::size_t max_fragments_per_event = breakageDefault<std::size_t>("max_fragments_per_event");
  // Scales the fragments' rigid-body velocity and spin; < 1 destroys (1 - f^2) of their kinetic
  // energy and the event's momentum (a sensitivity option; 1 conserves both).
  double fragment_velocity_factor = breakageDefault<double>("fragment_velocity_factor");
  T10Rule t10_rule = t10RuleNamed(breakageDefault<std::string>("t10_rule"));
  // Sphere proxies of cells that tile the parent overlap: true = overlapping siblings pass through
  // each other until they first separate (proxies keep their true size); false = each proxy
  // shrinks until no sibling overlaps (engine model 0.2; proxies denser than rock).
  bool siblings_pass_through = siblingsPassThrough(breakageDefault<std::string>("sibling_contacts"));
  FractureEnergy fracture_energy = fractureEnergyNamed(breakageDefault<std::string>("fracture_energy"));
  // breakage.fracture_toughness_Pa_sqrt_m: K_IC of the rock; `surface` charges G_c = K_IC^2 (1 - nu^2) / E
  // per m^2 of crack (docs/MODEL.md §6).
  double fracture_toughness_Pa_sqrt_m = breakageDefault<double>("fracture_toughness_Pa_sqrt_m");
  // breakage.fragment_shape: a polyhedral parent breaks into polyhedral cells (true) or into
  // sphere proxies (false). A sphere always breaks into sphere proxies.
  bool polyhedral_fragments = polyhedralFragments(breakageDefault<std::string>("fragment_shape"));
  // breakage.crushed_chain: the partners a crushed particle pressed relax as its chain unloads
  // (true, contact/chain_relaxation.hpp) or keep their overlaps (false; engine 0.11.0).
  bool crushed_chain_relaxes = crushedChainRelaxes(breakageDefault<std::string>("crushed_chain"));
};

// Reads an already schema-validated breakage block.
BreakageParams parseBreakageParams(const nlohmann::json& block);

// d_min = max(d_min_m, d_min_fraction * d_block)  [m].
double effectiveMinSize(const BreakageParams& p, double initial_block_diameter_m);

struct Fragment {
  double volume_m3 = 0.0;  // mass / parent density
  double mass_kg = 0.0;
  Eigen::Vector3d offset_m{0, 0, 0};                        // cell centroid relative to the parent centre
  Eigen::Matrix3d inertia_kg_m2 = Eigen::Matrix3d::Zero();  // of the cell, about its centroid
  double equivalent_radius_m = 0.0;                         // radius of the sphere of equal volume
};

struct BreakageOutcome {
  std::vector<Fragment> fragments;  // largest first; empty: all of it went below d_min
  FinesRecord fines;                // below d_min, plus cap_mass_kg
  double cap_mass_kg = 0.0;         // part of fines.mass_kg sent there by max_fragments_per_event
  std::size_t merged_cells = 0;     // cells below d_min joined to their nearest kept cell
  double t10_pct = 0.0;
  double tessellation_fit_error = 0.0;
  // New crack area, m^2: the cuts between the cells plus the fines split into pieces of d_min (half
  // their surface as spheres: a lower bound, the fines' own size curve is not followed below d_min).
  double crack_area_m2 = 0.0;
};

// One cell made of two (volume, centroid and inertia about the new centroid exact).
FragmentCell mergeCells(const FragmentCell& a, const FragmentCell& b);

// Breaks a sphere of `parent_diameter_m` and `parent_mass_kg` hit at `contact_direction` (unit,
// centre -> contact point) with breakage probability P (t10 = A P). Guarantees
// sum(fragment mass) + fines mass = parent mass to 1e-12 relative (the rounding residual goes to
// the largest fragment). No fragments: the progeny curve put all of the mass below d_min.
// Deterministic for the same generator state.
BreakageOutcome fragmentParticle(const BreakageParams& p, double d_min_m, double parent_diameter_m, double parent_mass_kg,
                                 const Eigen::Vector3d& contact_direction, double breakage_probability, std::mt19937_64& rng);

}  // namespace rocksweep::engine::breakage

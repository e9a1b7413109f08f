#include <rocksweep/engine/breakage/fragmentation.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>

#include <nlohmann/json.hpp>

namespace rocksweep::engine::breakage {

BreakageParams parseBreakageParams(const nlohmann::json& block) {
  BreakageParams p;  // the schema's defaults
  p.rule.d_ref_m = block.at("d_ref_m").get<double>();
  p.rule.e_min_ref_J_kg = block.at("e_min_ref_J_kg").get<double>();
  p.rule.selection_S_kg_J = block.at("selection_S_kg_J").get<double>();
  p.rule.t10_max_pct = block.at("t10_max_pct").get<double>();
  p.d_min_m = block.value("d_min_m", p.d_min_m);
  p.d_min_fraction = block.value("d_min_fraction", p.d_min_fraction);
  if (block.contains("tn_alpha")) p.family.alpha = block.at("tn_alpha").get<std::array<double, 5>>();
  if (block.contains("tn_beta")) p.family.beta = block.at("tn_beta").get<std::array<double, 5>>();
  p.laguerre_iterations = block.value("laguerre_iterations", p.laguerre_iterations);
  p.max_fragments_per_event = block.value("max_fragments_per_event", p.max_fragments_per_event);
  p.fragment_velocity_factor = block.value("fragment_velocity_factor", p.fragment_velocity_factor);
  p.fracture_toughness_Pa_sqrt_m = block.value("fracture_toughness_Pa_sqrt_m", p.fracture_toughness_Pa_sqrt_m);
  if (block.contains("t10_rule")) p.t10_rule = t10RuleNamed(block.at("t10_rule").get<std::string>());
  if (block.contains("fracture_energy")) p.fracture_energy = fractureEnergyNamed(block.at("fracture_energy").get<std::string>());
  if (block.contains("sibling_contacts"))
    p.siblings_pass_through = siblingsPassThrough(block.at("sibling_contacts").get<std::string>());
  if (block.contains("crushed_chain"))
    p.crushed_chain_relaxes = crushedChainRelaxes(block.at("crushed_chain").get<std::string>());
  if (block.contains("fragment_shape"))
    p.polyhedral_fragments = polyhedralFragments(block.at("fragment_shape").get<std::string>());
  return p;
}

double effectiveMinSize(const BreakageParams& p, double initial_block_diameter_m) {
  return std::max(p.d_min_m, p.d_min_fraction * initial_block_diameter_m);
}

FragmentCell mergeCells(const FragmentCell& a, const FragmentCell& b) {
  FragmentCell m;
  m.volume_m3 = a.volume_m3 + b.volume_m3;
  m.target_volume_m3 = a.target_volume_m3 + b.target_volume_m3;
  m.centroid_m = (a.volume_m3 * a.centroid_m + b.volume_m3 * b.centroid_m) / m.volume_m3;
  // Parallel-axis theorem (per unit density): I_c = I_own + V (|d|^2 1 - d d^T), d = own - c.
  const auto shifted = [&](const FragmentCell& c) {
    const Eigen::Vector3d d = c.centroid_m - m.centroid_m;
    return Eigen::Matrix3d(c.inertia_per_density_m5 +
                           c.volume_m3 * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose()));
  };
  m.inertia_per_density_m5 = shifted(a) + shifted(b);
  return m;
}

BreakageOutcome fragmentParticle(const BreakageParams& p, double d_min_m, double parent_diameter_m, double parent_mass_kg,
                                 const Eigen::Vector3d& contact_direction, double breakage_probability, std::mt19937_64& rng) {
  BreakageOutcome out;
  out.t10_pct = t10Percent(p.rule, breakage_probability);
  const ProgenyCurve curve(out.t10_pct, p.family);
  const SampledVolumes sampled = sampleFragmentVolumes(curve, parent_diameter_m, d_min_m, p.max_fragments_per_event, rng);
  const double radius = 0.5 * parent_diameter_m;
  const double v_parent = 4.0 / 3.0 * std::numbers::pi * radius * radius * radius;
  const double density = parent_mass_kg / v_parent;

  out.fines.parent_diameter_m = parent_diameter_m;
  out.fines.t10_pct = out.t10_pct;
  out.fines.cutoff_ratio = sampled.fines_cutoff_ratio;
  out.fines.mass_kg = parent_mass_kg * std::clamp(sampled.fines_volume_m3 / v_parent, 0.0, 1.0);
  const auto finesCrack = [&](double fines_kg) { return 3.0 * fines_kg / (density * d_min_m); };
  if (sampled.volumes_m3.empty()) {
    out.fines.mass_kg = parent_mass_kg;  // the curve put all of it below d_min
    out.crack_area_m2 = finesCrack(parent_mass_kg);
    return out;
  }
  const double fragment_mass = parent_mass_kg - out.fines.mass_kg;
  LaguerreOptions options;
  options.iterations = p.laguerre_iterations;
  const LaguerreResult cells =
      tessellateSphere(radius, sampled.volumes_m3, contact_direction, fragment_mass / density, options, rng);
  out.tessellation_fit_error = cells.fit_error;
  out.crack_area_m2 = cells.crack_area_m2 + finesCrack(out.fines.mass_kg);
  out.cap_mass_kg = std::min(out.fines.mass_kg, parent_mass_kg * sampled.cap_volume_m3 / v_parent);
  // A cell the weight fit left smaller than d_min (its target was >= d_min) joins its nearest
  // kept cell: no simulated piece is below d_min (such a speck would set the time step), and
  // resolved mass stays resolved. Merging keeps mass, first and second moments exact.
  const double v_min = std::numbers::pi / 6.0 * d_min_m * d_min_m * d_min_m * (1.0 - 1e-9);
  std::vector<FragmentCell> kept, small;
  for (const FragmentCell& c : cells.cells) (c.volume_m3 < v_min ? small : kept).push_back(c);
  if (kept.empty()) {
    // Every cell came out below d_min (a fit failure): keep the largest so the mass stays resolved.
    kept.push_back(small.front());
    small.erase(small.begin());
  }
  for (const FragmentCell& c : small) {
    std::size_t best = 0;
    for (std::size_t k = 1; k < kept.size(); ++k)
      if ((kept[k].centroid_m - c.centroid_m).squaredNorm() < (kept[best].centroid_m - c.centroid_m).squaredNorm()) best = k;
    kept[best] = mergeCells(kept[best], c);
    ++out.merged_cells;
  }
  for (const FragmentCell& c : kept) {
    Fragment f;
    f.mass_kg = c.volume_m3 * density;
    f.offset_m = c.centroid_m;
    f.inertia_kg_m2 = c.inertia_per_density_m5 * density;
    out.fragments.push_back(f);
  }
  std::sort(out.fragments.begin(), out.fragments.end(),
            [](const Fragment& a, const Fragment& b) { return a.mass_kg > b.mass_kg; });
  // Exact mass: the rounding residual of sum(fragments) + fines goes to the largest fragment.
  double sum = 0.0;
  for (const Fragment& f : out.fragments) sum += f.mass_kg;
  out.fragments.front().mass_kg += parent_mass_kg - out.fines.mass_kg - sum;
  for (Fragment& f : out.fragments) {
    f.volume_m3 = f.mass_kg / density;
    f.equivalent_radius_m = std::cbrt(3.0 * f.volume_m3 / (4.0 * std::numbers::pi));
  }
  return out;
}

}  // namespace rocksweep::engine::breakage

#pragma once
// The design equation of a store (issue 24): incidence and B_r given fragmentation, fitted on the
// replicate groups by results/two_part_fit.hpp, each part kept when the other cannot be fitted.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <rocksweep/results/interval.hpp>
#include <rocksweep/results/job_metrics.hpp>
#include <rocksweep/results/two_part_fit.hpp>

namespace rocksweep::results {

struct DesignEquation {
  double gravity_m_s2 = kStandardGravity;  // E = g H_i of every point
  std::optional<IncidenceFit> incidence;
  std::string incidence_error;  // why there is none, in words
  std::optional<FragmentedBreakageFit> breakage;
  std::string breakage_error;
  std::optional<TwoPartFit> both;  // expected B_r = P x B_r|frag, when both parts fit

  // For charts.json "design_fit": {"form", "fragmented_share", "incidence": fit or {"error"},
  // "breakage_given_fragmentation": fit or {"error"}, "expected": the combination or {"error"},
  // "formula_text"}.
  nlohmann::json toJson() const;
  // The whole formula with every coefficient it uses, or "no fit: REASON".
  std::string formulaText() const;
};

// The points of each part: every group for the incidence (n replicates, k fragmented), the groups
// with at least one fragmented replicate for B_r given fragmentation (its mean and standard error).
std::vector<IncidencePoint> incidencePoints(const std::vector<GroupSummary>& groups, double gravity_m_s2);
std::vector<FragmentedBreakagePoint> fragmentedBreakagePoints(const std::vector<GroupSummary>& groups, double gravity_m_s2);
DesignEquation fitDesignEquation(const std::vector<GroupSummary>& groups, double gravity_m_s2 = kStandardGravity);

// The design equation at (D, H), for predict: {"specific_energy_J_kg", "formula_text", "incidence",
// "breakage_given_fragmentation", "expected"}, each part {"value", "band_95"} or {"error"} (no fit,
// or outside the range it was fitted on: a fit never extrapolates).
nlohmann::json designAt(const DesignEquation& eq, double block_diameter_m, double drop_height_m);

}  // namespace rocksweep::results

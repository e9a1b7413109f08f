#include <rocksweep/results/design_fit.hpp>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <stdexcept>

namespace rocksweep::results {

std::vector<IncidencePoint> incidencePoints(const std::vector<GroupSummary>& groups, double gravity_m_s2) {
  std::vector<IncidencePoint> out;
  for (const auto& g : groups)
    out.push_back(
        {g.block_diameter_m, specificImpactEnergy(g.drop_height_m, gravity_m_s2), g.members.size(), g.fragmented_members.size()});
  return out;
}

std::vector<FragmentedBreakagePoint> fragmentedBreakagePoints(const std::vector<GroupSummary>& groups, double gravity_m_s2) {
  std::vector<FragmentedBreakagePoint> out;
  for (const auto& g : groups) {
    const std::size_t k = g.fragmented_members.size();
    if (k == 0) continue;
    const double se = k > 1 ? g.br_fragmented.stddev / std::sqrt(static_cast<double>(k)) : 0.0;
    out.push_back({g.block_diameter_m, specificImpactEnergy(g.drop_height_m, gravity_m_s2), g.br_fragmented.mean, se, k});
  }
  return out;
}

DesignEquation fitDesignEquation(const std::vector<GroupSummary>& groups, double gravity_m_s2) {
  DesignEquation e;
  e.gravity_m_s2 = gravity_m_s2;
  try {
    e.incidence = fitIncidence(incidencePoints(groups, gravity_m_s2));
  } catch (const std::invalid_argument& x) {
    e.incidence_error = x.what();
  }
  try {
    e.breakage = fitFragmentedBreakage(fragmentedBreakagePoints(groups, gravity_m_s2));
  } catch (const std::invalid_argument& x) {
    e.breakage_error = x.what();
  }
  if (e.incidence && e.breakage) e.both = combineTwoPart(*e.incidence, *e.breakage, gravity_m_s2);
  return e;
}

nlohmann::json DesignEquation::toJson() const {
  nlohmann::json j = {{"form",
                       "P = 1 - exp(-a (d_i/1 m)^b g H_i); B_r|frag = B_inf [1 - exp(-(g H_i (d_i/1 m)^c / E0))]; "
                       "E[B_r] = P x B_r|frag"},
                      {"gravity_m_per_s2", gravity_m_s2},
                      {"formula_text", formulaText()}};
  j["incidence"] = incidence ? incidence->toJson() : nlohmann::json{{"error", incidence_error}};
  j["breakage_given_fragmentation"] = breakage ? breakage->toJson() : nlohmann::json{{"error", breakage_error}};
  if (both) {
    const nlohmann::json b = both->toJson();
    for (const char* k : {"expected", "validity_range_j_per_kg", "block_size_range_m"}) j[k] = b.at(k);
  } else {
    j["expected"] = {{"error", "needs both parts: " + (incidence ? breakage_error : incidence_error)}};
  }
  return j;
}

std::string DesignEquation::formulaText() const {
  if (both) return both->formulaText();
  return "no fit: " + (incidence ? "B_r given fragmentation: " + breakage_error : "incidence: " + incidence_error);
}

nlohmann::json designAt(const DesignEquation& eq, double d, double h) {
  const double e = specificImpactEnergy(h, eq.gravity_m_s2);
  auto range = [](double e_lo, double e_hi, double d_lo, double d_hi) {
    std::ostringstream s;
    s << std::setprecision(4) << "outside the range it was fitted on: g H in [" << e_lo << ", " << e_hi << "] J/kg, d_i in ["
      << d_lo << ", " << d_hi << "] m";
    return s.str();
  };
  auto part = [&](bool fitted, const std::string& error, bool in_range, const std::string& range_text, auto value, auto band) {
    if (!fitted) return nlohmann::json{{"error", "no fit: " + error}};
    if (!in_range) return nlohmann::json{{"error", range_text}};
    const Interval b = band();
    return nlohmann::json{{"value", value()}, {"band_95", {b.low, b.high}}};
  };
  nlohmann::json j = {{"specific_energy_J_kg", e}, {"formula_text", eq.formulaText()}};
  const auto& inc = eq.incidence;
  const auto& brk = eq.breakage;
  j["incidence"] = part(
      inc.has_value(), eq.incidence_error, inc && inc->inRange(d, e),
      inc ? range(inc->e_min, inc->e_max, inc->d_min_m, inc->d_max_m) : "", [&] { return inc->probability(d, e); },
      [&] { return inc->band(d, e); });
  j["breakage_given_fragmentation"] = part(
      brk.has_value(), eq.breakage_error, brk && brk->inRange(d, e),
      brk ? range(brk->e_min, brk->e_max, brk->d_min_m, brk->d_max_m) : "", [&] { return brk->value(d, e); },
      [&] { return brk->band(d, e); });
  const auto& both = eq.both;
  j["expected"] = part(
      both.has_value(), inc ? eq.breakage_error : eq.incidence_error, both && both->inRange(d, e),
      both ? range(std::max(inc->e_min, brk->e_min), std::min(inc->e_max, brk->e_max), std::max(inc->d_min_m, brk->d_min_m),
                   std::min(inc->d_max_m, brk->d_max_m))
           : "",
      [&] { return both->value(d, e); }, [&] { return both->interval(d, e); });
  return j;
}

}  // namespace rocksweep::results

#include <rocksweep/studies/stability.hpp>

#include <rocksweep/common/scene_facts.hpp>

#include <cmath>
#include <numbers>

namespace rocksweep::studies {

namespace {

using nlohmann::json;

// The paper's limestone and Table 2 breakage parameters.
json limestone(double restitution = 0.5) {
  return {{"youngs_modulus_Pa", 52e9},
          {"poisson_ratio", 0.25},
          {"density_kg_m3", 2930.0},
          {"friction", 0.5},
          {"restitution", restitution}};
}
json table2(double d_min_fraction) {
  return {{"d_ref_m", 0.005},    {"e_min_ref_J_kg", 100.0}, {"selection_S_kg_J", 0.002},
          {"t10_max_pct", 47.5}, {"d_min_m", 0.00025},      {"d_min_fraction", d_min_fraction}};
}

json rockfall(double d_m, double h_m, double d_min_fraction) {
  return {{"materials", {{"limestone", limestone()}}}, {"block", {{"diameter_m", d_m}}},         {"drop_height_m", h_m},
          {"breakage", table2(d_min_fraction)},        {"numerics", {{"stiffness_scale", 1.0}}}, {"seed", 7}};
}

StabilityCase make(std::string name, std::string description, json scene) {
  StabilityCase c;
  c.name = std::move(name);
  c.description = std::move(description);
  c.scene = std::move(scene);
  return c;
}

}  // namespace

std::vector<StabilityCase> stabilitySuite(bool quick) {
  // Quick versions keep every regime but coarsen the smallest fragment and shorten runs.
  const double dmin = quick ? 0.25 : 0.1;
  std::vector<StabilityCase> s;

  s.push_back(make("stiff_rock_52GPa", "d 1 m, H 10 m, limestone at full 52 GPa (stiffness_scale 1)",
                   rockfall(quick ? 0.5 : 1.0, 10.0, dmin)));

  {
    // A steel ball (182 GPa) hits a limestone sphere resting on the ground.
    const double r_rock = 0.25, r_steel = quick ? 0.08 : 0.1;
    json sc = {{"materials",
                {{"rock", limestone()},
                 {"steel",
                  {{"youngs_modulus_Pa", 182e9},
                   {"poisson_ratio", 0.3},
                   {"density_kg_m3", 7850.0},
                   {"friction", 0.3},
                   {"restitution", 0.5}}}}},
               {"ground", {{"material", "rock"}}},
               {"particles", json::array({{{"position_m", {0.0, 0.0, r_rock}}, {"radius_m", r_rock}, {"material", "rock"}},
                                          {{"position_m", {0.0, 0.0, 2.0 * r_rock + r_steel}},
                                           {"velocity_m_s", {0.0, 0.0, -20.0}},
                                           {"radius_m", r_steel},
                                           {"material", "steel"},
                                           {"breakable", false}}})},
               {"breakage", table2(0.001)},
               {"numerics", {{"end_time_s", quick ? 0.004 : 0.02}}},
               {"seed", 7}};
    sc["breakage"]["d_min_m"] = quick ? 0.12 : 0.05;  // absolute: a free scene has no block size
    s.push_back(make("steel_impactor_182GPa", "steel ball 182 GPa at 20 m/s onto a resting limestone sphere d 0.5 m", sc));
  }

  {
    json sc = rockfall(0.5, 20.0, dmin);
    sc["materials"]["anvil"] = {
        {"youngs_modulus_Pa", 2e12}, {"poisson_ratio", 0.2}, {"density_kg_m3", 15000.0}, {"friction", 0.5}, {"restitution", 0.5}};
    sc["ground"] = {{"material", "anvil"}};
    sc["block"]["material"] = "limestone";
    s.push_back(make("stiff_ground_2TPa", "d 0.5 m, H 20 m onto a 2 TPa ground (schema maximum modulus)", sc));
  }

  for (double d : {0.5, 4.0}) {
    for (double h : {5.0, 200.0}) {
      const std::string dn = d < 1.0 ? "0.5" : "4";
      const std::string hn = h < 10.0 ? "5" : "200";
      s.push_back(make("corner_d" + dn + "_H" + hn,
                       "Table 4 corner d " + dn + " m, H " + hn + " m (v = " +
                           std::to_string(static_cast<int>(std::lround(std::sqrt(2.0 * common::defaultGravity_m_s2() * h)))) +
                           " m/s)",
                       rockfall(d, h, dmin)));
    }
  }

  {
    // The smallest relative fragment size the schema allows; only the first impact is followed.
    json sc = rockfall(0.5, 5.0, quick ? 0.04 : 0.001);
    sc["numerics"]["end_time_s"] = quick ? 0.0015 : 0.003;
    s.push_back(make("smallest_fragments",
                     quick ? "d_min_fraction 0.04 (quick), first 1.5 ms of the impact"
                           : "d_min_fraction 0.001 (schema minimum), first 3 ms of the impact",
                     sc));
  }

  {
    json sc = rockfall(1.0, 100.0, quick ? 0.08 : 0.02);
    sc["breakage"]["max_fragments_per_event"] = 20000;
    sc["numerics"]["end_time_s"] = quick ? 0.003 : 0.002;
    StabilityCase c = make("many_fragments",
                           quick ? "d 1 m, H 100 m, d_min_fraction 0.08: ~10^2 fragments at once"
                                 : "d 1 m, H 100 m, d_min_fraction 0.02, first 2 ms: several 10^3 fragments at once",
                           sc);
    c.min_fragments = quick ? 100 : 3000;
    s.push_back(c);
  }

  {
    json sc = rockfall(1.0, 20.0, dmin);
    sc["block"]["impact_angle_deg"] = 60.0;
    sc["block"]["angular_velocity_rad_s"] = {0.0, 5.0, 0.0};
    s.push_back(make("oblique_impact", "d 1 m, H 20 m, impact 60 degrees from vertical, spinning", sc));
  }

  {
    // g H = 0.49 J/kg < E_min(0.5 m) = 1 J/kg: nothing may break.
    StabilityCase c = make("too_low_drop", "d 0.5 m, H 0.05 m: below E_min, no breakage allowed", rockfall(0.5, 0.05, dmin));
    c.expect_breakage = false;
    c.single_body_drop = true;
    s.push_back(c);
  }

  for (double e : {0.01, 0.999}) {
    json sc = rockfall(0.5, 5.0, dmin);
    sc.erase("breakage");  // restitution alone: the bounce must respect e
    sc["materials"]["limestone"]["restitution"] = e;
    sc["numerics"]["end_time_s"] = 0.2;  // one bounce: the block is on its way up
    StabilityCase c = make(e < 0.5 ? "restitution_0.01" : "restitution_0.999",
                           std::string("d 0.5 m, H 5 m, no breakage, restitution ") + (e < 0.5 ? "0.01" : "0.999"), sc);
    c.expect_breakage = false;
    c.single_body_drop = true;
    c.expected_restitution = e;
    s.push_back(c);
  }
  return s;
}

}  // namespace rocksweep::studies

#include <rocksweep/engine/breakage/fragment_launch.hpp>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include <Eigen/Geometry>

namespace rocksweep::engine::breakage {
namespace {

constexpr double kDeg = 180.0 / std::numbers::pi;

nlohmann::json numberOrNull(double x) { return std::isfinite(x) ? nlohmann::json(x) : nlohmann::json(nullptr); }

double angleBetween_deg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  // atan2 of |a x b| and a.b: accurate near 0 and 180 degrees, where acos is not.
  return std::atan2(a.cross(b).norm(), a.dot(b)) * kDeg;
}

// Mass-weighted mean, median, p90 and max of values (null for none).
nlohmann::json weightedSummary(const std::vector<std::pair<double, double>>& vw) {
  if (vw.empty()) return nullptr;
  double sum = 0.0, weight = 0.0, top = -std::numeric_limits<double>::infinity();
  for (const auto& [v, w] : vw) sum += v * w, weight += w, top = std::max(top, v);
  return {{"mean", weight > 0.0 ? sum / weight : 0.0},
          {"median", weightedQuantile(vw, 0.5)},
          {"p90", weightedQuantile(vw, 0.9)},
          {"max", top}};
}

}  // namespace

LaunchDirection launchDirection(const Eigen::Vector3d& v, const Eigen::Vector3d& normal, const Eigen::Vector3d& horizontal) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  if (!(v.norm() > 0.0)) return {nan, nan};
  LaunchDirection d;
  d.angle_from_normal_deg = angleBetween_deg(normal, v);
  const Eigen::Vector3d side = normal.cross(horizontal);
  const double x = v.dot(horizontal), y = v.dot(side);
  d.azimuth_deg = x == 0.0 && y == 0.0 ? nan : std::atan2(y, x) * kDeg;
  if (d.azimuth_deg == -180.0) d.azimuth_deg = 180.0;  // (-180, 180]
  return d;
}

double weightedQuantile(std::vector<std::pair<double, double>> value_weight, double q) {
  if (value_weight.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(value_weight.begin(), value_weight.end());
  double total = 0.0;
  for (const auto& [v, w] : value_weight) total += w;
  double cum = 0.0;
  for (const auto& [v, w] : value_weight) {
    cum += w;
    if (cum >= q * total) return v;
  }
  return value_weight.back().first;
}

Eigen::Vector3d equivalentBoxDimensions_m(const Eigen::Vector3d& principal_moments_kg_m2, double mass_kg) {
  Eigen::Vector3d i = principal_moments_kg_m2;
  std::sort(i.data(), i.data() + 3);  // I_a <= I_b <= I_c: the longest edge lies along I_a's axis
  const auto edge = [&](double sq) { return std::sqrt(std::max(0.0, 6.0 * sq / mass_kg)); };
  return {edge(i[1] + i[2] - i[0]), edge(i[0] + i[2] - i[1]), edge(i[0] + i[1] - i[2])};
}

nlohmann::json launchStatistics(const std::vector<LaunchedFragment>& fragments, double block_mass_kg, double impact_speed_m_s,
                                const Eigen::Vector3d& normal, const Eigen::Vector3d& horizontal) {
  double mass = 0.0, free_mass = 0.0;
  std::size_t free_count = 0, at_rest = 0;
  std::vector<std::pair<double, double>> speed, ratio, angle;
  Eigen::Vector3d dir_sum = Eigen::Vector3d::Zero(), azimuth_sum = Eigen::Vector3d::Zero();
  double moving_mass = 0.0;
  for (const LaunchedFragment& f : fragments) {
    mass += f.mass_kg;
    if (f.free) ++free_count, free_mass += f.mass_kg;
    const double s = f.velocity_m_s.norm();
    speed.emplace_back(s, f.mass_kg);
    if (impact_speed_m_s > 0.0) ratio.emplace_back(s / impact_speed_m_s, f.mass_kg);
    if (!(s > 0.0)) {
      ++at_rest;
      continue;
    }
    angle.emplace_back(angleBetween_deg(normal, f.velocity_m_s), f.mass_kg);
    dir_sum += f.mass_kg * f.velocity_m_s / s;
    moving_mass += f.mass_kg;
    const Eigen::Vector3d flat = f.velocity_m_s - f.velocity_m_s.dot(normal) * normal;
    if (flat.norm() > 0.0) azimuth_sum += f.mass_kg * flat / flat.norm();
  }
  nlohmann::json j = {{"count", fragments.size()},
                      {"mass_kg", mass},
                      {"mass_fraction_of_block", block_mass_kg > 0.0 ? mass / block_mass_kg : 0.0},
                      {"free_count", free_count},
                      {"free_mass_fraction", mass > 0.0 ? free_mass / mass : 0.0},
                      {"at_rest_count", at_rest},
                      {"speed_m_s", weightedSummary(speed)},
                      {"speed_ratio", weightedSummary(ratio)},
                      {"angle_from_normal_deg", weightedSummary(angle)}};
  nlohmann::json mean_dir = nullptr, azimuth = nullptr, cone = nullptr;
  if (moving_mass > 0.0 && dir_sum.norm() > 0.0) {
    const Eigen::Vector3d u = dir_sum.normalized();
    const LaunchDirection d = launchDirection(u, normal, horizontal);
    mean_dir = {{"unit_vector", {u.x(), u.y(), u.z()}},
                {"angle_from_normal_deg", numberOrNull(d.angle_from_normal_deg)},
                {"azimuth_deg", numberOrNull(d.azimuth_deg)},
                {"resultant_length", dir_sum.norm() / moving_mass}};
    std::vector<std::pair<double, double>> off_axis;
    for (const LaunchedFragment& f : fragments)
      if (f.velocity_m_s.norm() > 0.0) off_axis.emplace_back(angleBetween_deg(u, f.velocity_m_s), f.mass_kg);
    cone = weightedQuantile(off_axis, 0.9);
  }
  if (moving_mass > 0.0 && azimuth_sum.norm() > 0.0) {
    const LaunchDirection d = launchDirection(azimuth_sum, normal, horizontal);
    azimuth = {{"mean_deg", numberOrNull(d.azimuth_deg)}, {"resultant_length", azimuth_sum.norm() / moving_mass}};
  }
  j["mean_direction"] = std::move(mean_dir);
  j["azimuth"] = std::move(azimuth);
  j["cone_half_angle_90_deg"] = std::move(cone);
  j["cone_about_normal_half_angle_90_deg"] =
      angle.empty() ? nlohmann::json(nullptr) : nlohmann::json(weightedQuantile(angle, 0.9));
  return j;
}

void FragmentLaunch::initialize(BreakageHost& host, BreakageColumns& col) {
  ParticleStore& s = host.particles();
  state_ = s.addColumn("launch_state", kPending);
  lineage_ = s.addColumn("launch_lineage_first_impact", 0.0);
  first_ = s.addColumn("launch_first_impact", 0.0);
  vx_ = s.addColumn("launch_vx_m_s", 0.0);
  vy_ = s.addColumn("launch_vy_m_s", 0.0);
  vz_ = s.addColumn("launch_vz_m_s", 0.0);
  time_ = s.addColumn("launch_time_s", 0.0);
  kinetic_ = s.addColumn("launch_kinetic_J", 0.0);
  col.inherited.push_back(lineage_);
  const auto state = s.column(state_);
  const auto lineage = s.column(lineage_);
  const auto breakable = s.breakable();
  Eigen::Vector3d momentum = Eigen::Vector3d::Zero();
  std::vector<std::size_t> block;
  for (std::size_t i = 0; i < s.size(); ++i) {
    state[i] = breakable[i] ? kInitialUntouched : kInitialLeft;
    lineage[i] = breakable[i] ? 1.0 : 0.0;
    if (!breakable[i]) continue;
    block.push_back(i);
    block_mass_ += s.mass()[i];
    momentum += s.mass()[i] * s.velocity()[i];
  }
  if (block_mass_ > 0.0) impact_velocity_ = momentum / block_mass_;
  impact_speed_ = impact_velocity_.norm();
  const Eigen::Vector3d flat = impact_velocity_ - impact_velocity_.dot(normal_) * normal_;
  if (flat.norm() > 1e-12 * std::max(impact_speed_, 1e-300)) horizontal_ = flat.normalized();
  initial_stored_J_ = host.storedEnergy_J();
  initial_kinetic_J_ = host.kineticEnergy_J(block);
}

FragmentLaunch::Snapshot FragmentLaunch::snapshotNow(const BreakageHost& host, double time_s, const EventTotals& totals) const {
  Snapshot at;
  at.taken = true;
  at.time_s = time_s;
  at.stored_J = host.storedEnergy_J();
  for (const auto& item : totals.energyItems()) at.items_J += item.second;
  at.fracture_J = totals.fracture_J;
  return at;
}

void FragmentLaunch::track(BreakageHost& host, double time_s, const EventTotals& totals,
                           const std::function<bool(std::size_t)>& may_break) {
  ParticleStore& s = host.particles();
  const std::size_t n = s.size();
  const auto v = s.velocity();
  // The running maximum over every fragment there is (squared: no root per particle and step).
  const auto generation = s.generation();
  for (std::size_t i = 0; i < n; ++i)
    if (generation[i] > 0 && v[i].squaredNorm() > max_speed2_) max_speed2_ = v[i].squaredNorm(), max_speed_time_ = time_s;
  // Nothing to watch until an event appends particles (fresh stable ids): the common case once
  // every fragment has left costs one comparison.
  if (!watching_ && s.nextId() == seen_next_id_) return;
  seen_next_id_ = s.nextId();
  const auto state = s.column(state_);
  // Which particles are watched this step; the contact scan runs only when one of them is off the
  // ground (a fragment lying on the ground touches something without it).
  std::vector<std::uint8_t>& watched = watched_;
  watched.assign(n, 0);
  bool scan = false;
  watching_ = false;
  for (std::size_t i = 0; i < n; ++i) {
    const double st = state[i];
    const bool open = st == kPending || st == kInitialUntouched || st == kInitialTouching;
    watching_ = watching_ || open;
    if (!open || (st != kPending && !may_break(i))) continue;
    watched[i] = host.touchesGround(i) ? 2 : 1;
    scan = scan || watched[i] == 1;
  }
  if (!watching_) return;
  const std::vector<std::uint8_t> touching = scan ? host.touchingMask() : std::vector<std::uint8_t>();
  const auto lineage = s.column(lineage_);
  const auto first = s.column(first_);
  bool launched_first = false;
  for (std::size_t i = 0; i < n; ++i) {
    if (!watched[i]) continue;
    const double st = state[i];
    const bool touches = watched[i] == 2 || touching[i];
    if (st == kInitialUntouched) {
      if (touches) state[i] = kInitialTouching;
    } else if (st == kInitialTouching) {
      // Left its first contact episode: fragments of a later event are not the first impact's.
      if (!touches) state[i] = kInitialLeft, lineage[i] = 0.0;
    } else {
      first[i] = lineage[i];
      if (touches) continue;
      state[i] = kLaunched;
      s.column(vx_)[i] = v[i].x(), s.column(vy_)[i] = v[i].y(), s.column(vz_)[i] = v[i].z();
      s.column(time_)[i] = time_s;
      const std::size_t one[1] = {i};
      s.column(kinetic_)[i] = host.kineticEnergy_J(one);
      launched_first = launched_first || first[i] == 1.0;
      lineage[i] = 0.0;  // it left: what breaks off it later is a later impact's
    }
  }
  if (launched_first) first_end_ = snapshotNow(host, time_s, totals);
}

LaunchedFragment FragmentLaunch::fragment(const BreakageHost& host, std::size_t i) const {
  const ParticleStore& s = host.particles();
  LaunchedFragment f;
  f.mass_kg = s.mass()[i];
  f.free = s.column(state_)[i] == kLaunched;
  if (f.free) {
    f.velocity_m_s = {s.column(vx_)[i], s.column(vy_)[i], s.column(vz_)[i]};
    f.kinetic_J = s.column(kinetic_)[i];
    f.first_impact = s.column(first_)[i] == 1.0;
  } else {
    f.velocity_m_s = s.velocity()[i];
    const std::size_t one[1] = {i};
    f.kinetic_J = host.kineticEnergy_J(one);
    f.first_impact = s.column(lineage_)[i] == 1.0;
  }
  return f;
}

void FragmentLaunch::addFragmentKeys(nlohmann::json& entry, const BreakageHost& host, std::size_t i) const {
  const ParticleStore& s = host.particles();
  entry["generation"] = s.generation()[i];
  if (s.isPolyhedron(i)) {
    entry["shape"] = "polyhedron";
    const Eigen::Vector3d abc = equivalentBoxDimensions_m(s.principalInertia()[i], s.mass()[i]);
    entry["principal_dimensions_m"] = {abc.x(), abc.y(), abc.z()};
  } else {
    entry["shape"] = "sphere";
  }
  const double st = s.column(state_)[i];
  if (st != kPending && st != kLaunched) return;  // an initial particle: not launched by an event
  const LaunchedFragment f = fragment(host, i);
  const LaunchDirection d = launchDirection(f.velocity_m_s, normal_, horizontal_);
  const double speed = f.velocity_m_s.norm();
  entry["launch_velocity_m_s"] = {f.velocity_m_s.x(), f.velocity_m_s.y(), f.velocity_m_s.z()};
  entry["launch_speed_m_s"] = speed;
  entry["launch_speed_ratio"] = impact_speed_ > 0.0 ? nlohmann::json(speed / impact_speed_) : nlohmann::json(nullptr);
  entry["launch_angle_from_normal_deg"] = numberOrNull(d.angle_from_normal_deg);
  entry["launch_azimuth_deg"] = numberOrNull(d.azimuth_deg);
  entry["launch_time_s"] = f.free ? s.column(time_)[i] : host.time_s();
  entry["launch_free"] = f.free;
  entry["first_impact"] = f.first_impact;
}

nlohmann::json FragmentLaunch::energySplit(const std::vector<LaunchedFragment>& set, const Snapshot& at) const {
  // The partition reference = fracture + fines_and_release + dissipated + stored (to the ledger's
  // balance error) holds at one instant; the fragments' launch energy is each at its own launch.
  double kinetic = 0.0;
  for (const LaunchedFragment& f : set)
    if (f.free) kinetic += f.kinetic_J;
  const double e0 = initial_stored_J_;
  const double fines = at.items_J - at.fracture_J;
  const double dissipated = e0 - at.stored_J - at.items_J;
  const auto share = [&](double x) { return e0 > 0.0 ? x / e0 : 0.0; };
  return {{"time_s", at.time_s},
          {"reference_J", e0},
          {"block_kinetic_J", initial_kinetic_J_},
          {"fracture_J", at.fracture_J},
          {"fines_and_release_J", fines},
          {"dissipated_J", dissipated},
          {"stored_J", at.stored_J},
          {"fragments_launch_kinetic_J", kinetic},
          {"fractions",
           {{"fracture", share(at.fracture_J)},
            {"fines_and_release", share(fines)},
            {"dissipated", share(dissipated)},
            {"stored", share(at.stored_J)},
            {"fragments_launch_kinetic", share(kinetic)}}}};
}

nlohmann::json FragmentLaunch::block(const BreakageHost& host, const std::vector<std::size_t>& indices,
                                     const EventTotals& totals) const {
  const ParticleStore& s = host.particles();
  std::vector<LaunchedFragment> all, first;
  for (const std::size_t i : indices) {
    const double st = s.column(state_)[i];
    if (st != kPending && st != kLaunched) continue;
    all.push_back(fragment(host, i));
    if (all.back().first_impact) first.push_back(all.back());
  }
  if (all.empty()) return nullptr;
  const Snapshot end = snapshotNow(host, host.time_s(), totals);
  nlohmann::json j = {{"impact_velocity_m_s", {impact_velocity_.x(), impact_velocity_.y(), impact_velocity_.z()}},
                      {"impact_speed_m_s", impact_speed_},
                      {"ground_normal", {normal_.x(), normal_.y(), normal_.z()}},
                      {"azimuth_reference", {horizontal_.x(), horizontal_.y(), horizontal_.z()}},
                      {"max_fragment_speed_m_s", std::sqrt(max_speed2_)},
                      {"max_fragment_speed_time_s", max_speed_time_},
                      {"max_fragment_speed_ratio",
                       impact_speed_ > 0.0 ? nlohmann::json(std::sqrt(max_speed2_) / impact_speed_) : nlohmann::json(nullptr)}};
  j["first_impact"] = launchStatistics(first, block_mass_, impact_speed_, normal_, horizontal_);
  j["first_impact"]["energy_split"] = energySplit(first, first_end_.taken ? first_end_ : end);
  j["all"] = launchStatistics(all, block_mass_, impact_speed_, normal_, horizontal_);
  j["all"]["energy_split"] = energySplit(all, end);
  return j;
}

}  // namespace rocksweep::engine::breakage

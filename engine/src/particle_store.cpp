#include <rocksweep/engine/particle_store.hpp>

#include <algorithm>
#include <stdexcept>

namespace rocksweep::engine {

std::size_t ParticleStore::append(const ParticleInit& p) {
  if (!(p.radius_m > 0.0) || !(p.mass_kg > 0.0)) {
    throw std::invalid_argument("ParticleStore::append: radius and mass must be positive");
  }
  id_.push_back(next_id_++);
  position_.push_back(p.position_m);
  velocity_.push_back(p.velocity_m_s);
  angular_velocity_.push_back(p.angular_velocity_rad_s);
  force_.push_back(Vec3::Zero());
  torque_.push_back(Vec3::Zero());
  radius_.push_back(p.radius_m);
  mass_.push_back(p.mass_kg);
  inv_mass_.push_back(1.0 / p.mass_kg);
  inv_inertia_.push_back(1.0 / (p.inertia_kg_m2 > 0.0 ? p.inertia_kg_m2 : 0.4 * p.mass_kg * p.radius_m * p.radius_m));
  material_.push_back(p.material);
  generation_.push_back(p.generation);
  breakable_.push_back(p.breakable ? 1 : 0);
  for (std::size_t c = 0; c < extra_.size(); ++c) extra_[c].push_back(extra_defaults_[c]);
  return id_.size() - 1;
}

namespace {
template <class T>
void compact(std::vector<T>& v, const std::vector<std::int64_t>& map, std::size_t kept) {
  for (std::size_t i = 0; i < map.size(); ++i) {
    if (map[i] >= 0) v[static_cast<std::size_t>(map[i])] = v[i];
  }
  v.resize(kept);
}
}  // namespace

std::vector<std::int64_t> ParticleStore::remove(std::span<const std::size_t> indices) {
  const std::size_t n = size();
  std::vector<std::int64_t> map(n, 0);
  for (std::size_t i : indices) {
    if (i >= n) throw std::out_of_range("ParticleStore::remove: index out of range");
    map[i] = -1;
  }
  std::int64_t next = 0;
  for (std::size_t i = 0; i < n; ++i) {
    if (map[i] >= 0) map[i] = next++;
  }
  const auto kept = static_cast<std::size_t>(next);
  compact(id_, map, kept);
  compact(position_, map, kept);
  compact(velocity_, map, kept);
  compact(angular_velocity_, map, kept);
  compact(force_, map, kept);
  compact(torque_, map, kept);
  compact(radius_, map, kept);
  compact(mass_, map, kept);
  compact(inv_mass_, map, kept);
  compact(inv_inertia_, map, kept);
  compact(material_, map, kept);
  compact(generation_, map, kept);
  compact(breakable_, map, kept);
  for (auto& column : extra_) compact(column, map, kept);
  return map;
}

namespace {
template <class T>
void permuteVector(std::vector<T>& v, std::span<const std::uint32_t> order, std::vector<T>& scratch) {
  scratch.resize(order.size());
  for (std::size_t k = 0; k < order.size(); ++k) scratch[k] = v[order[k]];
  v.swap(scratch);
}
}  // namespace

void ParticleStore::permute(std::span<const std::uint32_t> order) {
  if (order.size() != size()) throw std::invalid_argument("ParticleStore::permute: wrong size");
  std::vector<std::uint64_t> su;
  std::vector<Vec3> sv;
  std::vector<double> sd;
  std::vector<int> si;
  std::vector<std::uint8_t> sb;
  permuteVector(id_, order, su);
  permuteVector(position_, order, sv);
  permuteVector(velocity_, order, sv);
  permuteVector(angular_velocity_, order, sv);
  permuteVector(force_, order, sv);
  permuteVector(torque_, order, sv);
  permuteVector(radius_, order, sd);
  permuteVector(mass_, order, sd);
  permuteVector(inv_mass_, order, sd);
  permuteVector(inv_inertia_, order, sd);
  permuteVector(material_, order, si);
  permuteVector(generation_, order, si);
  permuteVector(breakable_, order, sb);
  for (auto& column : extra_) permuteVector(column, order, sd);
}

void ParticleStore::reserve(std::size_t n) {
  id_.reserve(n);
  position_.reserve(n);
  velocity_.reserve(n);
  angular_velocity_.reserve(n);
  force_.reserve(n);
  torque_.reserve(n);
  radius_.reserve(n);
  mass_.reserve(n);
  inv_mass_.reserve(n);
  inv_inertia_.reserve(n);
  material_.reserve(n);
  generation_.reserve(n);
  breakable_.reserve(n);
  for (auto& column : extra_) column.reserve(n);
}

std::size_t ParticleStore::addColumn(const std::string& name, double default_value) {
  const auto found = findColumn(name);
  if (found >= 0) return static_cast<std::size_t>(found);
  extra_names_.push_back(name);
  extra_defaults_.push_back(default_value);
  extra_.emplace_back(size(), default_value);
  return extra_.size() - 1;
}

std::int64_t ParticleStore::findColumn(const std::string& name) const {
  const auto it = std::find(extra_names_.begin(), extra_names_.end(), name);
  return it == extra_names_.end() ? -1 : static_cast<std::int64_t>(it - extra_names_.begin());
}

std::int64_t ParticleStore::indexOf(std::uint64_t id) const {
  const auto it = std::find(id_.begin(), id_.end(), id);
  return it == id_.end() ? -1 : static_cast<std::int64_t>(it - id_.begin());
}

}  // namespace rocksweep::engine

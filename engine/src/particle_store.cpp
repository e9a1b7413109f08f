#include <rocksweep/engine/particle_store.hpp>

#include <algorithm>
#include <stdexcept>

namespace rocksweep::engine {

void ParticleStore::enablePolyhedra() {
  polyhedra_ = true;
  const std::size_t n = size();
  shape_.assign(n, -1);
  orientation_.assign(n, Quat::Identity());
  angular_momentum_.assign(n, Vec3::Zero());
  principal_inertia_.resize(n);
  for (std::size_t i = 0; i < n; ++i) principal_inertia_[i] = Vec3::Constant(1.0 / inv_inertia_[i]);
}

std::size_t ParticleStore::append(const ParticleInit& p) {
  if (p.polyhedron) return appendPolyhedron(p);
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
  for (auto& column : typed_) column->appendDefault();
  if (polyhedra_) {
    shape_.push_back(-1);
    orientation_.push_back(Quat::Identity());
    angular_momentum_.push_back(Vec3::Zero());
    principal_inertia_.push_back(Vec3::Constant(1.0 / inv_inertia_.back()));
  }
  return id_.size() - 1;
}

std::size_t ParticleStore::appendPolyhedron(const ParticleInit& p) {
  const shape::ConvexPolyhedron& s = *p.polyhedron;
  if (!(p.mass_kg > 0.0) || !(s.volume_m3() > 0.0)) {
    throw std::invalid_argument("ParticleStore::append: a polyhedron needs a positive mass and volume");
  }
  if (!polyhedra_) enablePolyhedra();
  // One table entry per distinct shape object (particles built from one shape share it).
  std::int32_t index = -1;
  if (!shapes_.empty() && shapes_.back() == p.polyhedron) index = static_cast<std::int32_t>(shapes_.size() - 1);
  if (index < 0) {
    index = static_cast<std::int32_t>(shapes_.size());
    shapes_.push_back(p.polyhedron);
  }
  const Vec3 inertia = (p.mass_kg / s.volume_m3()) * s.principalInertiaPerDensity_m5();
  const Quat q = p.orientation.normalized();
  id_.push_back(next_id_++);
  position_.push_back(p.position_m);
  velocity_.push_back(p.velocity_m_s);
  angular_velocity_.push_back(p.angular_velocity_rad_s);
  force_.push_back(Vec3::Zero());
  torque_.push_back(Vec3::Zero());
  radius_.push_back(s.boundingRadius_m());
  mass_.push_back(p.mass_kg);
  inv_mass_.push_back(1.0 / p.mass_kg);
  inv_inertia_.push_back(1.0 / inertia.maxCoeff());
  material_.push_back(p.material);
  generation_.push_back(p.generation);
  breakable_.push_back(p.breakable ? 1 : 0);
  for (std::size_t c = 0; c < extra_.size(); ++c) extra_[c].push_back(extra_defaults_[c]);
  for (auto& column : typed_) column->appendDefault();
  shape_.push_back(index);
  orientation_.push_back(q);
  principal_inertia_.push_back(inertia);
  // L = R I R^T omega
  angular_momentum_.push_back(q * inertia.cwiseProduct(q.conjugate() * p.angular_velocity_rad_s));
  return id_.size() - 1;
}

double ParticleStore::rotationalEnergy_J(std::size_t i) const {
  if (isPolyhedron(i)) {
    const Vec3 lb = orientation_[i].conjugate() * angular_momentum_[i];
    return 0.5 * lb.dot(lb.cwiseQuotient(principal_inertia_[i]));
  }
  return 0.5 * angular_velocity_[i].squaredNorm() / inv_inertia_[i];
}

Vec3 ParticleStore::spinMomentum(std::size_t i) const {
  if (isPolyhedron(i)) return angular_momentum_[i];
  return angular_velocity_[i] / inv_inertia_[i];
}

void ParticleStore::setAngularVelocity(std::size_t i, const Vec3& omega) {
  angular_velocity_[i] = omega;
  if (isPolyhedron(i)) {
    const Quat& q = orientation_[i];
    angular_momentum_[i] = q * principal_inertia_[i].cwiseProduct(q.conjugate() * omega);
  }
}

Eigen::Matrix3d ParticleStore::inertiaWorld(std::size_t i) const {
  if (!isPolyhedron(i)) return Eigen::Matrix3d::Identity() / inv_inertia_[i];
  const Eigen::Matrix3d r = orientation_[i].toRotationMatrix();
  return r * principal_inertia_[i].asDiagonal() * r.transpose();
}

void ParticleStore::dropUnusedShapes() {
  // Broken parents leave their shapes behind: drop them once they are the larger part of the table.
  std::vector<std::int32_t> remap(shapes_.size(), -1);
  for (std::int32_t k : shape_)
    if (k >= 0) remap[static_cast<std::size_t>(k)] = 0;
  std::size_t used = 0;
  for (std::int32_t r : remap) used += r == 0 ? 1 : 0;
  if (2 * used > shapes_.size() || shapes_.size() < 64) return;
  std::size_t next = 0;
  for (std::size_t k = 0; k < shapes_.size(); ++k) {
    if (remap[k] < 0) continue;
    remap[k] = static_cast<std::int32_t>(next);
    shapes_[next++] = std::move(shapes_[k]);
  }
  shapes_.resize(next);
  for (std::int32_t& k : shape_)
    if (k >= 0) k = remap[static_cast<std::size_t>(k)];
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
  for (auto& column : typed_) column->compact(map, kept);
  if (polyhedra_) {
    compact(shape_, map, kept);
    compact(orientation_, map, kept);
    compact(angular_momentum_, map, kept);
    compact(principal_inertia_, map, kept);
    dropUnusedShapes();
  }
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
  for (auto& column : typed_) column->permute(order);
  if (polyhedra_) {
    std::vector<std::int32_t> s32;
    std::vector<Quat> sq;
    permuteVector(shape_, order, s32);
    permuteVector(orientation_, order, sq);
    permuteVector(angular_momentum_, order, sv);
    permuteVector(principal_inertia_, order, sv);
  }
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
  for (auto& column : typed_) column->reserve(n);
  if (polyhedra_) {
    shape_.reserve(n);
    orientation_.reserve(n);
    angular_momentum_.reserve(n);
    principal_inertia_.reserve(n);
  }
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

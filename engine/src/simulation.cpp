#include <rocksweep/engine/simulation.hpp>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include <rocksweep/engine/contact/chain_relaxation.hpp>
#include <rocksweep/engine/contact/contact_queries.hpp>
#include <rocksweep/engine/contact/pass_through.hpp>
#include <rocksweep/engine/contact/sphere_kernels.hpp>
#include <rocksweep/engine/contact_law.hpp>
#include <rocksweep/engine/integrate/sleeping.hpp>
#include <rocksweep/engine/integrate/time_step.hpp>
#include <rocksweep/engine/integrate/verlet.hpp>
#include <rocksweep/engine/snapshot_writer.hpp>

#include "breakage/simulation_host.hpp"

namespace rocksweep::engine {

namespace {
constexpr std::uint64_t kCheckInterval = 50;  // steps between energy / stability / stop checks
constexpr double kSlopeHeldFraction = 0.01;   // of the weight: held on a slope (heldRule)
}  // namespace

const char* toString(StopReason r) {
  switch (r) {
    case StopReason::kNone:
      return "none";
    case StopReason::kEndTime:
      return "end_time";
    case StopReason::kMaxSteps:
      return "max_steps";
    case StopReason::kAtRest:
      return "at_rest";
    case StopReason::kNoFurtherBreakage:
      return "no_further_breakage";
    case StopReason::kFailed:
      return "failed";
  }
  return "none";
}

Simulation::Simulation(SceneConfig config)
    : config_(std::move(config)), host_(std::make_unique<SimulationHost>(*this)), rng_(config_.seed) {
  contact_setup_.pairs = &config_.pairs;
  contact_setup_.has_ground = config_.has_ground;
  contact_setup_.ground_z_m = config_.ground_z_m;
  contact_setup_.ground_material = config_.ground_material;
  contact_setup_.ground_compliance_split = config_.ground_work_split == GroundWorkSplit::kCompliance;
  contact_setup_.gravity = config_.gravity;
  contact_setup_.gravity_m_s2 = config_.gravity_m_s2;
  store_.reserve(config_.particles.size());
  double r_max = 0.0;
  for (const auto& p : config_.particles) {
    store_.append(p);
    r_max = std::max(r_max, p.radius_m);
  }
  config_.particles.clear();  // the store owns the particles now
  config_.particles.shrink_to_fit();
  cols_.x_at_build = store_.addTypedColumn<Vec3>(Vec3::Zero());
  cols_.ground_history = store_.addTypedColumn<PairState>();
  cols_.ground_active = store_.addTypedColumn<std::uint8_t>(0);
  if (config_.rolling_resistance) cols_.rolling_torque = store_.addTypedColumn<Vec3>(Vec3::Zero());
  shapes_ = store_.hasPolyhedra();
  if (shapes_) {
    poly_.emplace();
    cols_.shape_ground = store_.addTypedColumn<ShapeContact>();
    cols_.world = store_.addTypedColumn<shape::WorldPolyhedron>();
    cols_.inv_inertia_world = store_.addTypedColumn<Eigen::Matrix3d>(Eigen::Matrix3d::Zero());
    poly_->refresh(store_);
  }
  skin_ = config_.numerics.skin_fraction * r_max;
  fixed_dt_ = config_.numerics.dt_s.has_value();
  end_time_ = config_.numerics.end_time_s.value_or(std::numeric_limits<double>::infinity());
  max_steps_ = config_.numerics.max_steps.value_or(std::numeric_limits<std::uint64_t>::max());
  sleep_speed_ =
      config_.numerics.sleep_speed_m_s.value_or(config_.rockfall ? 5e-3 * config_.rockfall_info.impact_speed_m_s : 0.0);
  if (sleep_speed_ > 0.0) {
    cols_.asleep = store_.addTypedColumn<std::uint8_t>(0);
    cols_.calm = store_.addTypedColumn<std::uint8_t>(0);
  }
  updateTimeStep(true);
  rebuildNeighbors();
  if (shapes_) updateTimeStep(true);  // the polyhedral step takes the list's pairs
  computeForces(false);
  excess_initial_J_ = kineticExcess_J();
  excess_jumps_J_ = 0.0;  // the steps set above saw no forces yet
  initial_energy_ = energy().stored_J();
}

double Simulation::kineticExcess_J() const {
  return halfStepKineticExcess_J(store_, sleep_speed_ > 0.0 ? store_.column(cols_.asleep).data() : nullptr,
                                 cols_.rolling_torque.valid() ? store_.column(cols_.rolling_torque).data() : nullptr, dt_);
}

Simulation::~Simulation() = default;

BreakageHost& Simulation::host() { return *host_; }
const BreakageHost& Simulation::host() const { return *host_; }

void Simulation::setBreakageHook(std::unique_ptr<BreakageHook> hook) {
  hook_ = std::move(hook);
  if (!hook_) return;
  if (!cols_.loading_work.valid()) {
    cols_.loading_work = store_.addTypedColumn<double>(0.0);
    cols_.max_contact_work = store_.addTypedColumn<double>(0.0);
    cols_.max_contact_point = store_.addTypedColumn<Vec3>(Vec3::Zero());
  }
  clearLoadingBooks();
  hook_->initialize(*host_);
  updateBreakageActivity();
}

void Simulation::closeLoadingEpisodes() {
  // A last call without loading work closes every open loading episode in the hook.
  auto load = store_.column(cols_.loading_work);
  auto maxw = store_.column(cols_.max_contact_work);
  std::fill(load.begin(), load.end(), 0.0);
  std::fill(maxw.begin(), maxw.end(), 0.0);
  BreakageStepData data;
  data.time_s = time_;
  data.dt_s = dt_;
  data.step = steps_;
  data.loading_work_J = load;
  data.max_contact_work_J = maxw;
  data.max_contact_point_m = store_.column(cols_.max_contact_point);
  data.episodes_end = true;
  hook_->afterStep(*host_, data);
}

void Simulation::clearLoadingBooks() {
  auto load = store_.column(cols_.loading_work);
  auto maxw = store_.column(cols_.max_contact_work);
  auto maxp = store_.column(cols_.max_contact_point);
  std::fill(load.begin(), load.end(), 0.0);
  std::fill(maxw.begin(), maxw.end(), 0.0);
  std::fill(maxp.begin(), maxp.end(), Vec3::Zero());
}

void Simulation::updateBreakageActivity() {
  if (!hook_) return;
  // Energy a loading episode could at most deliver: everything that can still move or spring
  // back (a particle's own kinetic + potential energy is no bound: a drop-weight grain at rest
  // breaks from the ball's energy).
  const auto x = store_.position();
  const auto r = store_.radius();
  const auto m = store_.mass();
  double available = elasticEnergyAll();
  for (std::size_t i = 0; i < store_.size(); ++i) {
    available += kineticOf(i);
    if (config_.has_ground) available += m[i] * config_.gravity_m_s2 * std::max(0.0, x[i].z() - r[i] - config_.ground_z_m);
  }
  // An infinite slope bounds nothing: a piece sliding or rolling down it may gain any energy.
  if (config_.has_ground && config_.gravity.tilted()) available = std::numeric_limits<double>::infinity();
  const bool any = hook_->anyCanBreak(available, *host_);
  if (breakage_active_ && !any) closeLoadingEpisodes();
  breakage_active_ = any;
}

void Simulation::fail(std::string reason) {
  if (failure_.empty()) failure_ = std::move(reason);
  stop_reason_ = StopReason::kFailed;
}

void Simulation::spatialSort() {
  // Not while breakage is active (the step's breakage data is indexed by particle); the hook keeps
  // its per-particle state in store columns, which permute() carries. A pile with a breakage block
  // no grain can use ran 1.22x slower than without one while this was off.
  if ((hook_ && breakage_active_) || store_.size() < 1024) return;
  sorter_.sort(store_.position(), store_.radius(), skin_);
  store_.permute(sorter_.order());  // every per-particle column, the engine's own included
  if (shapes_) poly_->refresh(store_);
  nl_.permute(sorter_.inverse());
}

void Simulation::rebuildNeighbors() {
  // Every 20th rebuild re-sorts the particles in space first (cache locality).
  if (nl_.builds() % 20 == 0) spatialSort();
  nl_.build(store_.position(), store_.radius(), skin_);
  const auto x = store_.position();
  std::copy(x.begin(), x.end(), store_.column(cols_.x_at_build).begin());
  if (shapes_) poly_->rebuildPairs(store_, nl_);
}

TimeStepBounds Simulation::timeStepBounds() const {
  if (shapes_ && nl_.builds() > 0)
    return local_dt_.bounds(store_, config_.materials, contact_setup_, nl_, normalEnergyPerParticle_J(contacts()));
  return engine::timeStepBounds(store_, config_.materials, contact_setup_);
}

void Simulation::updateTimeStep(bool full) {
  const double dt_old = dt_;
  if (fixed_dt_) {
    dt_ = *config_.numerics.dt_s;
  } else if (shapes_ && nl_.builds() > 0) {
    if (full || !local_dt_.holds(store_, nl_, dt_))
      dt_ = local_dt_.recompute_s(store_, config_.materials, contact_setup_, nl_, normalEnergyPerParticle_J(contacts()),
                                  config_.numerics.dt_fraction, full, dt_);
  } else {
    dt_ = nextTimeStep_s(store_, config_.materials, contact_setup_, config_.numerics.dt_fraction, full, dt_, dt_speed_ref_);
  }
  if (dt_ != dt_old && dt_old > 0.0 && !in_replace_) {
    const double now = kineticExcess_J();  // the excess scales with dt^2
    excess_jumps_J_ += now - now * (dt_old / dt_) * (dt_old / dt_);
  }
}

void Simulation::step() {
  const std::size_t n = store_.size();
  const double dt = dt_;
  const double half = 0.5 * dt;
  const DriftSummary drift =
      kickAndDrift(store_, store_.column(cols_.x_at_build), asleepFlags(), rollingTorque(), dt, friction_J_);
  sleeping_particle_steps_ += drift.sleeping_particle_steps;
  // A pair's separation changed by |d_i - d_j|, bounded both by 2 max|d| (the classic skin/2
  // rule) and by the extent of the displacement box |d_hi - d_lo| (Galilean invariant: a group
  // moving together, e.g. in free fall, needs no rebuild). The list is stale only when both
  // bounds exceed the skin. Ground contacts do not use the list.
  const bool moved = 4.0 * drift.max_displacement2_m2 > skin_ * skin_ &&
                     (!config_.numerics.galilean_rebuild || n == 0 ||
                      (drift.displacement_hi - drift.displacement_lo).squaredNorm() > skin_ * skin_);
  // Polyhedra: the angular-momentum half kick and the free rotation replace the omega update
  // above (NO_SQUISH, docs/POLYHEDRA.md §2).
  if (shapes_) kickPolyhedra(store_, poly_->indices(), asleepFlags(), half, dt);
  if (moved) rebuildNeighbors();
  computeForces(true);  // may wake sleepers, and a rebuild may have re-sorted the store: the kick reads both afresh
  kick(store_, asleepFlags(), rollingTorque(), dt, friction_J_);
  if (shapes_) kickPolyhedra(store_, poly_->indices(), asleepFlags(), half, 0.0);
  time_ += dt;
  ++steps_;
  if (overlap_exceeded_) {
    std::ostringstream os;
    os << "overlap exceeded " << config_.numerics.max_overlap_fraction << " of the smaller radius (max "
       << max_overlap_fraction_seen_ << ") at t = " << time_ << " s";
    const auto describe = [&](std::int64_t k) {
      const auto u = static_cast<std::size_t>(k);
      os << "particle " << store_.id()[u] << " (radius " << store_.radius()[u] << " m, mass " << store_.mass()[u]
         << " kg, generation " << store_.generation()[u] << ", speed " << store_.velocity()[u].norm() << " m/s)";
    };
    if (overlap_pair_[0] >= 0 && static_cast<std::size_t>(overlap_pair_[0]) < store_.size()) {
      os << " between ";
      describe(overlap_pair_[0]);
      os << " and ";
      if (overlap_pair_[1] >= 0 && static_cast<std::size_t>(overlap_pair_[1]) < store_.size())
        describe(overlap_pair_[1]);
      else
        os << "the ground";
    }
    fail(os.str());
    return;
  }
  if (breakage_active_) {
    ++breakage_active_steps_;
    BreakageStepData data;
    data.time_s = time_;
    data.dt_s = dt;
    data.step = steps_;
    data.loading_work_J = store_.column(cols_.loading_work);
    data.max_contact_work_J = store_.column(cols_.max_contact_work);
    data.max_contact_point_m = store_.column(cols_.max_contact_point);
    hook_->afterStep(*host_, data);
  }
  if (hook_) hook_->afterMotion(*host_, time_);
  if (snapshots_ && time_ >= next_snapshot_time_) {
    snapshots_->write(store_, time_);
    advanceSnapshotTime();
  }
}

std::uint8_t* Simulation::asleepFlags() { return sleep_speed_ > 0.0 ? store_.column(cols_.asleep).data() : nullptr; }

const Vec3* Simulation::rollingTorque() {
  return cols_.rolling_torque.valid() ? store_.column(cols_.rolling_torque).data() : nullptr;
}

void Simulation::advanceSnapshotTime() {
  const double every = config_.snapshots->every_s;
  // start + k every, not a running sum: the frame times of a long run stay on the requested grid.
  next_snapshot_time_ =
      every > 0.0 ? snapshot_start_s_ + static_cast<double>(++snapshot_grid_) * every : std::numeric_limits<double>::infinity();
}

bool Simulation::periodicChecks() {
  const auto x = store_.position();
  const auto v = store_.velocity();
  const auto w = store_.angularVelocity();
  for (std::size_t i = 0; i < store_.size(); ++i) {
    if (!x[i].allFinite() || !v[i].allFinite() || !w[i].allFinite()) {
      std::ostringstream os;
      os << "non-finite state of particle " << store_.id()[i] << " at t = " << time_ << " s";
      fail(os.str());
      return true;
    }
  }
  const EnergyLedger e = energy();
  // Loss fails like growth: either way the books no longer describe the motion. The time
  // integration's booked error counts here: it is numerical, and a diverging run shows in it.
  if (e.balanceError() > config_.numerics.energy_tolerance) {
    std::ostringstream os;
    os << (e.signedError() > 0.0 ? "energy grew by " : "energy was lost without a physical cause by ")
       << std::abs(e.signedError()) << " of the initial energy (tolerance " << config_.numerics.energy_tolerance
       << ") at t = " << time_ << " s: the time integration's error "
       << -e.integration_J / (e.initial_J > 0.0 ? e.initial_J : 1.0) << ", unbooked " << e.unbookedError();
    fail(os.str());
    return true;
  }
  updateTimeStep(false);
  updateBreakageActivity();
  if (sleep_speed_ > 0.0) updateSleep();
  return checkStopRules();
}

void Simulation::updateSleep() {
  // Touching anything (ground or a real contact; pass-through pairs do not hold a particle up).
  const std::vector<std::uint8_t> touching = engine::touchingMask(contacts());
  const double before = kineticExcess_J();
  engine::updateSleep(
      store_, cols_, touching, heldRule(), [&](std::size_t i) { return hook_ && hook_->mayStillBreak(i, *host_); }, damping_J_);
  excess_jumps_J_ += kineticExcess_J() - before;
}

SleepRule Simulation::heldRule() const {
  // Flat ground: a body in flight feels its weight, one held feels ~0; half the weight parts them.
  // On a slope a body sliding down feels m g (sin theta - mu cos theta), any fraction of its weight
  // near the friction angle: only a net force under 1 % of the weight (a creep below 0.1 m/s^2)
  // counts as held there (docs/MODEL.md §8, Slope).
  return {sleep_speed_, config_.has_ground && config_.gravity.tilted() ? kSlopeHeldFraction : 0.5, config_.gravity_m_s2};
}

std::size_t Simulation::sleepingCount() const {
  if (!cols_.asleep.valid()) return 0;
  const auto asleep = store_.column(cols_.asleep);
  return static_cast<std::size_t>(std::count(asleep.begin(), asleep.end(), std::uint8_t{1}));
}

bool Simulation::checkStopRules() {
  if (!config_.rockfall) return false;
  const auto v = store_.velocity();
  const auto w = store_.angularVelocity();
  const auto r = store_.radius();
  const double rest = config_.rest_speed_m_s;
  bool at_rest = rest > 0.0;
  // At rest: slow and held (net force under half the weight). A cloud of fragments at the top of
  // its rebound flight is slow but falls.
  const auto f = store_.force();
  const auto m = store_.mass();
  const SleepRule held = heldRule();
  for (std::size_t i = 0; i < store_.size() && at_rest; ++i) {
    const double s = v[i].norm() + w[i].norm() * r[i];
    if (s >= rest || !(f[i].norm() < held.heldForce_N(m[i]))) at_rest = false;
  }
  if (at_rest) {
    stop_reason_ = StopReason::kAtRest;
    return true;
  }
  if (!hook_ || !hook_->noFurtherBreakage(*host_, StopCheck{end_time_, rest})) return false;
  if (no_further_breakage_time_s_ < 0.0) no_further_breakage_time_s_ = time_;
  if (!config_.numerics.stop_when_no_further_breakage) return false;
  stop_reason_ = StopReason::kNoFurtherBreakage;
  return true;
}

StopReason Simulation::run() {
  const auto t0 = std::chrono::steady_clock::now();
  stop_reason_ = StopReason::kNone;
  if (config_.snapshots && !snapshots_) {
    // Created here, not in the constructor: nothing is written before the scene is fully accepted.
    snapshots_ = std::make_unique<SnapshotWriter>(config_.snapshots->path);
    snapshots_->write(store_, time_);
    snapshot_start_s_ = time_;
    snapshot_grid_ = 0;
    advanceSnapshotTime();
  }
  while (true) {
    if (time_ >= end_time_ * (1.0 - 1e-12)) {
      stop_reason_ = StopReason::kEndTime;
      break;
    }
    if (steps_ >= max_steps_) {
      stop_reason_ = StopReason::kMaxSteps;
      break;
    }
    step();
    if (failed()) break;
    if (steps_ % kCheckInterval == 0 && periodicChecks()) break;
    if (config_.numerics.ballistic_flight && awake_contacts_ == 0 && steps_ >= next_jump_step_ && !ballisticJump()) {
      // Contact is near (or the search found no room): search again a few steps later.
      next_jump_step_ = steps_ + 20;
    }
  }
  if (!failed() && stop_reason_ != StopReason::kFailed) {
    // A last check so that the final state is verified even between check intervals.
    const auto reason = stop_reason_;
    periodicChecks();
    if (!failed()) stop_reason_ = reason;
  }
  if (snapshots_) {
    snapshots_->write(store_, time_);
    snapshots_->finish();
  }
  wall_time_s_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return stop_reason_;
}

double Simulation::elasticEnergyAll() const {
  std::vector<std::size_t> all(store_.size());
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  return engine::elasticEnergy_J(contacts(), all);
}

EnergyLedger Simulation::energy() const {
  EnergyLedger e;
  e.initial_J = initial_energy_;
  const auto v = store_.velocity();
  const auto w = store_.angularVelocity();
  const auto m = store_.mass();
  const auto ii = store_.invInertia();
  const auto x = store_.position();
  const double zg = config_.has_ground ? config_.ground_z_m : 0.0;
  const std::int32_t* shp = shapes_ ? store_.shapeIndex().data() : nullptr;
  for (std::size_t i = 0; i < store_.size(); ++i) {
    e.kinetic_translational_J += 0.5 * m[i] * v[i].squaredNorm();
    e.kinetic_rotational_J += (shp && shp[i] >= 0) ? store_.rotationalEnergy_J(i) : 0.5 * w[i].squaredNorm() / ii[i];
    e.potential_J += m[i] * config_.gravity_m_s2 * config_.gravity.height_m(x[i], zg);
  }
  e.elastic_J = elasticEnergyAll();
  e.damping_J = damping_J_;
  e.friction_J = friction_J_;
  e.breakage_J = breakage_J_;
  // The normal springs' error, and the kinetic excess's: its jumps less what it gained since the start.
  e.integration_J = integration_J_ + excess_jumps_J_ + excess_initial_J_ - kineticExcess_J();
  return e;
}

double Simulation::kineticOf(std::size_t i) const {
  const auto v = store_.velocity();
  const auto w = store_.angularVelocity();
  if (shapes_ && store_.isPolyhedron(i)) return 0.5 * store_.mass()[i] * v[i].squaredNorm() + store_.rotationalEnergy_J(i);
  return 0.5 * store_.mass()[i] * v[i].squaredNorm() + 0.5 * w[i].squaredNorm() / store_.invInertia()[i];
}

double Simulation::kineticEnergy_J(std::span<const std::size_t> indices) const {
  const auto v = store_.velocity();
  const auto w = store_.angularVelocity();
  const auto m = store_.mass();
  const auto ii = store_.invInertia();
  double k = 0.0;
  for (std::size_t i : indices)
    k += 0.5 * m[i] * v[i].squaredNorm() +
         (shapes_ && store_.isPolyhedron(i) ? store_.rotationalEnergy_J(i) : 0.5 * w[i].squaredNorm() / ii[i]);
  return k;
}

std::size_t Simulation::contactCount() const { return engine::contactCount(contacts()); }

ContactView Simulation::contacts() const { return {store_, nl_, cols_, contact_setup_, poly_ ? &*poly_ : nullptr}; }

std::vector<std::vector<std::size_t>> Simulation::replace(std::span<const Replacement> replacements) {
  const double excess_before = kineticExcess_J();
  in_replace_ = true;
  std::vector<std::size_t> parents;
  std::size_t n_new = 0;
  for (const auto& rep : replacements) {
    if (rep.parent >= store_.size()) throw std::out_of_range("Simulation::replace: parent index out of range");
    parents.push_back(rep.parent);
    n_new += rep.fragments.size();
  }
  std::sort(parents.begin(), parents.end());
  if (std::adjacent_find(parents.begin(), parents.end()) != parents.end()) {
    throw std::invalid_argument("Simulation::replace: a parent appears twice");
  }
  // Bodies each parent passes through, as stable ids (indices change in the removal).
  const std::vector<std::vector<std::uint64_t>> through = passedThroughIds(store_, nl_, replacements);
  // The store carries every column through the removal; fragments start at each column's
  // default (no ground contact, awake).
  const auto map = store_.remove(parents);
  const std::size_t kept = store_.size();
  nl_.remap(map, kept + n_new);
  std::vector<std::vector<std::size_t>> out;
  out.reserve(replacements.size());
  for (const auto& rep : replacements) {
    auto& idx = out.emplace_back();
    for (const auto& frag : rep.fragments) idx.push_back(store_.append(frag));
  }
  if (shapes_) poly_->refresh(store_);
  if (hook_) clearLoadingBooks();
  // The skin follows the largest particle now present (fragments are smaller than the block).
  double r_max = 0.0;
  for (double r : store_.radius()) r_max = std::max(r_max, r);
  skin_ = config_.numerics.skin_fraction * r_max;
  rebuildNeighbors();
  markPassThrough(store_, nl_, replacements, out, through);
  std::vector<CrushedPartner> crushed;
  for (const auto& rep : replacements) crushed.insert(crushed.end(), rep.crushed_partners.begin(), rep.crushed_partners.end());
  last_chain_ = relaxCrushedPartners(crushed, store_, nl_, cols_, contact_setup_, kept);
  if (last_chain_.partners > 0) rebuildNeighbors();  // the partners moved: pairs they reach now (flags carried)
  updateTimeStep(true);
  computeForces(false);  // forces of the new configuration for the next half kick
  in_replace_ = false;
  excess_jumps_J_ += kineticExcess_J() - excess_before;
  return out;
}

// The step's force evaluation: the sphere kernels, then the polyhedral contacts, and what they
// found committed to the ledger.
void Simulation::computeForces(bool commit) {
  const bool rolling = config_.rolling_resistance;
  const bool breakage = breakage_active_;
  ContactTally tally;
  if (commit) {
    if (rolling) {
      breakage ? sphereForces<true, true, true>(tally) : sphereForces<true, false, true>(tally);
    } else {
      breakage ? sphereForces<false, true, true>(tally) : sphereForces<false, false, true>(tally);
    }
  } else {
    rolling ? sphereForces<true, false, false>(tally) : sphereForces<false, false, false>(tally);
  }
  if (commit) commitTally(tally, true);
  if (!shapes_) return;
  ContactTally shape_tally;
  const StepContext step = stepContext();
  if (!commit)
    poly_->forces<false, false>(store_, cols_, contact_setup_, step, shape_tally);
  else if (breakage)
    poly_->forces<true, true>(store_, cols_, contact_setup_, step, shape_tally);
  else
    poly_->forces<false, true>(store_, cols_, contact_setup_, step, shape_tally);
  if (commit) commitTally(shape_tally, false);
}

template <bool kRolling, bool kBreakage, bool kCommit>
void Simulation::sphereForces(ContactTally& tally) {
  const StepContext step = stepContext();
  startForces<kRolling, kBreakage, kCommit>(store_, cols_, contact_setup_);
  // Polyhedra only: every listed pair is a polyhedral one (polyhedral_contacts.cpp), and the
  // sphere loops would only step over them.
  if (store_.allPolyhedra()) return;
  spherePairForces<kRolling, kBreakage, kCommit>(store_, nl_, cols_, contact_setup_, step, tally);
  if (contact_setup_.has_ground) sphereGroundForces<kRolling, kBreakage, kCommit>(store_, cols_, contact_setup_, step, tally);
}

StepContext Simulation::stepContext() {
  StepContext step;
  step.dt_s = dt_;
  step.asleep = sleep_speed_ > 0.0 ? store_.column(cols_.asleep).data() : nullptr;
  step.wake_speed_m_s = kWakeFactor * sleep_speed_;
  return step;
}

void Simulation::commitTally(const ContactTally& t, bool spheres) {
  damping_J_ += t.damping_J;
  friction_J_ += t.friction_J;
  integration_J_ += t.integration_J;
  max_overlap_fraction_seen_ = std::max(max_overlap_fraction_seen_, t.max_overlap_fraction);
  // The sphere kernels count first; the polyhedral contacts add theirs.
  awake_contacts_ = spheres ? t.awake_contacts : awake_contacts_ + t.awake_contacts;
  ground_impacts_ += t.ground_impacts;
  wake_ups_ += t.wake_ups;
  if (t.max_overlap_fraction > config_.numerics.max_overlap_fraction && !overlap_exceeded_) {
    overlap_exceeded_ = true;
    overlap_pair_ = {t.overlap_i, t.overlap_j};
  }
}

}  // namespace rocksweep::engine

// The breakage host adapter (simulation_host.hpp).
#include "simulation_host.hpp"

#include <rocksweep/engine/contact/contact_queries.hpp>
#include <rocksweep/engine/contact/virtual_unloading.hpp>

namespace rocksweep::engine {

double SimulationHost::elasticEnergy_J(std::span<const std::size_t> indices) const {
  return engine::elasticEnergy_J(sim_.contacts(), indices);
}

std::vector<std::size_t> SimulationHost::contactPartners(std::size_t i) const {
  return engine::contactPartners(sim_.contacts(), i);
}

std::vector<std::size_t> SimulationHost::passThroughPartners(std::size_t i) const {
  return engine::passThroughPartners(sim_.contacts(), i);
}

bool SimulationHost::touchesGround(std::size_t i) const { return engine::touchesGround(sim_.contacts(), i); }

std::vector<std::uint8_t> SimulationHost::touchingMask() const { return engine::touchingMask(sim_.contacts()); }

ContactUnloading SimulationHost::unloadContacts(std::size_t i, double withhold_J) {
  const auto& poly = sim_.poly_;
  const ContactUnloading out =
      engine::unloadContacts(i, withhold_J, sim_.store_, sim_.nl_, sim_.cols_, sim_.contact_setup_, poly ? &*poly : nullptr);
  sim_.damping_J_ += out.damping_J;  // the virtual damping is the ledger's
  return out;
}

double SimulationHost::groundWorkShare(std::size_t i) const {
  const SceneConfig& c = sim_.config_;
  if (!c.has_ground || c.ground_work_split == GroundWorkSplit::kParticle) return 1.0;
  return c.pairs.at(sim_.store_.material()[i], c.ground_material).load_share_first;
}

std::vector<std::pair<Vec3, double>> SimulationHost::contactLimits(std::size_t i) const {
  if (!sim_.poly_) return {};
  return sim_.poly_->contactLimits(i, sim_.store_, sim_.cols_, sim_.config_.has_ground);
}

Vec3 SimulationHost::pushOut_m(std::size_t i) const {
  return sim_.poly_ ? sim_.poly_->pushOut_m(i, sim_.store_, sim_.cols_, sim_.config_.has_ground) : Vec3::Zero();
}

}  // namespace rocksweep::engine

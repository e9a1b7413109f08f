#pragma once
// The engine as a breakage model sees it: a small adapter from BreakageHost (breakage_hook.hpp)
// onto the Simulation's state, the contact queries and the virtual unloading.
#include <rocksweep/engine/breakage_hook.hpp>
#include <rocksweep/engine/simulation.hpp>

namespace rocksweep::engine {

class SimulationHost final : public BreakageHost {
 public:
  explicit SimulationHost(Simulation& sim) : sim_(sim) {}

  ParticleStore& particles() override { return sim_.store_; }
  const ParticleStore& particles() const override { return sim_.store_; }
  const std::vector<Material>& materials() const override { return sim_.config_.materials; }
  std::vector<std::vector<std::size_t>> replace(std::span<const Replacement> replacements) override {
    return sim_.replace(replacements);
  }
  ChainRelaxation lastChainRelaxation() const override { return sim_.last_chain_; }
  double kineticEnergy_J(std::span<const std::size_t> indices) const override { return sim_.kineticEnergy_J(indices); }
  double elasticEnergy_J(std::span<const std::size_t> indices) const override;
  std::vector<std::size_t> contactPartners(std::size_t i) const override;
  std::vector<std::size_t> passThroughPartners(std::size_t i) const override;
  bool touchesGround(std::size_t i) const override;
  std::vector<std::uint8_t> touchingMask() const override;
  void addBreakageEnergy(double joules) override { sim_.breakage_J_ += joules; }
  ContactUnloading unloadContacts(std::size_t i, double withhold_J) override;
  double groundWorkShare(std::size_t i) const override;
  double gravity_m_s2() const override { return sim_.config_.gravity_m_s2; }
  double groundZ_m() const override { return sim_.config_.ground_z_m; }
  double time_s() const override { return sim_.time_; }
  double storedEnergy_J() const override { return sim_.energy().stored_J(); }
  Vec3 pushOut_m(std::size_t i) const override;
  std::vector<std::pair<Vec3, double>> contactLimits(std::size_t i) const override;

 private:
  Simulation& sim_;
};

}  // namespace rocksweep::engine

#pragma once
// scenario.type = "shear_cell": the paper's cell (scenario/shear_cell.hpp) driven by the
// shear protocol (scenario/shear_protocol.hpp); docs/model.md §6.
#include "scenario/scenario.hpp"

namespace wetdem {

class ShearCellScenario final : public Scenario,
                                public ScenarioCycles,
                                public ScenarioExtension,
                                public ScenarioReport {
 public:
  ShearCellScenario(const ScenarioContext& ctx, const ShearCellConfig& cfg) : ctx_(ctx), cfg_(cfg) {}
  /// With these system particles as its packing (a resume, which takes them from the
  /// checkpoint rather than from shear_cell.packing; unchecked).
  ShearCellScenario(const ScenarioContext& ctx, const ShearCellConfig& cfg, std::vector<ParticleSpec> packing)
      : ctx_(ctx), cfg_(cfg), packing_(std::move(packing)), packing_given_(true) {}

  std::unique_ptr<Scenario> clone() const override { return std::make_unique<ShearCellScenario>(*this); }
  const char* type() const override { return "shear_cell"; }

  std::vector<ParticleSpec> build(Rng& rng) override;
  Domain domain() const override { return Domain{}; }
  void attach(const Particles& p) override;
  std::int64_t end_step() const override;

  void protocol(Particles& p, Domain& dom, std::int64_t step) override;
  double ledger(Particles& p, const Domain& dom, const StepTotals& t, bool initial) override;

  bool samples_regularly() const override { return true; }
  double fill_sample(Sample& s, const Domain& dom) const override;

  Phase phase() const override { return proto_.phase(); }
  const std::vector<PhaseRecord>& history() const override { return proto_.history(); }
  bool finished() const override { return proto_.phase() == Phase::done; }
  bool on_sample(const Particles& p, std::int64_t step, double dt_since_last) override;

  std::string check_health(const Particles& p, std::int64_t step, double t) const override;
  void save(io::FieldWriter& w) const override { proto_.save(w); }
  void load(io::FieldReader& r) override { proto_.load(r); }
  double driven_work() const override { return proto_.wall(WallId::top).work + proto_.wall(WallId::bottom).work; }

  ScenarioCycles* cycles() override { return this; }
  const ScenarioCycles* cycles() const override { return this; }
  ScenarioExtension* extension() override { return this; }
  const ScenarioReport* report() const override { return this; }

  // ScenarioCycles
  const CycleClock& clock() const override { return proto_.clock(); }
  bool on_cycle_end(std::int64_t step, const CycleRow& row) override;
  std::int64_t cycles_left() const override;

  // ScenarioExtension
  const char* extend_key() const override { return "protocol.measure_cycles"; }
  std::int64_t extend_wanted() const override { return cfg_.measure_cycles; }
  std::int64_t measure_cycles_done() const override { return proto_.measure_cycles_done(); }
  bool reopen() override { return proto_.reopen(); }
  std::optional<std::string> restart_as_new_run(const Particles& p) override;

  // ScenarioReport
  const WallState* wall(WallId w) const override { return &proto_.wall(w); }
  double cell_width() const override { return cfg_.lx; }
  std::string shortened_note() const override;
  std::string shortened_banner() const override;

  ShearProtocol& protocol_state() { return proto_; }
  const ShearProtocol& protocol_state() const { return proto_; }
  const ShearCellGeometry& geometry() const { return geo_; }

 private:
  ScenarioContext ctx_;
  ShearCellConfig cfg_;
  ShearCellGeometry geo_;
  ShearProtocol proto_;
  std::vector<ParticleSpec> packing_;  ///< the given packing (emptied after build)
  bool packing_given_ = false;
};

/// The shear cell behind a scenario (tests, benchmarks and tools that drive its walls);
/// throws RuntimeError naming the scenario when it is another one.
const ShearCellScenario& as_shear_cell(const Scenario& s);
ShearCellScenario& as_shear_cell(Scenario& s);

}  // namespace wetdem

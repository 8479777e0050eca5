#pragma once
// scenario.type = "particles": the particles of a CSV file (io/particle_csv.hpp) in an
// open or periodic domain, for t_end. Fixed particles stay put; driven particles keep
// their velocity, and the work they do on the system is the ledger's boundary work
// (trapezoid in the force, as for walls; docs/model.md §5).
#include "scenario/scenario.hpp"

namespace wetdem {

/// scenario.type = "particles": particles from a CSV file (io/particle_csv.hpp), optional
/// periodic directions; fixed and driven groups keep their velocity.
struct ParticleFileConfig {
  std::string file;  ///< particles.file, resolved path
  // [domain]
  bool periodic_x = false, periodic_y = false;
  double xlo = 0, xhi = 0, ylo = 0, yhi = 0;
  /// domain.area: the area of the stress tensor for a box that is not periodic in both
  /// directions (0: none, the stress columns are nan); a fully periodic box uses lx × ly
  double area = 0;
  double max_overlap = 0.4;  ///< health.max_overlap: the file's cheap overlap check (scenario/packing_check.hpp)
};

class ParticleFileScenario final : public Scenario, public ScenarioExtension {
 public:
  /// Reads the particles from cfg.file at build().
  ParticleFileScenario(const ScenarioContext& ctx, const ParticleFileConfig& cfg) : ctx_(ctx), cfg_(cfg) {}
  /// Uses `specs` instead of the file.
  ParticleFileScenario(const ScenarioContext& ctx, const ParticleFileConfig& cfg, std::vector<ParticleSpec> specs)
      : ctx_(ctx), cfg_(cfg), specs_(std::move(specs)), given_(true) {}

  std::unique_ptr<Scenario> clone() const override { return std::make_unique<ParticleFileScenario>(*this); }
  const char* type() const override { return "particles"; }

  std::vector<ParticleSpec> build(Rng& rng) override;
  Domain domain() const override;
  void attach(const Particles& p) override;
  std::int64_t end_step() const override;

  void protocol(Particles& p, Domain& dom, std::int64_t step) override;
  double ledger(Particles& p, const Domain& dom, const StepTotals& t, bool initial) override;

  bool samples_regularly() const override { return false; }
  double fill_sample(Sample& s, const Domain& dom) const override;

  std::string check_initial(const Particles& p) const override;
  double driven_work() const override { return driven_work_; }
  ScenarioExtension* extension() override { return this; }
  std::optional<std::string> restart_as_new_run(const Particles& p) override {
    (void)p;
    driven_work_ = 0;
    return std::string();
  }
  void save(io::FieldWriter& w) const override;
  void load(io::FieldReader& r) override;

 private:
  /// The checkpoint's field list, written once for save() and load(); `built` is the
  /// scenario of the run's config that a loaded layout must match.
  template <class A, class S>
  static void state_fields(A& a, S& s, const ParticleFileScenario& built);

  ScenarioContext ctx_;
  ParticleFileConfig cfg_;
  std::vector<ParticleSpec> specs_;
  bool given_ = false;                       ///< specs_ given (not read from the file)
  std::vector<double> dfx_prev_, dfy_prev_;  ///< previous forces on the non-system particles
  double driven_work_ = 0;                   ///< cumulative work of the driven particles on the system
};

}  // namespace wetdem

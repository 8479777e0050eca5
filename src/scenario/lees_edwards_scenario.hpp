#pragma once
// scenario.type = "lees_edwards": a fully periodic 2D pack sheared by Lees–Edwards
// boundaries (docs/experiments/lees_edwards.md). The images of the box above and below
// slide in x (neighbor/domain.hpp writes the shifted minimum image, once); the pack is
// first compressed to p_yy = p_target by servo-controlling the box height, then sheared,
// steadily at γ̇ or oscillating as γ(t) = γ0 sin(2πt/T), at constant volume or at constant
// normal stress. Statistics run in cycles: the oscillation's period, or a strain window of
// the steady shear.
//
// Energy: the work of the boundaries is that of the pair forces across them over the
// images' travel, ½(S(t) + S(t+dt))·(Δshift, Δly) with S = Σ k F (contact/kernel_args.hpp),
// plus the change of kinetic energy of a particle that crosses y and takes its image's
// velocity. Summed over a cycle it is −∫ A σ_xy dγ (the stress of the pack, kinetic part
// included) to the accuracy of the budget, and the ledger closes as the shear cell's does.
#include "scenario/scenario.hpp"

namespace wetdem {

/// scenario.type = "lees_edwards": a fully periodic pack sheared by Lees–Edwards boundaries
/// (docs/experiments/lees_edwards.md).
struct LeesEdwardsConfig {
  // [lees_edwards]
  std::int64_t n_particles = 400;
  double d_min = 0.8, d_max = 1.2, aspect = 1.0, phi_init = 0.5;
  bool oscillatory = false;     ///< mode = "oscillatory" (else "steady")
  double shear_rate = 1e-3;     ///< γ̇ of the steady mode, 1/τc
  double amplitude = 0.1;       ///< γ0 of the oscillatory mode (strain)
  double period = 2000;         ///< T of the oscillatory mode, τc
  double window = 0.5;          ///< strain per statistics window of the steady mode
  bool constant_stress = true;  ///< normal = "stress" (else "volume": ly fixed after compression)
  double p_target = 0.1;        ///< normal stress p_yy: the compression's target, and the shear's with "stress"
  double servo_damping = 1.0;   ///< d ly/dt = (p_yy − p_target) / servo_damping
  double compress_max_time = 5000, compress_ke_tol = 1e-7, compress_p_tol = 0.01, compress_hold_time = 20;
  std::int64_t settle_cycles = 1, measure_cycles = 4;
};

class LeesEdwardsScenario final : public Scenario,
                                  public ScenarioCycles,
                                  public ScenarioExtension,
                                  public ScenarioReport {
 public:
  LeesEdwardsScenario(const ScenarioContext& ctx, const LeesEdwardsConfig& cfg);

  std::unique_ptr<Scenario> clone() const override { return std::make_unique<LeesEdwardsScenario>(*this); }
  const char* type() const override { return "lees_edwards"; }

  std::vector<ParticleSpec> build(Rng& rng) override;
  Domain domain() const override { return dom_; }
  void attach(const Particles& p) override;
  std::int64_t end_step() const override;

  void protocol(Particles& p, Domain& dom, std::int64_t step) override;
  bool needs_virial(std::int64_t step) const override;
  double ledger(Particles& p, const Domain& dom, const StepTotals& t, bool initial) override;

  bool samples_regularly() const override { return true; }
  double fill_sample(Sample& s, const Domain& dom) const override;

  double streaming_vx(double y) const override;
  Phase phase() const override { return phase_; }
  const std::vector<PhaseRecord>& history() const override { return history_; }
  bool finished() const override { return phase_ == Phase::done; }
  bool on_sample(const Particles& p, std::int64_t step, double dt_since_last) override;

  std::string check_health(const Particles& p, std::int64_t step, double t) const override;
  void save(io::FieldWriter& w) const override;
  void load(io::FieldReader& r) override;

  ScenarioCycles* cycles() override { return this; }
  const ScenarioCycles* cycles() const override { return this; }
  ScenarioExtension* extension() override { return this; }
  const ScenarioReport* report() const override { return this; }

  // ScenarioCycles
  const CycleClock& clock() const override { return clock_; }
  bool on_cycle_end(std::int64_t step, const CycleRow& row) override;
  std::int64_t cycles_left() const override;

  // ScenarioExtension
  const char* extend_key() const override { return "lees_edwards.measure_cycles"; }
  std::int64_t extend_wanted() const override { return cfg_.measure_cycles; }
  std::int64_t measure_cycles_done() const override;
  bool reopen() override;
  std::optional<std::string> restart_as_new_run(const Particles& p) override;

  // ScenarioReport
  const ShearBoxState* shear_box() const override { return &box_; }
  std::vector<std::pair<std::string, double>> summary_values() const override;

 private:
  /// The state's field list, written once for save() and load() (io/binio.hpp).
  template <class A, class S>
  static void state_fields(A& a, S& s);
  void start_phase(Phase ph, std::int64_t step, std::string reason);
  double strain_at(std::int64_t step) const;  ///< γ imposed at the end of `step`
  bool shearing() const { return phase_ == Phase::settle || phase_ == Phase::measure; }

  ScenarioContext ctx_;
  LeesEdwardsConfig cfg_;
  Domain dom_;
  CycleClock clock_;
  ShearBoxState box_;
  Phase phase_ = Phase::compress;
  std::vector<PhaseRecord> history_;
  std::int64_t cycles_in_phase_ = 0;
  double hold_time_ = 0;
  double gamma_ = 0;                  ///< imposed strain (accumulated shift / ly)
  double d_shift_ = 0, d_ly_ = 0;     ///< the images' travel in the current step
  double s_old_x_ = 0, s_old_y_ = 0;  ///< Σ k F of the last force pass (after wraps)
  double wrap_work_ = 0;              ///< kinetic energy given by the crossings of this step
  double p_yy_ = 0;                   ///< p_yy of the last step (servo)
  double ke_per_particle_ = 0;
};

}  // namespace wetdem

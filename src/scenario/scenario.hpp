#pragma once
// A scenario: what is simulated around the generic step pipeline of Simulation
// (sim/simulation.hpp). Simulation owns the particles, the pair list, the force pass,
// the integrator, the ledger and the statistics; a scenario owns everything that depends
// on what is simulated:
//
//   build         the particle specs and the domain (may draw from the run's RNG)
//   protocol      stage before the step: boundaries/walls to t+dt; may adjust the domain
//                 (a Lees–Edwards box shifts its images here)
//   ledger        stage after the force pass: work done on the system by the boundaries
//                 during the step (walls, driven particles; or −V σxy γ̇ dt from the
//                 virial in StepTotals for a sheared periodic box)
//   samples       the pressures it measures and the area of the stress
//   phases        the phase, its history with reasons, the end of the run
//   health        checks specific to it (a particle that left the cell)
//   checkpoint    its state, field by field (io/binio.hpp)
//
// The core (class Scenario) is what every scenario has; most of it has defaults, so a
// minimal scenario writes clone, type, build and end_step. What only some scenarios have
// are optional parts, each an interface the scenario also implements and returns from its
// accessor (nullptr: it has none):
//
//   cycles()      ScenarioCycles: a cycle clock (diag/cycle_clock.hpp) the statistics
//                 follow, what a cycle's end means, the cycles left
//   extension()   ScenarioExtension: its end condition extended (--resume --set), a new
//                 run from its state (--from)
//   report()      ScenarioReport: walls and a sheared box for the output columns, the
//                 scalars and notes of summary.json
//
// Each scenario type is registered once (ScenarioType: its name, its config keys, how its
// config is filled and checked from the config tree, its factory, the keys the run layer
// asks about) in the list of scenario_types() (scenario/scenario.cpp); the config keys of
// every registered type, with io's, are config_registry(), which every config tree is
// made over (config_tree()).
#include <any>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "contact/force_pass.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "diag/cycle_clock.hpp"
#include "diag/cycle_stats.hpp"
#include "diag/phase.hpp"
#include "io/binio.hpp"
#include "io/config.hpp"
#include "neighbor/domain.hpp"
#include "scenario/scenario_config.hpp"
#include "scenario/shear_protocol.hpp"
#include "state/particles.hpp"

namespace wetdem {

/// The state of a sheared periodic box (scenario.type = "lees_edwards"), for its output
/// columns (strain, shear_rate, box_ly, mu_eff, inertial_number, cohesion_number).
struct ShearBoxState {
  double strain = 0;          ///< γ: accumulated shift of the images over ly
  double shear_rate = 0;      ///< γ̇ of the last step, 1/τc
  double lx = 0, ly = 0;      ///< box
  double p_target = 0;        ///< imposed p_yy (compression; shear at constant stress)
  double cohesion_force = 0;  ///< F_c(0) of average disks (0 dry)
};

class ScenarioCycles;
class ScenarioExtension;
class ScenarioReport;

class Scenario {
 public:
  virtual ~Scenario() = default;
  /// A copy (checkpoint loads parse into one and swap it in when all of it is good).
  virtual std::unique_ptr<Scenario> clone() const = 0;
  /// The scenario.type it implements.
  virtual const char* type() const = 0;

  // ---- build (once, in this order) ----
  virtual std::vector<ParticleSpec> build(Rng& rng) = 0;
  /// The domain for the current state (after build; after a checkpoint load). Default:
  /// open in both directions.
  virtual Domain domain() const { return Domain{}; }
  /// The particles were made from the specs (same order): index walls, size state.
  virtual void attach(const Particles& p) { (void)p; }
  /// Hard step limit (−1: none).
  virtual std::int64_t end_step() const = 0;
  /// Before the first step of a run (new or resumed): why the built state cannot be run
  /// (an input error: what is wrong and what to change); empty: it can.
  virtual std::string check_initial(const Particles& p) const {
    (void)p;
    return {};
  }

  // ---- the step ----
  /// `protocol` stage of step → step+1. Default: nothing moves but what the integrator moves.
  virtual void protocol(Particles& p, Domain& dom, std::int64_t step) { (void)p, (void)dom, (void)step; }
  /// The force pass of step+1 must accumulate the virial (StepTotals vxx…vyy) even when
  /// no sample is taken (a boundary work computed from the stress).
  virtual bool needs_virial(std::int64_t step) const {
    (void)step;
    return false;
  }
  /// `ledger` stage: the boundary work on the system during the step. `initial`: after
  /// the force pass at t = 0 (no step taken; the result is not used). Default: none.
  virtual double ledger(Particles& p, const Domain& dom, const StepTotals& t, bool initial) {
    (void)p, (void)dom, (void)t, (void)initial;
    return 0.0;
  }

  // ---- samples ----
  /// Samples every analysis.sample_every steps (phase tests, cycle means), not only for
  /// output rows.
  virtual bool samples_regularly() const { return false; }
  /// Fills the pressures it measures (p1, p2, p_cf, gap; NaN if none) and returns the
  /// area for the stress tensor (NaN if undefined). Default: none of them.
  virtual double fill_sample(Sample& s, const Domain& dom) const;
  /// The mean flow at height y that the kinetic stress is measured against (0 but in a
  /// sheared periodic box: γ̇ (y − y_c)).
  virtual double streaming_vx(double y) const {
    (void)y;
    return 0.0;
  }

  // ---- phases ----
  virtual Phase phase() const { return Phase::free; }
  virtual const std::vector<PhaseRecord>& history() const;
  /// The scenario has reached its end (independent of end_step()).
  virtual bool finished() const { return false; }
  /// A sample was taken after `step`; returns true when the cycle clock started now
  /// (cycle 1 begins: the statistics open it).
  virtual bool on_sample(const Particles& p, std::int64_t step, double dt_since_last) {
    (void)p, (void)step, (void)dt_since_last;
    return false;
  }

  // ---- health, checkpoint, work ----
  /// Its own health checks: empty when healthy, else what failed, where, and what to
  /// change (Simulation raises it as a HealthError).
  virtual std::string check_health(const Particles& p, std::int64_t step, double t) const {
    (void)p, (void)step, (void)t;
    return {};
  }
  /// Its state, field by field (default: none beyond the particles).
  virtual void save(io::FieldWriter& w) const { (void)w; }
  /// Overwrites the state from a checkpoint of a run with the same config; throws
  /// InputError if it does not match (then the state may be partly overwritten: load
  /// into a clone()).
  virtual void load(io::FieldReader& r) { (void)r; }
  /// Cumulative work of the driven particles (walls included) on the system since t = 0
  /// (trapezoid in the force; timeseries.csv `driven_work`); NaN where not measured.
  virtual double driven_work() const;

  // ---- optional parts (nullptr: the scenario has none) ----
  virtual ScenarioCycles* cycles() { return nullptr; }
  virtual const ScenarioCycles* cycles() const { return nullptr; }
  virtual ScenarioExtension* extension() { return nullptr; }
  virtual const ScenarioReport* report() const { return nullptr; }
};

/// Optional part: statistics in cycles of a clock (cycles.csv, alpha_bins.csv, D²min, the
/// phases and measure averages of summary.json).
class ScenarioCycles {
 public:
  /// The cycle clock the statistics follow (diag/cycle_clock.hpp).
  virtual const CycleClock& clock() const = 0;
  /// A cycle ended with these means; returns true when the run is done.
  virtual bool on_cycle_end(std::int64_t step, const CycleRow& row) = 0;
  /// At most how many cycles are left, counted from the start of the current one (the
  /// progress ETA); −1: not known yet (before the clock starts).
  virtual std::int64_t cycles_left() const = 0;

 protected:
  ~ScenarioCycles() = default;
};

/// Optional part: a run of the scenario continued or branched (docs/extend.md).
class ScenarioExtension {
 public:
  /// The config key of the end condition `wetdem run --resume DIR --set KEY=N` extends
  /// (nullptr: none), and N as this run's config has it.
  virtual const char* extend_key() const { return nullptr; }
  virtual std::int64_t extend_wanted() const { return 0; }
  /// Measure cycles done so far (those of a measure phase that ended included): what an
  /// extended end condition is checked against.
  virtual std::int64_t measure_cycles_done() const { return 0; }
  /// Continue a run that its protocol ended (phase done) as if it had not ended, because
  /// its end condition was extended. Returns false when the scenario cannot (nothing
  /// changed then).
  virtual bool reopen() { return false; }
  /// A new run starts from the loaded state of another (`--from`, Simulation::
  /// start_as_new_run): its protocol from the beginning, its own work measures at zero,
  /// the particles as they are. Returns empty when done, else why it cannot; nullopt: the
  /// scenario never can.
  virtual std::optional<std::string> restart_as_new_run(const Particles& p) {
    (void)p;
    return std::nullopt;
  }

 protected:
  ~ScenarioExtension() = default;
};

/// Optional part: what the scenario reports beyond the generic columns and fields.
class ScenarioReport {
 public:
  /// A wall of the scenario with its driver state and measured force (nullptr: none;
  /// the wall columns of timeseries.csv are nan then).
  virtual const WallState* wall(WallId w) const {
    (void)w;
    return nullptr;
  }
  /// A sheared periodic box (nullptr: none; its columns are nan then).
  virtual const ShearBoxState* shear_box() const { return nullptr; }
  /// Scalars for summary.json ("scenario" object): name, value.
  virtual std::vector<std::pair<std::string, double>> summary_values() const { return {}; }
  /// The width between its side walls (summary.json derived.lx; NaN: it has none).
  virtual double cell_width() const;
  /// How its protocol is shorter than the paper's, for summary.json (`shortened_note`)
  /// and for the terminal; empty: it is not shortened.
  virtual std::string shortened_note() const { return {}; }
  virtual std::string shortened_banner() const { return {}; }

 protected:
  ~ScenarioReport() = default;
};

/// A scenario type as the registry knows it: what scenario.type = `name` builds, from
/// which config, and what the run layer asks about it before a Simulation exists.
struct ScenarioType {
  std::string name;
  /// What it simulates, for scenario.type's doc ("the paper's shear cell").
  std::string doc;
  /// Its config keys: sections of its own, each block placed before a section of the
  /// registry (io's, or one of a type registered before it), in the order `wetdem config`
  /// prints them; a new scenario's sections go before "analysis".
  std::vector<config::KeyBlock> keys;
  /// Fills and checks the scenario's config from the config tree: its own keys, and their
  /// contradictions with the common keys it reads (time.dt, analysis.*). Throws
  /// InputError naming the keys. The result is what `make` receives (SimConfig holds it).
  std::function<std::any(const config::Tree&)> resolve;
  /// The scenario of a resolved config.
  std::function<std::unique_ptr<Scenario>(const ScenarioContext&, const std::any& config)> make;
  /// The scenario with the given particles (a run's, walls included, in id order) in
  /// place of those it would make: a resume or `--from` takes them from a checkpoint.
  /// Empty: the scenario makes its own, and the checkpoint overwrites them.
  std::function<std::unique_ptr<Scenario>(const ScenarioContext&, const std::any& config, std::vector<ParticleSpec>)>
      with_particles;
  /// The keys of its end condition that `--resume DIR --set` may change (docs/extend.md).
  std::vector<std::string> resume_keys;
  /// The keys that make its particles, which a run `--from` another may not change.
  std::vector<std::string> from_fixed_keys;
  /// output.events' default for it (true where bridge events are rare enough to log them
  /// all: the shear cell, the Lees–Edwards box).
  bool events_by_default = false;
};

/// The registered scenario types, in registration order (the built-in ones first).
const std::vector<ScenarioType>& scenario_types();
/// Add a scenario type (a test's, say). Throws RuntimeError for an empty or taken name, or
/// keys that do not fit the registry (a key twice, a section taken, an unknown `before`).
void register_scenario(ScenarioType type);
/// The type registered as `name` (nullptr: none).
const ScenarioType* find_scenario_type(const std::string& name);
/// The type registered as `name`; throws InputError naming scenario.type, the value and
/// the registered types.
const ScenarioType& scenario_type(const std::string& name);
/// "\"shear_cell\", \"particles\", ..." for messages.
std::string scenario_type_list();

/// Every config key: io's (the common sections) and every registered type's, scenario.type's
/// choices the registered names. Built when first asked for and again after a
/// register_scenario; a tree keeps the keys it was made over.
std::shared_ptr<const config::Registry> config_registry();
/// An empty config tree over config_registry(): what every config is parsed into (the CLI,
/// the sweep plan, the Python module, the tests).
config::Tree config_tree();

/// The scenario named by scenario.type, from its config (ScenarioType::resolve's result).
/// Throws InputError for an unknown type.
std::unique_ptr<Scenario> make_scenario(const std::string& type, const ScenarioContext& ctx,
                                        const std::any& config = {});

/// The config of type T in `config` (for ScenarioType::make): T{} when it is empty (a
/// SimConfig not built by resolve()); RuntimeError when it holds another type.
template <class T>
T scenario_config_as(const std::any& config, const char* type) {
  if (!config.has_value()) return T{};
  if (const T* c = std::any_cast<T>(&config)) return *c;
  throw RuntimeError(std::string("scenario \"") + type + "\": its config holds another scenario's");
}

}  // namespace wetdem

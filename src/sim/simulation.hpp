#pragma once
// The simulation: state, and one step pipeline with named stages (the stage names are
// also the timer keys):
//
//   protocol     the scenario's boundaries to t+dt (shear cell: servo half kick + drift,
//                shear shape)
//   kick_drift   half kick (v += F dt/2m, ω += τ dt/2I), drift (x += v dt), in one pass
//                with the rebuild check and the force pass's first part (zeroed forces,
//                packed records): integrate/velocity_verlet.hpp, kick_drift_prepare
//   neighbor     rebuild the Verlet list if some particle moved more than skin/2
//   force        pair kernels -> forces, torques, history, dissipation of this step
//   kick         second half kick
//   ledger       the scenario's boundary work (walls, driven particles) and the step's
//                dissipation into the ledger (shear cell: servo update from the wall forces)
//   diagnostics  cycle / α-bin accumulation, samples (pressures, stress), D²min,
//                phase transitions
//
// Everything that depends on what is simulated is the Scenario's (scenario/scenario.hpp);
// the cycle statistics run when the scenario has a cycle clock. Diagnostics only read the
// state. Writers (Runner) consume the events a step returns.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "contact/bridge_setup.hpp"
#include "contact/force_pass.hpp"
#include "core/error.hpp"
#include "core/rng.hpp"
#include "core/timer.hpp"
#include "diag/bridge_events.hpp"
#include "diag/cycle_stats.hpp"
#include "diag/dissipation.hpp"
#include "diag/energy.hpp"
#include "diag/profiles.hpp"
#include "neighbor/domain.hpp"
#include "neighbor/pair_list.hpp"
#include "scenario/scenario.hpp"
#include "sim/sim_config.hpp"
#include "state/particles.hpp"

namespace wetdem {

/// A numerical health check failed; the message says what, where, and what to change.
class HealthError : public RuntimeError {
 public:
  explicit HealthError(const std::string& what) : RuntimeError(what) {}
};

struct StepEvents {
  bool sampled = false;
  Sample sample;
  bool cycle_ended = false;
  CycleRow cycle_row;
  std::vector<BinRow> bin_rows;
  std::vector<ProfileRow> profile_rows;             ///< output.profiles: the cycle's rows (one per bin)
  std::vector<ProfileAlphaRow> profile_alpha_rows;  ///< profiles.alpha: the cycle's rows per α bin
  ProfileMap profile_map;                           ///< profiles.map: the cycle's map (map_ready)
  bool map_ready = false;
  /// profiles.every: a window of a scenario without cycles ended (profile_rows, profile_map)
  bool window_ended = false;
  bool phase_changed = false;
  bool done = false;
  bool d2min_ready = false;  ///< a D²min interval ended this step (values in last_d2min())
};

class Simulation {
  friend struct CheckpointIO;

 public:
  /// Build the scenario of the config (scenario.type).
  explicit Simulation(const SimConfig& cfg);
  /// The scenario of the config with these particles in place of those it would make
  /// (ScenarioType::with_particles: tests, benchmarks, a resume). Throws RuntimeError for
  /// a scenario that makes its own.
  Simulation(const SimConfig& cfg, const std::vector<ParticleSpec>& specs);
  /// Any scenario (one not in the registry yet, tests); `cfg` supplies the rest.
  Simulation(const SimConfig& cfg, std::unique_ptr<Scenario> scenario);

  /// One step of the pipeline.
  StepEvents step();
  /// True when the run has reached its end (protocol done, or t_end).
  bool finished() const;
  /// A run its protocol ended (finished(), not by t_end) whose end condition was extended
  /// (built from the extended config, loaded from the final checkpoint): continue it
  /// exactly as the run would have gone on had its end not come: the scenario back in its
  /// last phase, the next cycle's statistics and D²min interval opened. Returns false
  /// (nothing changed) when the scenario cannot.
  bool reopen();
  /// `wetdem run CONFIG --from DIR`: this Simulation (built from the new config) holds the
  /// particles, pair list and scenario state of DIR's last checkpoint
  /// (load_checkpoint_as_new_run); make it a new run at step 0 that starts from that
  /// state: ledger, statistics, D²min, RNG (the new seed) and counters fresh, the
  /// scenario's protocol from its beginning (Scenario::restart_as_new_run), the bridges the
  /// new config cannot hold removed, the list rebuilt for the new reach (the springs and
  /// bridges carried by id) and F(0) computed with the new laws, as a fresh run does.
  /// Returns why it cannot (empty: done).
  std::string start_as_new_run();

  // ---- views ----
  const SimConfig& config() const { return cfg_; }
  Particles& particles() { return p_; }
  const Particles& particles() const { return p_; }
  PairList& pairs() { return pl_; }
  const PairList& pairs() const { return pl_; }
  const Domain& domain() const { return dom_; }
  const Ledger& ledger() const { return ledger_; }
  Ledger& ledger() { return ledger_; }
  const ForceParams& force_params() const { return fp_; }
  Stored stored() const { return stored_energies(p_, pl_, dom_, fp_); }
  const Stored& stored_at_start() const { return stored0_; }
  Scenario& scenario() { return *scen_; }
  const Scenario& scenario() const { return *scen_; }
  /// The scenario's cycle clock (nullptr: no cycles).
  const CycleClock* clock() const {
    const ScenarioCycles* c = scen_->cycles();
    return c ? &c->clock() : nullptr;
  }
  std::int64_t step_count() const { return step_; }
  double time() const { return static_cast<double>(step_) * cfg_.dt; }
  std::int64_t end_step() const { return end_step_; }
  StageTimers& timers() { return timers_; }
  const StageTimers& timers() const { return timers_; }
  const NeighborBuilder& neighbor() const { return nb_; }
  NeighborBuilder& neighbor() { return nb_; }
  Rng& rng() { return rng_; }
  const StepTotals& last_totals() const { return last_tot_; }
  /// output.events: the bridge events of the last force pass (the last step, or the
  /// initial pass at the start), with the births of the live bridges.
  const BridgeEventLog& bridge_events() const { return events_; }
  /// Each listed pair's bridge event in the last force pass (ForceParams::record_events,
  /// record_losses: on with output.events, output.dissipation or output.profiles), indexed
  /// like pairs(); the arrays not asked for are empty. Its losses are in the pairs' own sums
  /// (pairs().own_*). Read only (tests: the per-pair energy balance of
  /// tests/validation/residual_test.cpp).
  const PairRecord& last_pair_record() const { return scratch_.rec; }
  /// output.dissipation: each particle's cumulative share of every loss (off: `on` false).
  const LossShares& loss_shares() const { return shares_; }
  /// Every particle's share now, [LossShares::kChannels id + c] (empty when off).
  std::vector<double> loss_shares_now() const { return shares_.share_now(p_, pl_); }
  Phase phase() const { return scen_->phase(); }
  double alpha() const { return clock() ? clock()->alpha_at(step_) : 0.0; }
  /// Cycle (1-based) of the step just completed (0 while compressing, or without cycles).
  std::int64_t cycle() const { return clock() ? clock()->cycle_of(step_) : 0; }

  /// The current sample (pressures and counts) from the last force pass' virial.
  Sample make_sample(const StepTotals& t) const;
  /// The profiles across the height (output.profiles; nullptr: off).
  const Profiles* profiles() const { return prof_ ? &*prof_ : nullptr; }
  /// Per-particle D²min of the last completed interval, indexed by system slot (id order).
  const std::vector<double>& last_d2min() const { return d2_last_; }
  std::int32_t slot_of_id(std::int32_t id) const { return slot_of_id_[static_cast<std::size_t>(id)]; }

  /// Determinism hash of positions, velocities and spins in id order.
  std::uint64_t state_hash() const;

  void set_threads(int n) { threads_ = n < 1 ? 1 : n; }
  int threads() const { return threads_; }
  /// Check health now (NaN, overlaps, escapes). Throws HealthError.
  /// `dynamics`: also the displacement per step against the skin and the energies (finite);
  /// false for the check of an initial state, which has not moved yet.
  void check_health(bool dynamics = true) const;
  /// Rebuild the neighbour list now.
  void rebuild();
  /// The particles' positions, velocities or spins were set from outside the step (the
  /// Python module's writable views): the neighbour list rebuilt for them (its reference
  /// positions reset; the system particles may be re-sorted), the bridges of pairs now
  /// touching formed, and F(t) of the next first half kick computed at the new state, as a
  /// start does (initial forces). The pair history (tangential springs) is kept: the pass
  /// that computes F(t) does not advance it. The caller checks the new state first.
  void state_changed();
  /// Before a caller may move particles (and then call state_changed): the profiles' pair
  /// sums are deposited at the positions of now, where their losses happened.
  void before_state_write() {
    if (prof_) prof_->deposit(p_, pl_, dom_);
  }

  // ---- state that checkpoints carry (CheckpointIO is a friend) ----
  struct D2State {
    bool active = false;
    std::int64_t start_step = 0;
    std::vector<double> x0, y0;
  };

 private:
  void setup();
  void initial_forces();
  void collect_events(std::int64_t step, bool booked);
  bool want_sample(std::int64_t step) const;
  void check_dynamics(double t) const;
  void diagnostics(StepEvents& ev, const StepTotals& tot, double ew, bool sample);
  void d2min_step(StepEvents& ev);
  void begin_cycle(std::int64_t cycle, const Stored& s);
  void setup_profiles();
  /// The rows (and map) of the profiles' cycle or window `n`, into `ev`.
  void end_profiles(StepEvents& ev, std::int64_t n, Phase phase);
  /// Whether the pass of step `step` counts in the profiles (in a cycle, or a window of a
  /// scenario without cycles), and its α slot (profiles.alpha; else −1).
  bool profile_counts() const;
  int profile_slot(std::int64_t step) const;
  /// profiles.every: the samples of a scenario without cycles, and its window's end.
  void profile_window(StepEvents& ev);
  SimConfig cfg_;
  std::unique_ptr<Scenario> scen_;
  Particles p_;
  PairList pl_;
  Domain dom_;
  contact::BridgeSetup bs_;
  ForceParams fp_;
  ForceScratch scratch_;
  NeighborBuilder nb_;
  CycleStats stats_;
  Ledger ledger_;
  Stored stored0_;
  StepTotals last_tot_;
  BridgeEventLog events_;  ///< output.events (fp_.record_events)
  LossShares shares_;
  Rng rng_;
  StageTimers timers_;
  std::int64_t step_ = 0;
  std::int64_t end_step_ = -1;  ///< hard step limit (-1: none)
  std::int64_t last_sample_step_ = 0;
  int threads_ = 1;
  std::vector<std::int32_t> perm_;
  // D²min
  std::vector<std::int32_t> slot_of_id_;
  std::vector<std::int32_t> id_of_slot_;
  std::int64_t d2_steps_ = 0;
  D2State d2_;
  std::vector<double> d2_last_;
  std::optional<Profiles> prof_;  ///< output.profiles
};

}  // namespace wetdem

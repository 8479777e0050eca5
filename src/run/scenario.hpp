#pragma once
// What src/run asks the run's scenario (scenario/scenario.hpp), in one place. The run
// layer names no scenario: what it does differently per scenario (wall and box columns,
// cycles.csv and alpha_bins.csv, the phases and measure averages of summary.json, the
// shortened-protocol note, the ETA, the end condition a resume extends, where a resumed
// run's particles come from) is a question to the Scenario's optional parts or, before a
// Simulation exists, to its registry entry (ScenarioType).
#include <string>

#include "scenario/scenario.hpp"
#include "sim/simulation.hpp"

namespace wetdem::run {

/// The run's statistics run in cycles (cycles.csv, alpha_bins.csv, phases in summary.json).
inline bool has_cycles(const Simulation& sim) {
  return sim.clock() != nullptr;
}

/// A wall of the run's scenario (nullptr: it has none; the wall columns are then nan).
inline const WallState* wall(const Simulation& sim, WallId w) {
  const ScenarioReport* r = sim.scenario().report();
  return r ? r->wall(w) : nullptr;
}

/// The sheared periodic box of the run's scenario (nullptr: none).
inline const ShearBoxState* shear_box(const Simulation& sim) {
  const ScenarioReport* r = sim.scenario().report();
  return r ? r->shear_box() : nullptr;
}

/// Before a Simulation exists: a resumed run (or one --from another) takes its particles
/// from the checkpoint (the scenario would otherwise read or make them again).
inline bool takes_checkpoint_particles(const SimConfig& c) {
  return static_cast<bool>(scenario_type(c.scenario).with_particles);
}

/// How the run's protocol is shorter than the paper's (summary.json "shortened_note");
/// empty: it is not.
inline std::string shortened_note(const Simulation& sim) {
  const ScenarioReport* r = sim.scenario().report();
  return r ? r->shortened_note() : std::string();
}

}  // namespace wetdem::run

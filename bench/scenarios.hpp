#pragma once
// Scenarios shared by the benchmarks: the default wet/dry shear cell after compression
// (the state the paper's protocol spends its time in), of any size (Lx and Ly scaled by
// √k keep the aspect and the shear protocol valid), and dense periodic packs.
#include <cmath>
#include <string>
#include <vector>

#include <fmt/format.h>

#include "io/config.hpp"
#include "scenario/scenario.hpp"
#include "sim/sim_config.hpp"
#include "sim/simulation.hpp"

namespace wetdem::bench {

inline SimConfig cell_config(double scale, bool wet, const std::vector<std::string>& extra = {}) {
  config::Tree t = config_tree();
  config::apply_override(fmt::format("shear_cell.lx={}", 47.0 * std::sqrt(scale)), t);
  config::apply_override(fmt::format("shear_cell.ly={}", 17.0 * std::sqrt(scale)), t);
  config::apply_override(fmt::format("capillary.enabled={}", wet ? "true" : "false"), t);
  for (const auto& s : extra) config::apply_override(s, t);
  return resolve(t);
}

/// Run a shear cell through compression (at most `max_steps`) so it is a dense pack.
inline void compress(Simulation& sim, std::int64_t max_steps) {
  sim.timers().set_enabled(false);
  for (std::int64_t k = 0; k < max_steps && sim.phase() == Phase::compress; ++k) sim.step();
  sim.timers().set_enabled(true);
  sim.timers().reset();
}

}  // namespace wetdem::bench

#pragma once
// What every scenario is told besides its own config. Each scenario's config struct is
// its own (ShearCellConfig in shear_cell.hpp, ParticleFileConfig and LeesEdwardsConfig in
// their scenario headers), filled and checked by its ScenarioType::resolve from its config
// keys (ScenarioType::keys, declared in its .cpp); SimConfig holds it without knowing its
// type. The scenario layer never sees SimConfig.
#include <cstdint>
#include <string>

#include "contact/laws/capillary.hpp"
#include "state/particles.hpp"

namespace wetdem {

/// A run must count its steps in 64-bit integers with room to spare: the most steps a
/// run, or a cycle, may take.
inline constexpr double kMaxRunSteps = 1e15;

/// What every scenario is told besides its own section.
struct ScenarioContext {
  double dt = 0.02;  ///< time.dt
  double t_end = 0;  ///< time.t_end (0: none)
  MassScaling mass_scaling = MassScaling::d2;
  double gravity = 0;          ///< g in simulation units along −y (0: off)
  double cohesion_force = 0;   ///< F_c(0) of a pair of average disks (0 when dry): the cohesion number's scale
  bool capillary = false;      ///< capillary.enabled: bridges reach beyond contact (a periodic box's size check)
  capillary::Params bridge{};  ///< the bridge law (its rupture distance)
};

}  // namespace wetdem

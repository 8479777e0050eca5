#pragma once
// The configuration each scenario needs, and nothing more: SimConfig (sim/sim_config.hpp)
// holds these as members and resolve() fills and checks them from the config keys named
// in the comments (io/config_registry.cpp). The scenario layer never sees SimConfig.
#include <cstdint>
#include <string>

#include "contact/laws/capillary.hpp"
#include "state/particles.hpp"

namespace wetdem {

/// scenario.type = "shear_cell": the paper's cell (docs/model.md §6).
struct ShearCellConfig {
  // [shear_cell] geometry and the initial pack
  double lx = 47, ly = 17, d_min = 0.8, d_max = 1.2, wall_d = 1.0, wall_spacing = 1.0, grid_spacing = 0,
         init_speed = 0.1;
  std::int64_t n_particles = 0;
  /// shear_cell.packing: a CSV (io/particle_csv.hpp) of the system particles, resolved
  /// path; empty: the cell generates its pack on a grid
  std::string packing;
  double packing_max_overlap = 0.4;  ///< health.max_overlap: how far a packed disk may press into a wall
  // [walls]
  double wall_mass = 0, wall_damping = 1.0;
  // [protocol]
  double p_init = 0.2, period = 2000, alpha_max_deg = 4;
  bool first_down = false;  ///< protocol.first_direction = "down"
  double compress_max_time = 5000, compress_ke_tol = 1e-8, compress_v_tol = 1e-4, compress_p_tol = 0.01,
         compress_hold_time = 20;
  std::int64_t servo_min_cycles = 1, servo_max_cycles = 2, fixed_min_cycles = 1, fixed_max_cycles = 2,
               measure_cycles = 3;
  double servo_tol = 2e-3, fixed_tol = 0.02;
  // derived
  double alpha_max = 0;  ///< radians
};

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
};

/// scenario.type = "lees_edwards": a fully periodic pack sheared by Lees–Edwards boundaries
/// (docs/experiments/lees_edwards.md).
struct LeesEdwardsConfig {
  // [lees_edwards]
  std::int64_t n_particles = 400;
  double d_min = 0.8, d_max = 1.2, aspect = 1.0, phi_init = 0.5;
  bool oscillatory = false;    ///< mode = "oscillatory" (else "steady")
  double shear_rate = 1e-3;    ///< γ̇ of the steady mode, 1/τc
  double amplitude = 0.1;      ///< γ0 of the oscillatory mode (strain)
  double period = 2000;        ///< T of the oscillatory mode, τc
  double window = 0.5;         ///< strain per statistics window of the steady mode
  bool constant_stress = true; ///< normal = "stress" (else "volume": ly fixed after compression)
  double p_target = 0.1;       ///< normal stress p_yy: the compression's target, and the shear's with "stress"
  double servo_damping = 1.0;  ///< d ly/dt = (p_yy − p_target) / servo_damping
  double compress_max_time = 5000, compress_ke_tol = 1e-7, compress_p_tol = 0.01, compress_hold_time = 20;
  std::int64_t settle_cycles = 1, measure_cycles = 4;
};

/// What every scenario is told besides its own section.
struct ScenarioContext {
  double dt = 0.02;     ///< time.dt
  double t_end = 0;     ///< time.t_end (0: none)
  MassScaling mass_scaling = MassScaling::d2;
  double gravity = 0;   ///< g in simulation units along −y (0: off)
  double cohesion_force = 0;  ///< F_c(0) of a pair of average disks (0 when dry): the cohesion number's scale
  bool capillary = false;     ///< capillary.enabled: bridges reach beyond contact (a periodic box's size check)
  capillary::Params bridge{}; ///< the bridge law (its rupture distance)
};

}  // namespace wetdem

#pragma once
// The paper's shear cell (paper §II B; docs/model.md §6): a rectangular box of system disks
// between four walls made of particles.
//
// Geometry (x = 0 at the centre of the cell):
//  - interior width Lx between the faces of the left/right walls, interior height Ly
//    between the faces of the top/bottom walls (initially);
//  - top/bottom walls: rows of monodisperse wall particles whose centres span
//    x ∈ [−Lx/2, Lx/2] (the endpoints of the parabola sit at x = ±Lx/2 and never move),
//    baseline C at Ly/2 + wall_d/2 (top) and −Ly/2 − wall_d/2 (bottom);
//  - left/right walls: fixed columns at x = ±(Lx/2 + wall_d/2), tall enough for every
//    position of the top and bottom walls (they overlap the row ends: wall–wall pairs
//    do not interact, and no gap is left at the corners);
//  - system particles: diameters uniform in [d_min, d_max], on a rectangular grid of
//    spacing grid_spacing (default d_max) centred in the box, velocities uniform in
//    ±init_speed (total momentum removed). Everything is drawn from the seed.
#include <cstdint>
#include <string>
#include <vector>

#include "core/rng.hpp"
#include "scenario/scenario_config.hpp"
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

/// The paper's protocol period T = 2π h_max / v_max (docs/model.md §6): a run with another
/// period, or fewer than 15 measure cycles, is a shortened protocol.
double paper_period();

/// The four walls; the value is the particle's `wall` index (Particles::wall).
enum class WallId : std::int32_t { bottom = 0, top = 1, left = 2, right = 3 };
inline constexpr int kNumWalls = 4;
inline constexpr int index(WallId w) {
  return static_cast<int>(w);
}
const char* wall_name(WallId w);

struct ShearCellGeometry {
  double lx = 47, ly = 17, wall_d = 1;
  double c_bottom0 = 0, c_top0 = 0;  ///< initial baselines
  std::int64_t n_grid_x = 0, n_grid_y = 0;
};

/// Build the particle specs of the cell (system particles first, then walls
/// bottom, top, left, right). `packing`: the system particles to place (shear_cell.packing,
/// already checked) instead of the generated grid; null: generate them.
std::vector<ParticleSpec> build_shear_cell(const ShearCellConfig& c, MassScaling mass_scaling, Rng& rng,
                                           ShearCellGeometry& geo, const std::vector<ParticleSpec>* packing = nullptr);

/// Check the system particles of shear_cell.packing (read from `name`) against the cell
/// of `c`: every row of group system, diameters in (0, min(10, ly/2)], every disk inside
/// the walls' faces (x = ±lx/2, y = ±ly/2) up to an overlap of `max_overlap` of the smaller
/// diameter (health.max_overlap), as a contact may be. Throws InputError naming the
/// particle (its row), where it is and the limits.
void check_packing(const std::vector<ParticleSpec>& specs, const ShearCellConfig& c, double max_overlap,
                   const std::string& name);

}  // namespace wetdem

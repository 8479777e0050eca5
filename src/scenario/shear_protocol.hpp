#pragma once
// Wall drivers and the shear protocol of the paper (§II B; docs/model.md §6) as phases:
//
//   compress     both walls rigid, vertical, under P_init (servo) until the pack is at rest
//   shear_servo  phase A: parabolic shear; bottom baseline fixed, top baseline under P_init,
//                until the cycle-mean gap is stationary
//   shear_fixed  phase B: both baselines fixed, until the cycle-mean stress-tensor pressure
//                is constant
//   measure      the cycles the statistics use
//
// Wall shape while shearing: y_j(t) = C + h(t) (1 − (2 x_j / Lx)²), h = (Lx/2) tan α(t),
// α(t) from the cycle clock (diag/cycle_clock.hpp), the same h for top and bottom. A wall
// particle's velocity is the time derivative of its prescribed motion (at the half step,
// the velocity with which it moves during the step), so it enters damping and friction.
//
// Servo: a rigid wall of mass M (default: its number of particles × m̄) obeys
//   M C̈ = ∓P_init Lx + F_system,y − γ M Ċ
// integrated by velocity Verlet with the particles (γ = walls.damping). The force of the
// system on the wall is the sum over its particles of the pair forces.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "diag/cycle_clock.hpp"
#include "diag/phase.hpp"
#include "io/binio.hpp"
#include "scenario/scenario_config.hpp"
#include "scenario/shear_cell.hpp"
#include "state/particles.hpp"

namespace wetdem {

struct WallState {
  std::int32_t begin = 0, end = 0;  ///< particle index range
  bool moving = false;              ///< top/bottom (rows that move); sides are fixed
  double outward = 0;               ///< +1 top (outward = +y), −1 bottom, 0 sides
  bool servo = false;               ///< baseline follows the servo law
  bool sheared = false;             ///< parabolic shape applied
  double base = 0, vel = 0, acc = 0;
  double mass = 1;
  // measured after each force pass
  double force_x = 0, force_y = 0;  ///< force of the system on the wall
  double pressure = 0;              ///< Σ f·ν / Lx (ν outward unit normal of the shape)
  double work = 0;                  ///< cumulative work done by this wall on the system
};

/// One phase of a run and why it ended (summary.json "phases").
struct PhaseRecord {
  Phase phase = Phase::compress;
  std::int64_t start_step = 0, end_step = -1, cycles = 0;
  std::string reason;
};

/// The phase, its cycle clock's start and the time in it as checkpoint fields, one list for
/// both directions; the reader refuses a phase past `last` (the scenario's last phase).
template <class A, class P, class C, class N, class T>
void phase_clock_fields(A& a, P& phase, Phase last, C& clock, N& cycles_in_phase, T& hold_time) {
  a.field("phase", phase);
  if constexpr (io::reads<A>)
    if (static_cast<std::int32_t>(phase) < 0 || static_cast<std::int32_t>(phase) > static_cast<std::int32_t>(last))
      a.bad("phase", "is not a phase");
  std::int64_t shear_start = clock.shear_start();
  a.field("shear_start", shear_start);
  if constexpr (io::reads<A>) clock.start(shear_start);
  a.field("cycles_in_phase", cycles_in_phase);
  a.field("hold_time", hold_time);
}

/// The phase history as checkpoint fields (a count, then each record), one list for both
/// directions (io::FieldWriter with a const vector, io::FieldReader); the reader refuses
/// an implausible count (r.bad).
template <class A, class H>
void phase_history_fields(A& a, H& history) {
  std::uint64_t n = history.size();
  a.field("n_phases", n);
  if constexpr (io::reads<A>) {
    if (n > 1000) a.bad("n_phases", "is not plausible");
    history.assign(static_cast<std::size_t>(n), PhaseRecord{});
  }
  for (auto& h : history) {
    a.field("phase", h.phase);
    a.field("start_step", h.start_step);
    a.field("end_step", h.end_step);
    a.field("cycles", h.cycles);
    a.field("reason", h.reason);
  }
}

/// Measured cycles completed by a scenario now in `phase` (`cycles` into it) with this
/// history: those of the measure phase, running or just ended; 0 before it.
std::int64_t measure_cycles_done(Phase phase, std::int64_t cycles, const std::vector<PhaseRecord>& h);

class ShearProtocol {
 public:
  /// `gravity`: g in simulation units (0: off); with gravity the bottom servo of the
  /// compression carries the weight of the pack (docs/model.md §6.4).
  void init(const ShearCellConfig& c, double dt, double gravity, const ShearCellGeometry& geo, const Particles& p);

  /// Set wall positions for step+1 and their velocities during the step (step → step+1).
  void move_walls(Particles& p, std::int64_t step);
  /// After the force pass of step+1: servo update and wall forces/pressures. Returns the
  /// work done by the walls on the system during the step (trapezoid, consistent with
  /// velocity Verlet).
  double after_force(Particles& p, bool initial = false);
  /// Before the first force pass: the walls' previous positions are their positions.
  void set_previous_positions(const Particles& p);

  /// Compression check on a sample; returns true when compression ends now.
  bool compress_sample(std::int64_t step, double ke_per_particle, double dt_since_last);
  /// End of a cycle with its means; advances the phase. Returns true if the run is done.
  bool cycle_end(std::int64_t step, double gap_mean, double p_stress_mean);

  /// The run ended after its measure cycles (phase done): go back into the measure phase,
  /// in the state start_phase(done) left it (an extended protocol.measure_cycles).
  /// Returns false (and changes nothing) in any other phase.
  bool reopen();
  /// Measure cycles completed so far (0 before the measure phase).
  std::int64_t measure_cycles_done() const;

  const CycleClock& clock() const { return clock_; }
  Phase phase() const { return phase_; }
  double gap() const;  ///< C_top − C_bot − wall_d (interior height)
  double area() const { return lx_ * gap(); }
  double lx() const { return lx_; }
  double p_init() const { return p_init_; }
  /// The pressure a servo wall is driven to: P_init for the top wall; for the bottom wall
  /// P_init + W/Lx, W the weight of the system particles (W = 0 without gravity).
  double target_pressure(WallId id) const { return id == WallId::bottom ? p_init_ + weight_ / lx_ : p_init_; }
  const std::vector<PhaseRecord>& history() const { return history_; }
  WallState& wall(WallId w) { return walls_[static_cast<std::size_t>(index(w))]; }
  const WallState& wall(WallId w) const { return walls_[static_cast<std::size_t>(index(w))]; }

  /// Checkpoint: every field by name (io/binio.hpp). load() checks the layout against
  /// this protocol (built from the same config) and throws InputError if it differs.
  void save(io::FieldWriter& w) const;
  void load(io::FieldReader& r);

 private:
  /// The checkpoint's field list, written once for save() and load(); `built` is the
  /// protocol of the run's config that a loaded layout must match.
  template <class A, class S>
  static void state_fields(A& a, S& s, const ShearProtocol& built);
  void start_phase(Phase ph, std::int64_t step, const std::string& reason_prev);
  double h_at_phase(double phi) const;
  double hdot_at_phase(double phi) const;

  CycleClock clock_;
  std::array<WallState, kNumWalls> walls_{};  ///< indexed by WallId (wall())
  // per non-system particle (index k − n_system): shape factor, previous y and force
  std::vector<double> shape_, y_prev_, fx_prev_, fy_prev_;
  double h_now_ = 0.0;  ///< h at the current positions
  double lx_ = 47, wall_d_ = 1, dt_ = 0.02, p_init_ = 0.2, damping_ = 1;
  double weight_ = 0;  ///< Σ m g over the system particles
  std::size_t n_system_ = 0;
  Phase phase_ = Phase::compress;
  std::int64_t cycles_in_phase_ = 0;
  double hold_time_ = 0;
  double last_gap_mean_ = 0, last_p_mean_ = 0;
  bool have_last_ = false;
  // config copies
  double ke_tol_ = 0, v_tol_ = 0, p_tol_ = 0, hold_needed_ = 0, compress_max_time_ = 0;
  std::int64_t servo_min_ = 0, servo_max_ = 0, fixed_min_ = 0, fixed_max_ = 0, measure_ = 0;
  double servo_tol_ = 0, fixed_tol_ = 0;
  std::vector<PhaseRecord> history_;
};

}  // namespace wetdem

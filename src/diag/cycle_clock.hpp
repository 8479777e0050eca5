#pragma once
// The cycle clock of an oscillatory shear (docs/model.md §6):
//
//   α(t) = α_m sin(2π (t − t_s) / T),  T = steps_per_cycle · dt,
//
// with α_m signed (negative when the first half-cycle shears down). The period is a whole
// number of steps, so a cycle ends exactly on a step and α returns exactly to 0. Before
// the shear starts (t_s unset) α = 0, the branch is "up" and the cycle number is 0.
//
// A value type: the scenario that shears owns one and starts it; the statistics (cycle
// rows, α bins, D²min intervals) only read it.
#include <cmath>
#include <cstdint>
#include <numbers>

#include "core/units.hpp"

namespace wetdem {

class CycleClock {
 public:
  CycleClock() = default;
  /// `alpha_m` signed amplitude (radians), `steps_per_cycle` ≥ 1, time step `dt`.
  CycleClock(double alpha_m, std::int64_t steps_per_cycle, double dt)
      : alpha_m_(alpha_m), spc_(steps_per_cycle), dt_(dt) {}

  /// The shear starts at `step` (t_s = step · dt); −1: not started.
  void start(std::int64_t step) { shear_start_ = step; }
  bool started() const { return shear_start_ >= 0; }

  double alpha_at(std::int64_t step) const {
    if (shear_start_ < 0 || step < shear_start_) return 0.0;
    return alpha_m_ * std::sin(phase_at(step));
  }
  /// dα/dt > 0 at `step` (branch "up").
  bool rising_at(std::int64_t step) const {
    if (shear_start_ < 0 || step < shear_start_) return true;
    return alpha_m_ * std::cos(phase_at(step)) > 0.0;
  }
  /// Cycle (1-based) containing the step that ends at `step`; 0 before shearing.
  std::int64_t cycle_of(std::int64_t step) const {
    if (shear_start_ < 0 || step <= shear_start_) return 0;
    return (step - shear_start_ - 1) / spc_ + 1;
  }
  bool is_cycle_end(std::int64_t step) const {
    return shear_start_ >= 0 && step > shear_start_ && (step - shear_start_) % spc_ == 0;
  }
  /// Steps since the start of the current cycle (0 at a cycle boundary).
  std::int64_t offset_in_cycle(std::int64_t step) const { return (step - shear_start_) % spc_; }

  double alpha_m() const { return alpha_m_; }               ///< signed amplitude
  double amplitude() const { return std::fabs(alpha_m_); }  ///< |α_m|
  std::int64_t steps_per_cycle() const { return spc_; }
  std::int64_t shear_start() const { return shear_start_; }
  double dt() const { return dt_; }
  double period_effective() const { return static_cast<double>(spc_) * dt_; }

 private:
  double phase_at(std::int64_t step) const {
    const std::int64_t k = (step - shear_start_) % spc_;
    return 2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(spc_);
  }

  double alpha_m_ = 0.0;
  std::int64_t spc_ = 1;
  double dt_ = 0.02;
  std::int64_t shear_start_ = -1;
};

}  // namespace wetdem

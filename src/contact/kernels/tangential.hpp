#pragma once
// Tangential contact law: Cundall & Strack (1979) spring with a dashpot and a Coulomb
// cap (paper appendix, SPEC.md §2).
//
// In 2D the tangent is t = perp(n) = (−n_y, n_x) and the spring is one number ξ along t;
// storing it as a scalar along the current t carries the spring with the contact as the
// pair rotates (the re-projection ξ' = ξ − n (n·ξ) of the paper, without its O(θ²)
// shrinkage). The relative tangential velocity of the contact points includes rotation:
//
//   v_t = (v_i − v_j)·t − (R_i ω_i + R_j ω_j)
//
// (arms R_i, R_j: the disk radii, as LAMMPS gran/hooke/history). With F_t the force
// on i along t, the torques are τ_i = −R_i F_t and τ_j = −R_j F_t, so that the power
// F_t v_t is exactly what the pair loses or stores: translation and rotation balance.
//
// One step: ξ* = ξ + v_t dt, F* = −kt ξ* − ηt m̄ v_t. If |F*| > μ|F_n| the force is
// capped, F_t = μ|F_n| F*/|F*|, and the spring is shortened to stay consistent with the
// cap. Two rules (config material.slip_rule):
//  - scaled (default): spring and dashpot are scaled by the same factor s = μ|F_n|/|F*|,
//    ξ = s ξ*, dashpot force s(−ηt m̄ v_t). The spring is always shortened along its own
//    direction, and both loss channels (dashpot, slip) stay non-negative;
//  - luding: kt ξ = −(F_t + ηt m̄ v_t) (Luding 2008; LAMMPS gran/hooke/history,
//    MercuryDPM). When the dashpot alone exceeds the cap (fast sliding) this stretches
//    the spring backwards and the slip channel turns negative.
// Both agree to first order in ηt m̄ v_t / (kt ξ), i.e. in slow sliding; the friction
// force itself is the same. The force always decomposes as −kt ξ plus the dashpot part.
//
// Energy, integrated consistently with velocity Verlet (trapezoid in time, see
// docs/model.md "energy ledger"): over a step with tangential displacement a = v_t dt,
//   tangential dashpot loss  −(f_d,old + f_d,new)/2 · a
//   Coulomb slip loss        kt (ξ_old + ξ_new)/2 · (ξ* − ξ_new)
// (the trapezoid spring force times the slip distance). With the stored energy
// kt ξ²/2 these account exactly for the trapezoid work of F_t on the contact.
#include <cmath>

namespace wetdem::kernels {

enum class SlipRule : int { scaled = 0, luding = 1 };

struct TangentialParams {
  double kt = 0.0;     ///< tangential spring constant
  double eta_t = 0.0;  ///< tangential damping rate (× reduced mass)
  double mu = 0.0;     ///< Coulomb friction coefficient
  SlipRule rule = SlipRule::scaled;
};

struct TangentialResult {
  double force = 0.0;  ///< F_t on particle i along t
  double xi = 0.0;     ///< spring after the step (shortened when sliding)
  double damp = 0.0;   ///< dashpot part of the force (−ηt m̄ v_t, scaled when sliding by the scaled rule)
  double slip = 0.0;   ///< energy lost to Coulomb slip this step (≥ 0 unless the dashpot alone exceeds the cap)
  bool sliding = false;
};

/// One step of the Cundall–Strack law. xi_old: spring at the start of the step;
/// vt: tangential relative velocity; fn_abs: |F_n| for the cap.
inline TangentialResult tangential_step(double xi_old, double vt, double fn_abs, double m_red, double dt,
                                        const TangentialParams& p) {
  TangentialResult r;
  const double xi_trial = xi_old + vt * dt;
  r.damp = -p.eta_t * m_red * vt;
  const double f_trial = -p.kt * xi_trial + r.damp;
  const double cap = p.mu * fn_abs;
  if (std::fabs(f_trial) > cap) {
    r.force = std::copysign(cap, f_trial);
    if (p.rule == SlipRule::scaled) {
      const double s = cap / std::fabs(f_trial);
      r.xi = s * xi_trial;
      r.damp *= s;
    } else {
      r.xi = -(r.force - r.damp) / p.kt;
    }
    r.sliding = true;
    r.slip = 0.5 * p.kt * (xi_old + r.xi) * (xi_trial - r.xi);
  } else {
    r.force = f_trial;
    r.xi = xi_trial;
  }
  return r;
}

/// Elastic energy stored in the tangential spring, kt ξ² / 2.
inline double tangential_energy(double xi, const TangentialParams& p) { return 0.5 * p.kt * xi * xi; }

}  // namespace wetdem::kernels

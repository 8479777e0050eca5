#pragma once
// Tangential contact law: Cundall & Strack (1979) spring with a dashpot and a Coulomb
// cap (docs/model.md §2.2).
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
// capped at μ|F_n| along F*, and the spring is shortened to stay consistent with the
// cap. Two rules (config material.slip_rule):
//  - scaled (default): spring and dashpot are scaled by the same factor s = μ|F_n|/|F*|,
//    ξ = s ξ*, dashpot force s(−ηt m̄ v_t), F_t = s F*. The spring is always shortened
//    along its own direction, and both loss channels (dashpot, slip) stay non-negative;
//  - luding: F_t = μ|F_n| sign(F*), kt ξ = −(F_t + ηt m̄ v_t) (Luding 2008; LAMMPS
//    gran/hooke/history, MercuryDPM). When the dashpot alone exceeds the cap (fast
//    sliding) this stretches the spring backwards and the slip channel turns negative.
//  - untruncated: F_t = μ|F_n| sign(F*) and ξ = ξ* always: the spring is never shortened,
//    only the force is capped (the paper's appendix read literally). The force is then no
//    longer −kt ξ plus the dashpot: the cap removes F_t − F*, and the stored kt ξ²/2 may
//    grow while the contact slides (an active law; docs/model.md §2.4).
// The first two agree to first order in ηt m̄ v_t / (kt ξ), i.e. in slow sliding; the
// friction force itself is the same in all three. The force always decomposes as −kt ξ
// plus a non-spring part (`damp`: the dashpot, plus the cap's share under untruncated).
//
// Energy, integrated consistently with velocity Verlet (trapezoid in time, docs/model.md
// §5): over a step with tangential displacement a = v_t dt,
//   tangential dashpot loss  −(f_d,old + f_d,new)/2 · a
//   Coulomb slip loss        kt (ξ_old + ξ_new)/2 · (ξ* − ξ_new)
// (the trapezoid spring force times the slip distance). With the stored energy
// kt ξ²/2 these account exactly for the trapezoid work of F_t on the contact.
//
// Written once over the number type T (core/simd.hpp): every branch is a select. The
// parameters are in laws/law_params.hpp, the rules in laws/law_models.hpp.
#include "contact/laws/law_models.hpp"
#include "core/simd.hpp"

namespace wetdem::laws {

template <class T>
struct TangentialStep {
  T force;     ///< F_t on particle i along t
  T xi;        ///< spring after the step (shortened when sliding)
  T xi_trial;  ///< ξ* = ξ_old + v_t dt
  T damp;      ///< non-spring part F_t + kt ξ: the dashpot −ηt m̄ v_t (scaled when sliding by the scaled
               ///< rule; with the cap's share F_t − F* under untruncated)
  T slip;      ///< energy lost to Coulomb slip this step, kt (ξ_old + ξ)/2 (ξ* − ξ); 0 when sticking
  simd::mask_t<T> sliding;
};

inline namespace WETDEM_ARCH_NS {

/// One step of the Cundall–Strack law with slip rule R. xi_old: spring at the start of
/// the step; vt: tangential relative velocity; fn_abs: |F_n| for the cap.
template <SlipRule R, class T>
WETDEM_INLINE TangentialStep<T> tangential_step(const T& xi_old, const T& vt, const T& fn_abs, const T& m_red,
                                                double dt, const TangentialParams& p) {
  TangentialStep<T> r;
  const T kt(p.kt);
  r.xi_trial = xi_old + vt * T(dt);
  const T damp = -T(p.eta_t) * m_red * vt;
  const T f_trial = -kt * r.xi_trial + damp;
  const T limit = T(p.mu) * fn_abs;  // the Coulomb limit μ|F_n|
  const T af = simd::abs(f_trial);
  r.sliding = af > limit;
  if constexpr (R == SlipRule::luding) {
    r.force = simd::select(r.sliding, simd::copysign(limit, f_trial), f_trial);
    r.xi = simd::select(r.sliding, -(r.force - damp) / kt, r.xi_trial);
    r.damp = damp;
  } else if constexpr (R == SlipRule::untruncated) {
    r.force = simd::select(r.sliding, simd::copysign(limit, f_trial), f_trial);
    r.xi = r.xi_trial;
    r.damp = simd::select(r.sliding, r.force + kt * r.xi_trial, damp);
  } else {
    const T one(1.0);
    const T s = simd::select(r.sliding, limit / simd::select(r.sliding, af, one), one);
    r.force = s * f_trial;
    r.xi = s * r.xi_trial;
    r.damp = s * damp;
  }
  r.slip = T(0.5) * kt * (xi_old + r.xi) * (r.xi_trial - r.xi);
  return r;
}

/// The same with the rule chosen at run time (one pair; tests and tools).
WETDEM_INLINE TangentialStep<double> tangential_step(double xi_old, double vt, double fn_abs, double m_red, double dt,
                                                     const TangentialParams& p) {
  switch (p.rule) {
    case SlipRule::luding:
      return tangential_step<SlipRule::luding>(xi_old, vt, fn_abs, m_red, dt, p);
    case SlipRule::untruncated:
      return tangential_step<SlipRule::untruncated>(xi_old, vt, fn_abs, m_red, dt, p);
    case SlipRule::scaled:
      break;
  }
  return tangential_step<SlipRule::scaled>(xi_old, vt, fn_abs, m_red, dt, p);
}

/// Spring part −kt ξ of the tangential force.
template <class T>
WETDEM_INLINE T tangential_spring(const T& xi, const TangentialParams& p) {
  return -T(p.kt) * xi;
}

/// Elastic energy stored in the tangential spring, kt ξ² / 2.
template <class T>
inline T tangential_energy(const T& xi, const TangentialParams& p) {
  return T(0.5) * T(p.kt) * xi * xi;
}

}  // namespace WETDEM_ARCH_NS
}  // namespace wetdem::laws

#pragma once
// Capillary bridge between two disks (docs/model.md §3): Willett et al. (2000) approximate
// force, its closed-form energy, the four rupture distances, and the bridge's life rule
// (formation on contact, rupture beyond S_max, hysteresis).
//
// All functions are pure and take the reduced diameter d = 2 di dj / (di + dj)
// (1/d = (1/di + 1/dj)/2, paper §II A). Units: d̄, m̄, τc.
//
//   F_c(S) = π d σ cosθ / (1 + 1.05 Ŝ + 2.5 Ŝ²),   Ŝ = S sqrt(d / (2V))          (paper eq. 1)
//
// written with the full surface separation S (Willett's eq. 12 in the half-separation
// is the same curve). While the disks overlap, S is taken as 0: F_c(0) = π d σ cosθ.
//
// The stored energy is the exact integral (paper eq. 3 with ε = 10 − δ² = 8.8975):
//
//   E_c(S) = ∫0^S F_c ds = 4π σ cosθ sqrt(dV / (2ε)) [atan(5 S sqrt(d/(2Vε)) + δ/√ε) − atan(δ/√ε)]
//
// Check: d/dS of the bracket is a / (1 + (aS + b)²) with a = 5 sqrt(d/(2Vε)), b = δ/√ε;
// 1 + (aS+b)² = (ε + 25Ŝ² + 10δŜ + δ²)/ε = 10 (1 + 1.05 Ŝ + 2.5 Ŝ²)/ε only when
// ε = 10 − δ². The paper prints ε = 8.8795, a transposition (tests check quadrature).
//
// The per-pair laws used by the loops (willett_force, bridge_step) are written once over
// the number type T (core/simd.hpp); the closed forms that set up a pair's constants
// (S_max, E_c) are evaluated once per pair at neighbour rebuilds, in double. The
// parameters are in laws/law_params.hpp, the rupture rules and the formation modes in
// laws/law_models.hpp.
#include <cmath>
#include <numbers>

#include "contact/laws/law_models.hpp"
#include "core/simd.hpp"

namespace wetdem::capillary {

inline constexpr double delta = 1.05;
inline constexpr double epsilon = 10.0 - delta * delta;  // 8.8975

inline namespace WETDEM_ARCH_NS {

/// Willett force magnitude f0 / (1 + 1.05 Ŝ + 2.5 Ŝ²) for the force at contact f0 and the
/// scaled separation Ŝ ≥ 0.
template <class T>
WETDEM_INLINE T willett_force(const T& f0, const T& shat) {
  return f0 / (T(1.0) + T(delta) * shat + T(2.5) * shat * shat);
}

/// What one step does to a pair's bridge (docs/model.md §3.3). A rupture (first step with
/// S = −x > S_max) dissipates E_c(S_max), counted once.
template <class T>
struct BridgeStep {
  simd::mask_t<T> alive;     ///< a bridge exists after this step
  simd::mask_t<T> formed;    ///< it formed this step
  simd::mask_t<T> apart;     ///< it formed this step between disks that do not touch (only `distance`)
  simd::mask_t<T> ruptured;  ///< it ruptured this step
  T force;                   ///< attractive force magnitude (0 without a bridge)
  T e_rupture;               ///< energy dissipated by a rupture this step
};

/// One step of the bridge rule at overlap x (S = −x) for a pair with the constants f0 (force
/// at contact), k (Ŝ/S), s_max and ec_smax = E_c(S_max); `allowed`: the pair may hold a
/// bridge; `bridged`: it held one before the step; `at_distance`: Formation::distance.
template <class T>
WETDEM_INLINE BridgeStep<T> bridge_step(const T& x, const simd::mask_t<T>& bridged, const simd::mask_t<T>& allowed,
                                        const T& f0, const T& k, const T& s_max, const T& ec_smax,
                                        bool at_distance = false) {
  const T zero(0.0);
  BridgeStep<T> b;
  if (at_distance) {
    b.formed = allowed && !bridged && -x <= s_max;
    b.apart = b.formed && x < zero;
  } else {
    b.formed = allowed && !bridged && x >= zero;
    b.apart = simd::mask_t<T>(false);
  }
  b.ruptured = bridged && -x > s_max;
  b.alive = (bridged && !b.ruptured) || b.formed;
  b.e_rupture = simd::select(b.ruptured, ec_smax, zero);
  const T shat = simd::select(x < zero, -x * k, zero);
  b.force = simd::select(b.alive, willett_force(f0, shat), zero);
  return b;
}

/// Stored energy E_c(S) of a bridge at S ≥ 0 from the pair's constants f0 = F_c(0) and
/// k = Ŝ/S: the integral of willett_force, (f0/k)(2/√ε)[atan((5Ŝ + δ)/√ε) − atan(δ/√ε)],
/// Ŝ = kS (the same closed form as energy() below, written over T).
template <class T>
WETDEM_INLINE T stored_energy(const T& S, const T& f0, const T& k) {
  const double se = std::sqrt(epsilon);
  return f0 / k * T(2.0 / se) * (simd::atan((T(5.0) * k * S + T(delta)) / T(se)) - T(std::atan(delta / se)));
}

/// Reduced diameter d = 2 di dj / (di + dj).
inline double reduced_diameter(double di, double dj) {
  return 2.0 * di * dj / (di + dj);
}

/// Force scale π d σ cosθ (the force at contact).
inline double force_at_contact(double d, const Params& p) {
  return std::numbers::pi * d * p.sigma * p.cos_theta;
}

/// Ŝ / S = sqrt(d / (2V)).
inline double separation_scale(double d, const Params& p) {
  return std::sqrt(d / (2.0 * p.volume));
}

/// Willett force magnitude (attractive) at surface separation S (S < 0 is treated as 0).
inline double force(double S, double d, const Params& p) {
  const double s = S > 0.0 ? S * separation_scale(d, p) : 0.0;
  return willett_force(force_at_contact(d, p), s);
}

/// Stored energy E_c(S) = ∫0^S F_c ds in closed form (S < 0 gives 0).
inline double energy(double S, double d, const Params& p) {
  if (S <= 0.0) return 0.0;
  const double se = std::sqrt(epsilon);
  const double pre = 4.0 * std::numbers::pi * p.sigma * p.cos_theta * std::sqrt(d * p.volume / (2.0 * epsilon));
  const double a = 5.0 * std::sqrt(d / (2.0 * p.volume * epsilon));
  return pre * (std::atan(a * S + delta / se) - std::atan(delta / se));
}

/// Stored energy of a bridge whose disks overlap (S < 0): F_c(0) S ≤ 0, the potential of
/// the constant force at contact (docs/model.md §5), so that the bridge force is
/// conservative through contact.
inline double energy_overlapping(double S, double f0) {
  return f0 * S;
}

/// Rupture distance S_max for the rule in p (docs/model.md §3.2; θ in radians):
///  willett         (d/2)(1 + θ/2)(V*^{1/3} + 0.1 V*^{2/3}), V* = V/(d/2)³   [Willett 2000, eq. 15]
///  paper_printed   (2 + θ)(V^{1/3}/d + 2 V^{2/3}/d²)                        [paper eq. 2 as printed]
///  paper_corrected (2 + θ)(V^{1/3}/d + 0.2 V^{2/3}/d²)
///  lian            (1 + θ/2) V^{1/3}                                          [Lian et al. 1993]
inline double s_max(double d, const Params& p) {
  const double th = p.theta;
  const double v = p.volume;
  switch (p.rupture) {
    case Rupture::willett: {
      const double r = 0.5 * d;
      const double vs = v / (r * r * r);
      const double c = std::cbrt(vs);
      return r * (1.0 + 0.5 * th) * (c + 0.1 * c * c);
    }
    case Rupture::paper_printed: {
      const double c = std::cbrt(v);
      return (2.0 + th) * (c / d + 2.0 * c * c / (d * d));
    }
    case Rupture::paper_corrected: {
      const double c = std::cbrt(v);
      return (2.0 + th) * (c / d + 0.2 * c * c / (d * d));
    }
    case Rupture::lian:
      return (1.0 + 0.5 * th) * std::cbrt(v);
  }
  return 0.0;
}

}  // namespace WETDEM_ARCH_NS
}  // namespace wetdem::capillary

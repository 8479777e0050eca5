#pragma once
// Capillary bridge between two disks: Willett et al. (2000) approximate force,
// its closed-form energy, and the four rupture distances of SPEC.md §3.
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
#include <cmath>
#include <numbers>
#include <string_view>

namespace wetdem::capillary {

inline constexpr double delta = 1.05;
inline constexpr double epsilon = 10.0 - delta * delta;  // 8.8975

/// Rupture-distance rule (config `capillary.rupture`).
enum class Rupture { willett, paper_printed, paper_corrected, lian };

struct Params {
  double sigma = 0.0;      ///< surface tension, simulation units
  double cos_theta = 1.0;  ///< cos of the contact angle
  double volume = 7.4e-3;  ///< bridge liquid volume, d̄³
  double theta = 0.0;      ///< contact angle in radians (enters S_max)
  Rupture rupture = Rupture::willett;
};

/// Reduced diameter d = 2 di dj / (di + dj).
inline double reduced_diameter(double di, double dj) { return 2.0 * di * dj / (di + dj); }

/// Force scale π d σ cosθ (the force at contact).
inline double force_at_contact(double d, const Params& p) {
  return std::numbers::pi * d * p.sigma * p.cos_theta;
}

/// Ŝ / S = sqrt(d / (2V)).
inline double separation_scale(double d, const Params& p) { return std::sqrt(d / (2.0 * p.volume)); }

/// Willett force magnitude (attractive) at surface separation S (S < 0 is treated as 0).
inline double force(double S, double d, const Params& p) {
  const double s = S > 0.0 ? S * separation_scale(d, p) : 0.0;
  return force_at_contact(d, p) / (1.0 + 1.05 * s + 2.5 * s * s);
}

/// Stored energy E_c(S) = ∫0^S F_c ds in closed form (S < 0 gives 0).
inline double energy(double S, double d, const Params& p) {
  if (S <= 0.0) return 0.0;
  const double se = std::sqrt(epsilon);
  const double pre = 4.0 * std::numbers::pi * p.sigma * p.cos_theta * std::sqrt(d * p.volume / (2.0 * epsilon));
  const double a = 5.0 * std::sqrt(d / (2.0 * p.volume * epsilon));
  return pre * (std::atan(a * S + delta / se) - std::atan(delta / se));
}

/// Rupture distance S_max for the rule in p (SPEC.md §3; θ in radians):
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

inline bool parse_rupture(std::string_view s, Rupture& out) {
  if (s == "willett") { out = Rupture::willett; return true; }
  if (s == "paper_printed") { out = Rupture::paper_printed; return true; }
  if (s == "paper_corrected") { out = Rupture::paper_corrected; return true; }
  if (s == "lian") { out = Rupture::lian; return true; }
  return false;
}

}  // namespace wetdem::capillary

#pragma once
// Units of the paper (docs/model.md §1). Length: mean diameter d̄. Mass: m̄, the mass of a
// particle of diameter d̄. Time: the binary collision time τc = π sqrt(d̄ / (2 g kn)),
// with kn given in units of m̄ g / d̄ (paper: kn = 4000).
//
// Because τc is defined from kn itself, the spring constant in simulation units is
// always kn_sim = kn g τc² / d̄ = π²/2: the undamped collision of two average particles
// (reduced mass 1/2, angular frequency sqrt(kn_sim / 0.5) = π) lasts exactly 1.
// What kn changes is the size of everything else measured against the spring:
// gravity g_sim = π² / (2 kn) and the surface tension σ_sim = σ̄ τc² / m̄.
#include <cmath>
#include <numbers>

namespace wetdem::units {

using std::numbers::pi;  // π is spelled std::numbers::pi everywhere; this only shortens the formulas below

/// Normal spring constant in simulation units (independent of the paper's kn).
inline constexpr double kn_sim() {
  return pi * pi / 2.0;
}

/// Gravity in simulation units, g τc² / d̄ = π² / (2 kn).
inline double g_sim(double kn_paper) {
  return pi * pi / (2.0 * kn_paper);
}

/// τc in seconds for a physical mean diameter (m), gravity (m/s²) and the paper's kn.
inline double tau_c_seconds(double diameter_m, double g, double kn_paper) {
  return pi * std::sqrt(diameter_m / (2.0 * g * kn_paper));
}

/// m̄ in kg: a sphere of diameter d̄ and density ρ (the paper's glass bead).
inline double mass_kg(double diameter_m, double density) {
  return density * pi * diameter_m * diameter_m * diameter_m / 6.0;
}

/// Surface tension in simulation units, σ̄ τc² / m̄ (σ̄ in N/m). docs/model.md §1:
/// d̄ = 0.5 mm gives 2.767e-2, d̄ = 1 mm gives 6.917e-3.
inline double sigma_sim(double sigma_n_per_m, double diameter_m, double density, double g, double kn_paper) {
  const double tc = tau_c_seconds(diameter_m, g, kn_paper);
  return sigma_n_per_m * tc * tc / mass_kg(diameter_m, density);
}

/// Normal damping rate ηn from the restitution e of a pair of average particles
/// (docs/model.md §2): ηn = −2 ln(e) ω0 / sqrt(π² + ln² e), ω0 = sqrt(kn_sim / 0.5) = π.
/// The damping force is −ηn m̄ij v_n, so e is the same for every pair of equal
/// kn / m̄ij; for e = 0.5, ηn ≈ 1.3537.
inline double eta_n_from_restitution(double e) {
  if (e >= 1.0) return 0.0;
  const double le = std::log(e);
  const double omega0 = std::sqrt(kn_sim() / 0.5);
  return -2.0 * le * omega0 / std::sqrt(pi * pi + le * le);
}

/// Contact duration of the damped collision of two average particles:
/// π / sqrt(ω0² − (ηn/2)²). 1.0241 for e = 0.5.
inline double collision_time(double e) {
  const double eta = eta_n_from_restitution(e);
  const double omega0 = std::sqrt(kn_sim() / 0.5);
  return pi / std::sqrt(omega0 * omega0 - 0.25 * eta * eta);
}

}  // namespace wetdem::units

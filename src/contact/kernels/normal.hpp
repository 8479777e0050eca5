#pragma once
// Normal contact law (paper appendix, SPEC.md §2): linear spring-dashpot
//
//   F_n = kn x − ηn m̄ij v_n,   x = (di + dj)/2 − r_ij > 0,   v_n = (v_i − v_j)·n,
//
// n pointing from j to i; positive F_n is repulsive (pushes i along +n). The force is
// not clipped when the dashpot makes it attractive near the end of a collision: that
// is the model whose restitution is e for an average pair (SPEC.md §2) and whose
// contact lasts π / sqrt(ω0² − (ηn/2)²).
namespace wetdem::kernels {

struct NormalParams {
  double kn = 0.0;     ///< spring constant (simulation units, π²/2)
  double eta_n = 0.0;  ///< damping rate; multiplied by the reduced mass of the pair
};

struct NormalForce {
  double spring = 0.0;  ///< kn x (repulsive, ≥ 0)
  double damp = 0.0;    ///< −ηn m̄ v_n
  double total() const { return spring + damp; }
};

/// Normal force for overlap x > 0, normal relative velocity vn, reduced mass m_red.
inline NormalForce normal_force(double x, double vn, double m_red, const NormalParams& p) {
  return {p.kn * x, -p.eta_n * m_red * vn};
}

/// Elastic energy stored in the normal spring, kn x² / 2.
inline double normal_energy(double x, const NormalParams& p) { return 0.5 * p.kn * x * x; }

}  // namespace wetdem::kernels

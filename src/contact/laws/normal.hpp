#pragma once
// Normal contact law (docs/model.md §2.1): linear spring-dashpot
//
//   F_n = kn x − ηn m̄ij v_n,   x = (di + dj)/2 − r_ij > 0,   v_n = (v_i − v_j)·n,
//
// n pointing from j to i; positive F_n is repulsive (pushes i along +n). The force is
// not clipped when the dashpot makes it attractive near the end of a collision: that
// is the model whose restitution is e for an average pair and whose contact lasts
// π / sqrt(ω0² − (ηn/2)²).
//
// Written once over the number type T (double or a SIMD pack, core/simd.hpp); every loop
// of the code (the pair loops, the stored energies, the snapshot forces) calls these.
#include "core/simd.hpp"

namespace wetdem::laws {

struct NormalParams {
  double kn = 0.0;     ///< spring constant (simulation units, π²/2)
  double eta_n = 0.0;  ///< damping rate; multiplied by the reduced mass of the pair
};

template <class T>
struct NormalForce {
  T spring;  ///< kn x (repulsive for x > 0)
  T damp;    ///< −ηn m̄ v_n
  T total() const { return spring + damp; }
};

inline namespace WETDEM_ARCH_NS {

/// Spring part kn x of the normal force at overlap x.
template <class T>
WETDEM_INLINE T normal_spring(const T& x, const NormalParams& p) {
  return T(p.kn) * x;
}

/// Dashpot part −ηn m̄ v_n of the normal force.
template <class T>
WETDEM_INLINE T normal_dashpot(const T& vn, const T& m_red, const NormalParams& p) {
  return -T(p.eta_n) * m_red * vn;
}

/// Normal force for overlap x > 0, normal relative velocity vn, reduced mass m_red.
template <class T>
WETDEM_INLINE NormalForce<T> normal_force(const T& x, const T& vn, const T& m_red, const NormalParams& p) {
  return {normal_spring(x, p), normal_dashpot(vn, m_red, p)};
}

/// Elastic energy stored in the normal spring, kn x² / 2.
template <class T>
inline T normal_energy(const T& x, const NormalParams& p) {
  return T(0.5) * T(p.kn) * x * x;
}

}  // namespace WETDEM_ARCH_NS
}  // namespace wetdem::laws

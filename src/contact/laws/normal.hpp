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
// The model (NormalParams::model, config material.normal_law) is chosen inside these
// functions: at compile time by the pair loops (normal_force<M>), at run time by everyone
// else (the overloads without M). A new model is a value of NormalModel
// (laws/law_models.hpp) and its case in each function here.
#include <type_traits>

#include "contact/laws/law_models.hpp"
#include "core/simd.hpp"

namespace wetdem::laws {

template <class T>
struct NormalForce {
  T spring;  ///< the elastic part (repulsive for x > 0): kn x
  T damp;    ///< the dashpot: −ηn m̄ v_n
  T total() const { return spring + damp; }
};

inline namespace WETDEM_ARCH_NS {

/// f(std::integral_constant<NormalModel, M>{}) for the model m: the run-time choice.
template <class F>
WETDEM_INLINE decltype(auto) with_normal_model(NormalModel m, F&& f) {
  switch (m) {
    case NormalModel::linear:
      break;
  }
  return f(std::integral_constant<NormalModel, NormalModel::linear>{});
}

/// Spring part kn x of the normal force at overlap x.
template <NormalModel M, class T>
WETDEM_INLINE T normal_spring(const T& x, const NormalParams& p) {
  return T(p.kn) * x;
}

/// Dashpot part −ηn m̄ v_n of the normal force at overlap x.
template <NormalModel M, class T>
WETDEM_INLINE T normal_dashpot(const T& /*x*/, const T& vn, const T& m_red, const NormalParams& p) {
  return -T(p.eta_n) * m_red * vn;
}

/// Normal force for overlap x > 0, normal relative velocity vn, reduced mass m_red.
template <NormalModel M, class T>
WETDEM_INLINE NormalForce<T> normal_force(const T& x, const T& vn, const T& m_red, const NormalParams& p) {
  return {normal_spring<M>(x, p), normal_dashpot<M>(x, vn, m_red, p)};
}

/// Elastic energy stored in the normal spring, kn x² / 2.
template <NormalModel M, class T>
inline T normal_energy(const T& x, const NormalParams& p) {
  return T(0.5) * T(p.kn) * x * x;
}

/// The same with the model of p chosen at run time.
template <class T>
WETDEM_INLINE T normal_spring(const T& x, const NormalParams& p) {
  return with_normal_model(p.model, [&](auto m) { return normal_spring<decltype(m)::value>(x, p); });
}
template <class T>
WETDEM_INLINE NormalForce<T> normal_force(const T& x, const T& vn, const T& m_red, const NormalParams& p) {
  return with_normal_model(p.model, [&](auto m) { return normal_force<decltype(m)::value>(x, vn, m_red, p); });
}
template <class T>
inline T normal_energy(const T& x, const NormalParams& p) {
  return with_normal_model(p.model, [&](auto m) { return normal_energy<decltype(m)::value>(x, p); });
}

}  // namespace WETDEM_ARCH_NS
}  // namespace wetdem::laws

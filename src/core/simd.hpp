#pragma once
// The SIMD vocabulary of the force laws (Box2D v3's b2FloatW idea, on xsimd).
//
// A law is written once as a template over its number type T:
//   T = double                        one pair (the reference loop and the remainder loop);
//   T = xsimd::batch<double, Arch>    a pack of pairs (AVX-512: 8, AVX2: 4, NEON: 2).
// Its mask type is simd::mask_t<T>: bool, or xsimd::batch_bool<double, Arch>. The laws use
// only +, −, ×, ÷, unary −, comparisons, the mask operators && || !, and the functions below,
// all of which are correctly rounded IEEE operations in every instantiation. Built with
// -ffp-contract=off (no fused multiply-add) and without -ffast-math, every lane of a pack
// is therefore bit-identical to the double instantiation for the same inputs.
//
// Translation units compiled for one instruction set (src/contact/arch/) define
// WETDEM_ARCH_NS before including the laws, so that their instantiations live in an inline
// namespace of their own and can never be merged by the linker with those of another
// instruction set (an AVX-512 copy must not serve a machine without AVX-512).
#include <cmath>

#if WETDEM_HAVE_XSIMD
#include <xsimd/xsimd.hpp>
#endif

// Forced inlining for the pair loop's helpers: a pack-sized evaluator called out of line
// passes its inputs and results (≈ 40 vectors) through memory.
#if defined(__GNUC__) || defined(__clang__)
#define WETDEM_INLINE inline __attribute__((always_inline))
#else
#define WETDEM_INLINE inline
#endif

#ifndef WETDEM_ARCH_NS
#define WETDEM_ARCH_NS arch_base
#endif

namespace wetdem::simd {

template <class T>
struct traits;

template <>
struct traits<double> {
  using mask = bool;
  static constexpr int width = 1;
};

template <class T>
using mask_t = typename traits<T>::mask;

inline double select(bool c, double a, double b) {
  return c ? a : b;
}
inline double abs(double x) {
  return std::fabs(x);
}
inline double sqrt(double x) {
  return std::sqrt(x);
}
inline double copysign(double magnitude, double sign) {
  return std::copysign(magnitude, sign);
}
/// Round to the nearest integer, ties to even (the default rounding mode).
inline double round_nearest(double x) {
  return std::nearbyint(x);
}

#if WETDEM_HAVE_XSIMD
template <class A>
struct traits<xsimd::batch<double, A>> {
  using mask = xsimd::batch_bool<double, A>;
  static constexpr int width = static_cast<int>(xsimd::batch<double, A>::size);
};

template <class A>
inline xsimd::batch<double, A> select(const xsimd::batch_bool<double, A>& c, const xsimd::batch<double, A>& a,
                                      const xsimd::batch<double, A>& b) {
  return xsimd::select(c, a, b);
}
template <class A>
inline xsimd::batch<double, A> abs(const xsimd::batch<double, A>& x) {
  return xsimd::abs(x);
}
template <class A>
inline xsimd::batch<double, A> sqrt(const xsimd::batch<double, A>& x) {
  return xsimd::sqrt(x);
}
template <class A>
inline xsimd::batch<double, A> copysign(const xsimd::batch<double, A>& magnitude, const xsimd::batch<double, A>& sign) {
  return xsimd::copysign(magnitude, sign);
}
template <class A>
inline xsimd::batch<double, A> round_nearest(const xsimd::batch<double, A>& x) {
  return xsimd::nearbyint(x);
}
#endif

/// Arc tangent, written once over T from the vocabulary above (so a pack gives the bits of
/// the double instantiation, which a library's vector atan does not promise). The rational
/// approximation and the argument reduction (|x| > tan(3π/8): π/2 − atan(1/|x|);
/// |x| > 0.66: π/4 + atan((|x|−1)/(|x|+1))) are those of Cephes' atan (S. L. Moshier,
/// Methods and Programs for Mathematical Functions, 1989); accurate to a few ulp
/// (tests/unit/simd_test.cpp checks it against std::atan).
template <class T>
inline T atan(const T& x0) {
  const T x = abs(x0);
  const auto big = x > T(2.41421356237309504880);
  const auto mid = !big && x > T(0.66);
  const T one(1.0);
  const T xr = select(big, -one / select(big, x, one), select(mid, (x - one) / (x + one), x));
  const T y0 = select(big, T(1.57079632679489661923), select(mid, T(0.78539816339744830962), T(0.0)));
  const T more = select(big, T(6.123233995736765886130e-17), select(mid, T(0.5 * 6.123233995736765886130e-17), T(0.0)));
  const T z = xr * xr;
  const T p =
      (((T(-8.750608600031904122785e-1) * z + T(-1.615753718733365076637e1)) * z + T(-7.500855792314704667340e1)) * z +
       T(-1.228866684490136173410e2)) *
          z +
      T(-6.485021904942025371773e1);
  const T q =
      ((((z + T(2.485846490142306297962e1)) * z + T(1.650270098316988542046e2)) * z + T(4.328810604912902668951e2)) *
           z +
       T(4.853903996359136964868e2)) *
          z +
      T(1.945506571482613964425e2);
  const T r = xr * (z * p / q) + xr;
  return copysign(y0 + (r + more), x0);
}

}  // namespace wetdem::simd

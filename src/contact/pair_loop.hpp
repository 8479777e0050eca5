#pragma once
// The pair loop, written once: fetch a pack of pairs, call the evaluator
// (contact/pair_eval.hpp), store the results and sum the losses; every Chunk::size pairs,
// scatter their forces into the particles (while the results are still in L1). A "lanes"
// policy says how W pairs are fetched and stored:
//   SoaLanes    one pair from the particle arrays (the reference loop);
//   HotLanes    one pair from the packed records (the remainder of a SIMD loop);
//   PackLanes   W = xsimd::batch<double, A>::size pairs from the packed records.
// The SIMD loop handles the whole packs of a block and the remainder loop the rest, both
// with the same evaluator, so every pair gets the same bits whichever loop it falls in.
//
// The loss sums are kept per lane and added in lane order at the end, then the
// remainder's: a fixed order for a given pack width (1 and N threads agree; two widths
// agree to rounding).
//
// Included by the translation units of src/contact/arch/ (one per instruction set, each
// with its own WETDEM_ARCH_NS) and by force_pass.cpp (the reference).
#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <utility>

#include "contact/kernel_table.hpp"
#include "contact/pair_eval.hpp"
#include "core/simd.hpp"
#include "neighbor/domain.hpp"

namespace wetdem::contact {
inline namespace WETDEM_ARCH_NS {

namespace lanes_detail {
inline void read_flags(std::uint8_t f, bool& bridged, bool& allowed, bool& wall) {
  bridged = (f & pairflag::bridge) != 0;
  allowed = (f & pairflag::bridge_allowed) != 0;
  wall = (f & pairflag::wall) != 0;
}
template <bool Capillary>
inline std::uint8_t new_flags(std::uint8_t f, bool contact, bool bridge) {
  int n = (f & ~pairflag::contact) | (contact ? pairflag::contact : 0);
  if constexpr (Capillary) n = (n & ~pairflag::bridge) | (bridge ? pairflag::bridge : 0);
  return static_cast<std::uint8_t>(n);
}
}  // namespace lanes_detail

/// One pair from the particle arrays.
struct SoaLanes {
  using T = double;
  static constexpr int W = 1;
  static constexpr PackFn pack = nullptr;  ///< the loop reads the particle arrays: no records to pack
  WETDEM_INLINE static void particles(const KernelArgs& a, std::int32_t q, PairIn<double>& in) {
    const std::int32_t i = a.pi[q], j = a.pj[q];
    in.dx = a.x[i] - a.x[j];
    in.dy = a.y[i] - a.y[j];
    in.dvx = a.vx[i] - a.vx[j];
    in.dvy = a.vy[i] - a.vy[j];
    in.wi = a.omega[i];
    in.wj = a.omega[j];
    in.ri = 0.5 * a.d[i];
    in.rj = 0.5 * a.d[j];
  }
  static double load(const double* p, std::int32_t q) { return p[q]; }
  static void store(double* p, std::int32_t q, double v) { p[q] = v; }
  static void flags(const std::uint8_t* f, std::int32_t q, bool& bridged, bool& allowed, bool& wall) {
    lanes_detail::read_flags(f[q], bridged, allowed, wall);
  }
  template <bool Capillary>
  static void store_flags(std::uint8_t* f, std::int32_t q, bool contact, bool bridge) {
    f[q] = lanes_detail::new_flags<Capillary>(f[q], contact, bridge);
  }
  static double sum(double v) { return v; }
};

/// One pair from the packed records (hot.r = d/2 is the same number as 0.5 d).
struct HotLanes : SoaLanes {
  WETDEM_INLINE static void particles(const KernelArgs& a, std::int32_t q, PairIn<double>& in) {
    const HotParticle& pi = a.hot[a.pi[q]];
    const HotParticle& pj = a.hot[a.pj[q]];
    in.dx = pi.x - pj.x;
    in.dy = pi.y - pj.y;
    in.dvx = pi.vx - pj.vx;
    in.dvy = pi.vy - pj.vy;
    in.wi = pi.omega;
    in.wj = pj.omega;
    in.ri = pi.r;
    in.rj = pj.r;
  }
};

#if WETDEM_HAVE_XSIMD
/// Fields x, y, vx, vy, w, r of the W particles idx[0..W) as packs. Generic version:
/// through memory; the instruction sets with a faster transpose overload it below.
template <class A, class B = xsimd::batch<double, A>>
WETDEM_INLINE void gather_hot(const HotParticle* h, const std::int32_t* idx, B (&f)[6], A) {
  constexpr std::size_t W = B::size;
  alignas(64) double t[6][W];
  for (std::size_t l = 0; l < W; ++l) {
    const HotParticle& p = h[idx[l]];
    t[0][l] = p.x;
    t[1][l] = p.y;
    t[2][l] = p.vx;
    t[3][l] = p.vy;
    t[4][l] = p.omega;
    t[5][l] = p.r;
  }
  for (int k = 0; k < 6; ++k) f[k] = B::load_aligned(t[k]);
}

#if defined(__AVX512F__) && XSIMD_WITH_AVX512BW
// The 8×8 transpose in registers: out[k][l] = r[l][k] (8 unpacks + 16 128-bit shuffles;
// the outputs a caller does not use are never computed once inlined).
WETDEM_INLINE void transpose8x8(const __m512d (&r)[8], __m512d (&out)[8]) {
  const __m512d t0 = _mm512_unpacklo_pd(r[0], r[1]), t1 = _mm512_unpackhi_pd(r[0], r[1]);
  const __m512d t2 = _mm512_unpacklo_pd(r[2], r[3]), t3 = _mm512_unpackhi_pd(r[2], r[3]);
  const __m512d t4 = _mm512_unpacklo_pd(r[4], r[5]), t5 = _mm512_unpackhi_pd(r[4], r[5]);
  const __m512d t6 = _mm512_unpacklo_pd(r[6], r[7]), t7 = _mm512_unpackhi_pd(r[6], r[7]);
  // 128-bit chunk k of t0 is (r0[2k], r1[2k]); gather chunks 0 and 2 (fields 0 and 4) ...
  const __m512d u0 = _mm512_shuffle_f64x2(t0, t2, 0x88), u4 = _mm512_shuffle_f64x2(t4, t6, 0x88);
  const __m512d u1 = _mm512_shuffle_f64x2(t1, t3, 0x88), u5 = _mm512_shuffle_f64x2(t5, t7, 0x88);
  // ... and chunks 1 and 3 (fields 2 and 6)
  const __m512d u2 = _mm512_shuffle_f64x2(t0, t2, 0xDD), u6 = _mm512_shuffle_f64x2(t4, t6, 0xDD);
  const __m512d u3 = _mm512_shuffle_f64x2(t1, t3, 0xDD), u7 = _mm512_shuffle_f64x2(t5, t7, 0xDD);
  out[0] = _mm512_shuffle_f64x2(u0, u4, 0x88);
  out[4] = _mm512_shuffle_f64x2(u0, u4, 0xDD);
  out[1] = _mm512_shuffle_f64x2(u1, u5, 0x88);
  out[5] = _mm512_shuffle_f64x2(u1, u5, 0xDD);
  out[2] = _mm512_shuffle_f64x2(u2, u6, 0x88);
  out[6] = _mm512_shuffle_f64x2(u2, u6, 0xDD);
  out[3] = _mm512_shuffle_f64x2(u3, u7, 0x88);
  out[7] = _mm512_shuffle_f64x2(u3, u7, 0xDD);
}

// Eight records of 8 doubles, transposed in registers (fields x y vx vy w r of each).
WETDEM_INLINE void gather_hot(const HotParticle* h, const std::int32_t* idx,
                              xsimd::batch<double, xsimd::avx512bw> (&f)[6], xsimd::avx512bw) {
  __m512d r[8], t[8];
  for (int l = 0; l < 8; ++l) r[l] = _mm512_load_pd(&h[idx[l]].x);
  transpose8x8(r, t);
  for (int k = 0; k < 6; ++k) f[k] = t[k];
}
#endif

#if defined(__AVX2__) && XSIMD_WITH_AVX2
// The 4×4 transpose in registers: out[k][l] = r[l][k].
WETDEM_INLINE void transpose4x4(__m256d r0, __m256d r1, __m256d r2, __m256d r3, __m256d (&out)[4]) {
  const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);  // (x0 x1 vx0 vx1), (y0 y1 vy0 vy1)
  const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
  out[0] = _mm256_permute2f128_pd(t0, t2, 0x20);
  out[1] = _mm256_permute2f128_pd(t1, t3, 0x20);
  out[2] = _mm256_permute2f128_pd(t0, t2, 0x31);
  out[3] = _mm256_permute2f128_pd(t1, t3, 0x31);
}

// Four records: two 4×4 transposes of their halves (x y vx vy | w r pad pad).
WETDEM_INLINE void gather_hot(const HotParticle* h, const std::int32_t* idx, xsimd::batch<double, xsimd::avx2> (&f)[6],
                              xsimd::avx2) {
  const double* p[4] = {&h[idx[0]].x, &h[idx[1]].x, &h[idx[2]].x, &h[idx[3]].x};
  __m256d lo[4], hi[4];
  transpose4x4(_mm256_load_pd(p[0]), _mm256_load_pd(p[1]), _mm256_load_pd(p[2]), _mm256_load_pd(p[3]), lo);
  transpose4x4(_mm256_load_pd(p[0] + 4), _mm256_load_pd(p[1] + 4), _mm256_load_pd(p[2] + 4), _mm256_load_pd(p[3] + 4),
               hi);
  for (int k = 0; k < 4; ++k) f[k] = lo[k];
  f[4] = hi[0];
  f[5] = hi[1];
}
#endif

/// The packed records [lo, hi), one field at a time (the generic version, and the rest of
/// the vector versions below); the padding is left as it is (never read).
inline void pack_hot_scalar(HotParticle* __restrict h, const double* __restrict x, const double* __restrict y,
                            const double* __restrict vx, const double* __restrict vy, const double* __restrict w,
                            const double* __restrict d, std::size_t lo, std::size_t hi) {
  for (std::size_t k = lo; k < hi; ++k) {
    HotParticle& r = h[k];
    r.x = x[k];
    r.y = y[k];
    r.vx = vx[k];
    r.vy = vy[k];
    r.omega = w[k];
    r.r = 0.5 * d[k];
  }
}

template <class A>
inline void pack_hot(HotParticle* h, const double* x, const double* y, const double* vx, const double* vy,
                     const double* w, const double* d, std::size_t lo, std::size_t hi) {
  pack_hot_scalar(h, x, y, vx, vy, w, d, lo, hi);
}

#if defined(__AVX512F__) && XSIMD_WITH_AVX512BW
// Eight particles: their six fields transposed in registers into eight whole records,
// each written with one 64-byte store (six scalar stores per record filled the store
// buffer: the records do not fit in L1).
template <>
inline void pack_hot<xsimd::avx512bw>(HotParticle* h, const double* x, const double* y, const double* vx,
                                      const double* vy, const double* w, const double* d, std::size_t lo,
                                      std::size_t hi) {
  std::size_t k = lo;
  const __m512d half = _mm512_set1_pd(0.5), zero = _mm512_setzero_pd();
  for (; k + 8 <= hi; k += 8) {
    const __m512d fields[8] = {_mm512_loadu_pd(x + k),
                               _mm512_loadu_pd(y + k),
                               _mm512_loadu_pd(vx + k),
                               _mm512_loadu_pd(vy + k),
                               _mm512_loadu_pd(w + k),
                               _mm512_mul_pd(half, _mm512_loadu_pd(d + k)),
                               zero,
                               zero};
    __m512d rec[8];
    transpose8x8(fields, rec);
    for (int l = 0; l < 8; ++l) _mm512_store_pd(&h[k + l].x, rec[l]);
  }
  pack_hot_scalar(h, x, y, vx, vy, w, d, k, hi);
}
#endif

#if defined(__AVX2__) && XSIMD_WITH_AVX2
// Four particles: two 4×4 transposes into the two 32-byte halves of their records.
template <>
inline void pack_hot<xsimd::avx2>(HotParticle* h, const double* x, const double* y, const double* vx, const double* vy,
                                  const double* w, const double* d, std::size_t lo, std::size_t hi) {
  std::size_t k = lo;
  const __m256d half = _mm256_set1_pd(0.5), zero = _mm256_setzero_pd();
  for (; k + 4 <= hi; k += 4) {
    __m256d a[4], b[4];
    transpose4x4(_mm256_loadu_pd(x + k), _mm256_loadu_pd(y + k), _mm256_loadu_pd(vx + k), _mm256_loadu_pd(vy + k), a);
    transpose4x4(_mm256_loadu_pd(w + k), _mm256_mul_pd(half, _mm256_loadu_pd(d + k)), zero, zero, b);
    for (int l = 0; l < 4; ++l) {
      _mm256_store_pd(&h[k + l].x, a[l]);
      _mm256_store_pd(&h[k + l].omega, b[l]);
    }
  }
  pack_hot_scalar(h, x, y, vx, vy, w, d, k, hi);
}
#endif

/// Flag bits of W pairs as masks, and masks back into the flag bytes. Generic version
/// through bool arrays; AVX-512 and AVX2 overload it with byte tests in registers.
template <class A, class M = xsimd::batch_bool<double, A>>
inline void unpack_flags(const std::uint8_t* f, M& bridged, M& allowed, M& wall, A) {
  constexpr std::size_t W = M::size;
  alignas(64) bool b[W], al[W], wl[W];
  for (std::size_t l = 0; l < W; ++l) lanes_detail::read_flags(f[l], b[l], al[l], wl[l]);
  bridged = M::load_aligned(b);
  allowed = M::load_aligned(al);
  wall = M::load_aligned(wl);
}
template <bool Capillary, class A, class M = xsimd::batch_bool<double, A>>
inline void pack_flags(std::uint8_t* f, const M& contact, const M& bridge, A) {
  constexpr std::size_t W = M::size;
  alignas(64) bool c[W], b[W];
  contact.store_aligned(c);
  bridge.store_aligned(b);
  for (std::size_t l = 0; l < W; ++l) f[l] = lanes_detail::new_flags<Capillary>(f[l], c[l], b[l]);
}

#if defined(__AVX512F__) && XSIMD_WITH_AVX512BW
inline void unpack_flags(const std::uint8_t* f, xsimd::batch_bool<double, xsimd::avx512bw>& bridged,
                         xsimd::batch_bool<double, xsimd::avx512bw>& allowed,
                         xsimd::batch_bool<double, xsimd::avx512bw>& wall, xsimd::avx512bw) {
  const __m128i v = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(f));
  bridged = static_cast<__mmask8>(_mm_test_epi8_mask(v, _mm_set1_epi8(static_cast<char>(pairflag::bridge))));
  allowed = static_cast<__mmask8>(_mm_test_epi8_mask(v, _mm_set1_epi8(static_cast<char>(pairflag::bridge_allowed))));
  wall = static_cast<__mmask8>(_mm_test_epi8_mask(v, _mm_set1_epi8(static_cast<char>(pairflag::wall))));
}
template <bool Capillary>
inline void pack_flags(std::uint8_t* f, const xsimd::batch_bool<double, xsimd::avx512bw>& contact,
                       const xsimd::batch_bool<double, xsimd::avx512bw>& bridge, xsimd::avx512bw) {
  __m128i v = _mm_loadl_epi64(reinterpret_cast<const __m128i*>(f));
  const __m128i bc = _mm_set1_epi8(static_cast<char>(pairflag::contact));
  v = _mm_mask_blend_epi8(static_cast<__mmask16>(static_cast<__mmask8>(contact)), _mm_andnot_si128(bc, v),
                          _mm_or_si128(v, bc));
  if constexpr (Capillary) {
    const __m128i bb = _mm_set1_epi8(static_cast<char>(pairflag::bridge));
    v = _mm_mask_blend_epi8(static_cast<__mmask16>(static_cast<__mmask8>(bridge)), _mm_andnot_si128(bb, v),
                            _mm_or_si128(v, bb));
  }
  _mm_storel_epi64(reinterpret_cast<__m128i*>(f), v);
}
#endif

#if defined(__AVX2__) && XSIMD_WITH_AVX2
inline __m256d flag_lanes_avx2(__m256i bytes64, std::uint8_t bit) {
  const __m256i m = _mm256_set1_epi64x(bit);
  return _mm256_castsi256_pd(_mm256_cmpeq_epi64(_mm256_and_si256(bytes64, m), m));
}
inline void unpack_flags(const std::uint8_t* f, xsimd::batch_bool<double, xsimd::avx2>& bridged,
                         xsimd::batch_bool<double, xsimd::avx2>& allowed, xsimd::batch_bool<double, xsimd::avx2>& wall,
                         xsimd::avx2) {
  std::int32_t four;
  __builtin_memcpy(&four, f, 4);
  const __m256i v = _mm256_cvtepu8_epi64(_mm_cvtsi32_si128(four));
  bridged = flag_lanes_avx2(v, pairflag::bridge);
  allowed = flag_lanes_avx2(v, pairflag::bridge_allowed);
  wall = flag_lanes_avx2(v, pairflag::wall);
}
template <bool Capillary>
inline void pack_flags(std::uint8_t* f, const xsimd::batch_bool<double, xsimd::avx2>& contact,
                       const xsimd::batch_bool<double, xsimd::avx2>& bridge, xsimd::avx2) {
  const int c = _mm256_movemask_pd(contact), b = _mm256_movemask_pd(bridge);
  for (int l = 0; l < 4; ++l) f[l] = lanes_detail::new_flags<Capillary>(f[l], (c >> l) & 1, (b >> l) & 1);
}
#endif

/// W pairs from the packed records.
template <class A>
struct PackLanes {
  using T = xsimd::batch<double, A>;
  using M = xsimd::batch_bool<double, A>;
  static constexpr int W = static_cast<int>(T::size);
  static constexpr PackFn pack = &pack_hot<A>;  ///< the records this loop reads
  WETDEM_INLINE static void particles(const KernelArgs& a, std::int32_t q, PairIn<T>& in) {
    T fi[6], fj[6];
    gather_hot(a.hot, a.pi + q, fi, A{});
    gather_hot(a.hot, a.pj + q, fj, A{});
    in.dx = fi[0] - fj[0];
    in.dy = fi[1] - fj[1];
    in.dvx = fi[2] - fj[2];
    in.dvy = fi[3] - fj[3];
    in.wi = fi[4];
    in.wj = fj[4];
    in.ri = fi[5];
    in.rj = fj[5];
  }
  static T load(const double* p, std::int32_t q) { return T::load_unaligned(p + q); }
  static void store(double* p, std::int32_t q, const T& v) { v.store_unaligned(p + q); }
  static void flags(const std::uint8_t* f, std::int32_t q, M& bridged, M& allowed, M& wall) {
    unpack_flags(f + q, bridged, allowed, wall, A{});
  }
  template <bool Capillary>
  static void store_flags(std::uint8_t* f, std::int32_t q, const M& contact, const M& bridge) {
    pack_flags<Capillary>(f + q, contact, bridge, A{});
  }
  static double sum(const T& v) {
    alignas(64) double t[W];
    v.store_aligned(t);
    double s = 0.0;
    for (int l = 0; l < W; ++l) s += t[l];
    return s;
  }
};
#endif

/// The forces and torques of up to `size` consecutive pairs [base, base + size), between
/// the loop and the scatter.
struct Chunk {
  static constexpr std::int32_t size = 512;  // 16 KB: stays in L1 with the records it came from
  alignas(64) double fx[size], fy[size], tq_i[size], tq_j[size];
  std::int32_t base = 0;
};

/// The scatter of a block's pairs into the particles, in pair order. Pairs are sorted by i,
/// so the contributions to i of one row are summed in registers and added to fx[i] once,
/// when the row ends: f_i = (what i received before as a j of earlier rows) + (own row sum);
/// no later pair of the block writes to a row once it has begun (j > i), so that is the
/// same number whenever it is added. −F goes to j when j is in the block, otherwise to the
/// pair's spill slot, which the spill phase adds (contact/force_pass.cpp). The row being
/// summed is carried from one chunk to the next.
struct RowScatter {
  std::int32_t bhi = 0;  ///< first row after the block
  std::int32_t cur = -1;
  double ax = 0, ay = 0, at = 0;
};

/// Add the sum of row i to its particle.
WETDEM_INLINE void add_row(const KernelArgs& a, std::int32_t i, double ax, double ay, double at) {
  a.fx[i] += ax;
  a.fy[i] += ay;
  a.tq[i] += at;
}

inline void scatter_chunk(const KernelArgs& a, RowScatter& rs, const Chunk& ch, std::int32_t q0, std::int32_t q1) {
  double* __restrict fx = a.fx;
  double* __restrict fy = a.fy;
  double* __restrict tq = a.tq;
  const std::int32_t* __restrict pi = a.pi;
  const std::int32_t* __restrict pj = a.pj;
  const std::int32_t bhi = rs.bhi;
  std::int32_t cur = rs.cur;
  double ax = rs.ax, ay = rs.ay, at = rs.at;
  for (std::int32_t q = q0; q < q1; ++q) {
    const std::int32_t k = q - ch.base;
    const std::int32_t i = pi[q], j = pj[q];
    if (i != cur) {
      if (cur >= 0) add_row(a, cur, ax, ay, at);
      cur = i;
      ax = ch.fx[k];
      ay = ch.fy[k];
      at = ch.tq_i[k];
    } else {
      ax += ch.fx[k];
      ay += ch.fy[k];
      at += ch.tq_i[k];
    }
    if (j < bhi) {  // j > i ≥ the block's first row
      fx[j] -= ch.fx[k];
      fy[j] -= ch.fy[k];
      tq[j] += ch.tq_j[k];
    } else {
      const std::int32_t slot = a.spill_slot[q];
      a.spill_fx[slot] = ch.fx[k];
      a.spill_fy[slot] = ch.fy[k];
      a.spill_tq[slot] = ch.tq_j[k];
    }
  }
  rs.cur = cur;
  rs.ax = ax;
  rs.ay = ay;
  rs.at = at;
}

inline void scatter_flush(const KernelArgs& a, const RowScatter& rs) {
  if (rs.cur >= 0) add_row(a, rs.cur, rs.ax, rs.ay, rs.at);
}

/// Loss and virial sums, per lane: the fields of StepTotals (contact/step_totals.hpp), all
/// packs, tagged with this instruction set's namespace.
struct SumsTag {};
template <class T>
using Sums = TotalsOf<T, T, SumsTag>;

/// What the loop fetched of W pairs, and the first stage of their evaluation.
template <class T>
struct Fetched {
  PairIn<T> in;
  PairGeometry<T> g;
  T k_le = T(0.0);  ///< Lees–Edwards: boxes between j and i's image
};

template <class L, bool Periodic, bool Capillary, bool Sample>
WETDEM_INLINE void fetch_pairs(const KernelArgs& a, std::int32_t q, Fetched<typename L::T>& f) {
  using T = typename L::T;
  using M = simd::mask_t<T>;
  PairIn<T>& in = f.in;
  L::particles(a, q, in);
  if constexpr (Periodic) {
    if (a.lees_edwards) {
      lees_edwards_image(in.dx, in.dy, in.dvx, in.dvy, f.k_le, a.lx, a.ly, a.le_shift, a.le_vx, a.le_vy);
    } else {
      if (a.periodic_x) in.dx = nearest_image(in.dx, a.lx);
      if (a.periodic_y) in.dy = nearest_image(in.dy, a.ly);
    }
  }
  in.dsum_half = L::load(a.dsum_half, q);
  in.m_red = L::load(a.m_red, q);
  in.xi = L::load(a.xi, q);
  in.fdn = L::load(a.fdn, q);
  in.fdt = L::load(a.fdt, q);
  if constexpr (Capillary) {
    in.cap_f0 = L::load(a.cap_f0, q);
    in.cap_k = L::load(a.cap_k, q);
    in.s_max = L::load(a.s_max, q);
    in.ec_smax = L::load(a.ec_smax, q);
  }
  if constexpr (Capillary || Sample) {
    L::flags(a.flags, q, in.bridged, in.allowed, in.wall);
  } else {
    in.bridged = in.allowed = in.wall = M(false);
  }
  f.g = pair_geometry(in);
}

template <class L, bool Periodic, bool Capillary, bool Sample, laws::Choice C, bool Rec>
WETDEM_INLINE void finish_pairs(const KernelArgs& a, std::int32_t q, const Fetched<typename L::T>& f,
                                Sums<typename L::T>& s, Chunk& ch) {
  using T = typename L::T;
  const T& k_le = f.k_le;
  const PairOut<T> o = evaluate_pair<Capillary, Sample, C>(f.in, f.g, a.law);
  L::store(a.xi, q, o.xi);
  L::store(a.fdn, q, o.fdn);
  L::store(a.fdt, q, o.fdt);
  L::template store_flags<Capillary>(a.flags, q, o.contact, o.bridge);
  L::store(ch.fx, q - ch.base, o.fx);
  L::store(ch.fy, q - ch.base, o.fy);
  L::store(ch.tq_i, q - ch.base, o.tq_i);
  L::store(ch.tq_j, q - ch.base, o.tq_j);
  // ForceParams::record_events / record_losses: only the loops compiled with Rec test for
  // them (pair_loop picks those when a record is asked for, and on sampling steps)
  // (a dry pass has no bridge event: its event record stays the zeros of resize). The
  // losses are added to the pairs' own sums (PairList::own_*), in pair order as the
  // ledger's terms; a rupture's E_c is the pair's ec_smax, which the consumers read.
  if (Rec && a.rec_event) {
    if constexpr (Capillary) {
      L::store(a.rec_event, q, simd::select(o.formed, T(1.0), T(0.0)) + simd::select(o.ruptured, T(2.0), T(0.0)));
      if (a.rec_e_bf) L::store(a.rec_e_bf, q, o.e_bf);
    }
    if (a.rec_damp_n) {
      L::store(a.rec_damp_n, q, L::load(a.rec_damp_n, q) + o.damp_n);
      L::store(a.rec_damp_t, q, L::load(a.rec_damp_t, q) + o.damp_t);
      L::store(a.rec_slip, q, L::load(a.rec_slip, q) + o.slip);
    }
  }
  if (a.ledger) {
    s.damp_n = s.damp_n + o.damp_n;
    s.damp_t = s.damp_t + o.damp_t;
    s.slip = s.slip + o.slip;
    if constexpr (Capillary) {
      s.e_bb = s.e_bb + o.e_bb;
      s.e_bf = s.e_bf + o.e_bf;
    }
  }
  if constexpr (Capillary) {
    s.formed = s.formed + simd::select(o.formed, T(1.0), T(0.0));
    s.ruptured = s.ruptured + simd::select(o.ruptured, T(1.0), T(0.0));
  }
  if constexpr (Periodic) {
    if (a.lees_edwards) {
      s.le_fx = s.le_fx + k_le * o.fx;
      s.le_fy = s.le_fy + k_le * o.fy;
    }
  }
  if constexpr (Sample) {
    s.vxx = s.vxx + o.vxx;
    s.vxy = s.vxy + o.vxy;
    s.vyx = s.vyx + o.vyx;
    s.vyy = s.vyy + o.vyy;
  }
}

template <class L, bool Periodic, bool Capillary, bool Sample, laws::Choice C, bool Rec>
WETDEM_INLINE void pair_lanes(const KernelArgs& a, std::int32_t q, Sums<typename L::T>& s, Chunk& ch) {
  Fetched<typename L::T> f;
  fetch_pairs<L, Periodic, Capillary, Sample>(a, q, f);
  finish_pairs<L, Periodic, Capillary, Sample, C, Rec>(a, q, f, s, ch);
}

/// Add the per-lane sums to the totals, field by field in the order of StepTotals (the
/// counts are whole numbers of pairs, summed as doubles).
template <class L>
inline void add_sums(const Sums<typename L::T>& s, StepTotals& t) {
  StepTotals::for_each_field(
      [](const char*, auto& total, const auto& lanes) {
        total += static_cast<std::remove_reference_t<decltype(total)>>(L::sum(lanes));
      },
      t, s);
}

/// How far ahead of the pack being fetched the loop prefetches (pairs): about a thousand
/// cycles of work, more than a miss to the last-level cache takes.
inline constexpr std::int32_t kPrefetchAhead = 64;

/// Prefetch the pair data of the pairs [q, q + W) and the records of their j (the i
/// records are read in order; the hardware prefetcher finds those). Only when the records
/// outgrow the L2 cache (KernelArgs::prefetch): below that it costs more than it saves.
template <int W, bool Capillary>
WETDEM_INLINE void prefetch_pairs(const KernelArgs& a, std::int32_t q, std::int32_t q1) {
  __builtin_prefetch(a.dsum_half + q);
  __builtin_prefetch(a.m_red + q);
  __builtin_prefetch(a.xi + q, 1);
  __builtin_prefetch(a.fdn + q, 1);
  __builtin_prefetch(a.fdt + q, 1);
  __builtin_prefetch(a.pi + q);
  __builtin_prefetch(a.pj + q);
  if constexpr (Capillary) {
    __builtin_prefetch(a.cap_f0 + q);
    __builtin_prefetch(a.cap_k + q);
    __builtin_prefetch(a.s_max + q);
    __builtin_prefetch(a.ec_smax + q);
  }
  if (q + W <= q1)
    for (int l = 0; l < W; ++l) __builtin_prefetch(&a.hot[a.pj[q + l]]);
}

/// The pairs [q0, q1) of one block, chunk by chunk: whole packs with L, the rest of the
/// block one by one with Tail, then the chunk's scatter. (Chunk::size is a multiple of every
/// pack width, so the packs are the same as without chunks.)
template <class L, class Tail, bool Periodic, bool Capillary, bool Sample, laws::Choice C, bool Prefetch, bool Rec>
void pair_loop_as(const KernelArgs& a, std::int32_t q0, std::int32_t q1, StepTotals& out) {
  static_assert(Chunk::size % L::W == 0);
  Chunk ch;
  RowScatter rs;
  rs.bhi = (a.pi[q0] / a.block_rows + 1) * a.block_rows;
  Sums<typename L::T> s;
  Sums<double> r;
  for (std::int32_t c = q0; c < q1; c += Chunk::size) {
    const std::int32_t ce = c + Chunk::size < q1 ? c + Chunk::size : q1;
    ch.base = c;
    std::int32_t q = c;
    if constexpr (L::W > 1) {
      // software-pipelined: the next pack is fetched and its square root and division
      // issued before the current one is finished (the same operations on the same numbers)
      if (q + L::W <= ce) {
        Fetched<typename L::T> cur, next;
        fetch_pairs<L, Periodic, Capillary, Sample>(a, q, cur);
        for (; q + 2 * L::W <= ce; q += L::W) {
          if constexpr (Prefetch) prefetch_pairs<L::W, Capillary>(a, q + kPrefetchAhead, q1);
          fetch_pairs<L, Periodic, Capillary, Sample>(a, q + L::W, next);
          finish_pairs<L, Periodic, Capillary, Sample, C, Rec>(a, q, cur, s, ch);
          cur = next;
        }
        finish_pairs<L, Periodic, Capillary, Sample, C, Rec>(a, q, cur, s, ch);
        q += L::W;
      }
    }
    for (; q < ce; ++q) pair_lanes<Tail, Periodic, Capillary, Sample, C, Rec>(a, q, r, ch);
    scatter_chunk(a, rs, ch, c, ce);
  }
  scatter_flush(a, rs);
  if constexpr (L::W > 1) add_sums<L>(s, out);
  add_sums<Tail>(r, out);
}

// The prefetching loop is a separate instantiation: a test of KernelArgs::prefetch inside
// the pack loop slows the wet loop of small packs (docs/performance.md). So is the loop that
// keeps the pairs' records (ForceParams::record_events / record_losses): a test of them in
// every pack slows the loops by a few per cent. The sampling steps (one in many) do without
// prefetching, which keeps the number of loops each instruction set compiles small, and so
// does a step that keeps records.
template <class L, class Tail, bool Periodic, bool Capillary, bool Sample, laws::Choice C>
void pair_loop(const KernelArgs& a, std::int32_t q0, std::int32_t q1, StepTotals& out) {
  out = StepTotals{};
  if (q0 >= q1) return;
  if (a.rec_event) return pair_loop_as<L, Tail, Periodic, Capillary, Sample, C, false, true>(a, q0, q1, out);
  if constexpr (L::W > 1 && !Sample)
    if (a.prefetch) return pair_loop_as<L, Tail, Periodic, Capillary, Sample, C, true, false>(a, q0, q1, out);
  pair_loop_as<L, Tail, Periodic, Capillary, Sample, C, false, false>(a, q0, q1, out);
}

template <class L, class Tail, bool P, bool C, bool S, int... K>
constexpr void fill_choices(KernelTable& t, std::integer_sequence<int, K...>) {
  ((t.fn[P][C][S][K] = &pair_loop<L, Tail, P, C, S, laws::choice_at(K)>), ...);
}

/// Every variant of the loop for one lanes policy: [periodic][capillary][sample] and every
/// laws::Choice.
template <class L, class Tail>
constexpr KernelTable make_kernel_table(const char* name) {
  KernelTable t{name, L::W, {}, L::pack};
  constexpr auto choices = std::make_integer_sequence<int, laws::kChoices>{};
  fill_choices<L, Tail, false, false, false>(t, choices);
  fill_choices<L, Tail, false, false, true>(t, choices);
  fill_choices<L, Tail, false, true, false>(t, choices);
  fill_choices<L, Tail, false, true, true>(t, choices);
  fill_choices<L, Tail, true, false, false>(t, choices);
  fill_choices<L, Tail, true, false, true>(t, choices);
  fill_choices<L, Tail, true, true, false>(t, choices);
  fill_choices<L, Tail, true, true, true>(t, choices);
  return t;
}

}  // namespace WETDEM_ARCH_NS
}  // namespace wetdem::contact

// The force pass (see force_pass.hpp for the phases and the energy accounting).
#include "contact/force_pass.hpp"

#include <algorithm>
#include <cmath>

#if defined(__AVX512F__)
#include <immintrin.h>
// GCC 12's own AVX-512 headers trip -Wmaybe-uninitialized (_mm512_undefined_pd inside
// the unpack intrinsics): a false positive in system headers, silenced for this file
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif

#ifdef _OPENMP
#include <omp.h>
#endif

namespace wetdem {

void ForceScratch::resize(const PairList& pl) {
  const std::size_t np = pl.size();
  pfx.assign(np, 0.0);
  pfy.assign(np, 0.0);
  ptqi.assign(np, 0.0);
  ptqj.assign(np, 0.0);
  block_totals.assign(pl.n_blocks(), StepTotals{});
}

namespace {

inline double sel(bool c, double a, double b) { return c ? a : b; }

// Kernel phase for pairs [q0, q1), reference version: every term is computed and the
// results selected, in exactly the order of operations of the AVX-512 version below, so
// both give bit-identical forces and history per pair (a unit test checks it). Kept out
// of line: inlined into run_pass, GCC 12 at -O3 compiled the periodic sampling variant
// to a result one ulp off in some pair forces, and the reference stopped matching.
template <bool Periodic, bool Capillary, bool Sample, bool Luding>
__attribute__((noinline)) void kernel_scalar(const Particles& p, PairList& pl, const Domain& dom, const ForceParams& fp, ForceScratch& sc,
                  std::int32_t q0, std::int32_t q1, StepTotals& tot) {
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict vx = p.vx.data();
  const double* __restrict vy = p.vy.data();
  const double* __restrict w = p.w.data();
  const double* __restrict d = p.d.data();
  const std::int32_t* __restrict pi = pl.i.data();
  const std::int32_t* __restrict pj = pl.j.data();
  const double* __restrict dsum = pl.dsum_half.data();
  const double* __restrict mred = pl.m_red.data();
  const double* __restrict capf0 = pl.cap_f0.data();
  const double* __restrict capk = pl.cap_k.data();
  const double* __restrict smax = pl.s_max.data();
  const double* __restrict ecs = pl.ec_smax.data();
  double* __restrict xi = pl.xi.data();
  double* __restrict fdn = pl.fdn.data();
  double* __restrict fdt = pl.fdt.data();
  std::uint8_t* __restrict flags = pl.flags.data();
  double* __restrict pfx = sc.pfx.data();
  double* __restrict pfy = sc.pfy.data();
  double* __restrict ptqi = sc.ptqi.data();
  double* __restrict ptqj = sc.ptqj.data();

  const double kn = fp.normal.kn, eta_n = fp.normal.eta_n;
  const double kt = fp.tangential.kt, eta_t = fp.tangential.eta_t, mu = fp.tangential.mu;
  const double dt = fp.dt, half_dt = 0.5 * fp.dt;
  const double lx = dom.lx(), ly = dom.ly();
  const bool px = dom.periodic_x, py = dom.periodic_y;

  double s_dn = 0, s_dt = 0, s_slip = 0, s_bb = 0, s_xx = 0, s_xy = 0, s_yx = 0, s_yy = 0;
  std::int64_t n_form = 0, n_rupt = 0;
  for (std::int32_t q = q0; q < q1; ++q) {
    const std::int32_t i = pi[q], j = pj[q];
    double dx = x[i] - x[j], dy = y[i] - y[j];
    if constexpr (Periodic) {
      dx = sel(px, dx - lx * std::nearbyint(dx / lx), dx);
      dy = sel(py, dy - ly * std::nearbyint(dy / ly), dy);
    }
    const int fl = flags[q];
    const double r2 = dx * dx + dy * dy;
    const double r = std::sqrt(r2);
    const double inv_r = 1.0 / r;
    const double nx = dx * inv_r, ny = dy * inv_r;
    const double ov = dsum[q] - r;
    const double dvx = vx[i] - vx[j], dvy = vy[i] - vy[j];
    const double ri = 0.5 * d[i], rj = 0.5 * d[j];
    const double vn = dvx * nx + dvy * ny;
    const double vt = -dvx * ny + dvy * nx - (ri * w[i] + rj * w[j]);
    const double m = mred[q];
    const bool touching = ov > 0.0;

    // normal spring-dashpot (kernels/normal.hpp)
    const double f_damp = -eta_n * m * vn;
    const double fnc = kn * ov + f_damp;
    // Cundall-Strack spring with the Coulomb cap (kernels/tangential.hpp)
    const double xi0 = xi[q];
    const double xi_t = xi0 + vt * dt;
    const double dtr = -eta_t * m * vt;
    const double f_trial = -kt * xi_t + dtr;
    const double cap = mu * std::fabs(fnc);
    const double af = std::fabs(f_trial);
    const bool slide = af > cap;
    double ft, xi1, dt1;
    if constexpr (Luding) {
      ft = sel(slide, std::copysign(cap, f_trial), f_trial);
      xi1 = sel(slide, -(ft - dtr) / kt, xi_t);
      dt1 = dtr;
    } else {
      const double s = sel(slide, cap / sel(slide, af, 1.0), 1.0);
      ft = s * f_trial;
      xi1 = s * xi_t;
      dt1 = s * dtr;
    }
    // losses (trapezoid with the dashpot forces of the last step; a pair that is not
    // touching and was not has zero history, so its terms vanish)
    s_dn += -(fdn[q] + sel(touching, f_damp, 0.0)) * half_dt * vn;
    s_dt += -(fdt[q] + sel(touching, dt1, 0.0)) * half_dt * vt;
    s_slip += sel(touching, 0.5 * kt * (xi0 + xi1) * (xi_t - xi1), 0.5 * kt * xi0 * xi_t);
    xi[q] = sel(touching, xi1, 0.0);
    fdn[q] = sel(touching, f_damp, 0.0);
    fdt[q] = sel(touching, dt1, 0.0);
    double fn = sel(touching, fnc, 0.0);
    const double ftv = sel(touching, ft, 0.0);
    int nfl = (fl & ~pairflag::contact) | (touching ? pairflag::contact : 0);

    if constexpr (Capillary) {
      const bool allowed = fl & pairflag::bridge_allowed;
      const bool bridged = fl & pairflag::bridge;
      const bool form = allowed && !bridged && ov >= 0.0;  // hysteresis: forms only on touching
      const bool rupt = bridged && -ov > smax[q];
      const bool alive = (bridged && !rupt) || form;
      n_form += form ? 1 : 0;
      n_rupt += rupt ? 1 : 0;
      s_bb += sel(rupt, ecs[q], 0.0);
      const double sh = sel(ov < 0.0, -ov * capk[q], 0.0);
      fn -= sel(alive, capf0[q] / (1.0 + 1.05 * sh + 2.5 * sh * sh), 0.0);
      nfl = (nfl & ~pairflag::bridge) | (alive ? pairflag::bridge : 0);
    }
    flags[q] = static_cast<std::uint8_t>(nfl);

    const double Fx = fn * nx - ftv * ny;
    const double Fy = fn * ny + ftv * nx;
    pfx[q] = Fx;
    pfy[q] = Fy;
    ptqi[q] = -ri * ftv;
    ptqj[q] = -rj * ftv;
    if constexpr (Sample) {
      // the system side of a wall contact: branch to the contact point
      const bool wl = fl & pairflag::wall;
      const double arm = ri - 0.5 * ov;
      const double lxv = sel(wl, arm * nx, dx), lyv = sel(wl, arm * ny, dy);
      s_xx += lxv * Fx;
      s_xy += lxv * Fy;
      s_yx += lyv * Fx;
      s_yy += lyv * Fy;
    }
  }
  tot.damp_n = s_dn;
  tot.damp_t = s_dt;
  tot.slip = s_slip;
  tot.e_bb = s_bb;
  tot.formed = n_form;
  tot.ruptured = n_rupt;
  tot.vxx = s_xx;
  tot.vxy = s_xy;
  tot.vyx = s_yx;
  tot.vyy = s_yy;
}

#if defined(__AVX512F__) && defined(__AVX512BW__) && defined(__AVX512VL__)
#define WETDEM_HAVE_AVX512_KERNEL 1

// Load the records of eight particles and transpose them: out[k] holds field k of the
// eight particles (x, y, vx, vy, w, r). 8 unpacks + 8 + 6 128-bit shuffles.
inline void load_transposed(const HotParticle* hot, const std::int32_t* idx, __m512d& f0, __m512d& f1, __m512d& f2,
                            __m512d& f3, __m512d& f4, __m512d& f5) {
  const __m512d r0 = _mm512_load_pd(&hot[idx[0]].x), r1 = _mm512_load_pd(&hot[idx[1]].x);
  const __m512d r2 = _mm512_load_pd(&hot[idx[2]].x), r3 = _mm512_load_pd(&hot[idx[3]].x);
  const __m512d r4 = _mm512_load_pd(&hot[idx[4]].x), r5 = _mm512_load_pd(&hot[idx[5]].x);
  const __m512d r6 = _mm512_load_pd(&hot[idx[6]].x), r7 = _mm512_load_pd(&hot[idx[7]].x);
  const __m512d t0 = _mm512_unpacklo_pd(r0, r1), t1 = _mm512_unpackhi_pd(r0, r1);
  const __m512d t2 = _mm512_unpacklo_pd(r2, r3), t3 = _mm512_unpackhi_pd(r2, r3);
  const __m512d t4 = _mm512_unpacklo_pd(r4, r5), t5 = _mm512_unpackhi_pd(r4, r5);
  const __m512d t6 = _mm512_unpacklo_pd(r6, r7), t7 = _mm512_unpackhi_pd(r6, r7);
  // 128-bit chunk k of t0 is (r0[2k], r1[2k]); gather chunks 0 and 2 (fields 0 and 4) ...
  const __m512d u0 = _mm512_shuffle_f64x2(t0, t2, 0x88), u4 = _mm512_shuffle_f64x2(t4, t6, 0x88);
  const __m512d u1 = _mm512_shuffle_f64x2(t1, t3, 0x88), u5 = _mm512_shuffle_f64x2(t5, t7, 0x88);
  // ... and chunks 1 and 3 (fields 2 and 6)
  const __m512d u2 = _mm512_shuffle_f64x2(t0, t2, 0xDD), u6 = _mm512_shuffle_f64x2(t4, t6, 0xDD);
  const __m512d u3 = _mm512_shuffle_f64x2(t1, t3, 0xDD), u7 = _mm512_shuffle_f64x2(t5, t7, 0xDD);
  f0 = _mm512_shuffle_f64x2(u0, u4, 0x88);  // x
  f4 = _mm512_shuffle_f64x2(u0, u4, 0xDD);  // w
  f1 = _mm512_shuffle_f64x2(u1, u5, 0x88);  // y
  f5 = _mm512_shuffle_f64x2(u1, u5, 0xDD);  // r
  f2 = _mm512_shuffle_f64x2(u2, u6, 0x88);  // vx
  f3 = _mm512_shuffle_f64x2(u3, u7, 0x88);  // vy
}

// The same kernel, eight pairs at a time with AVX-512: gathers for particle data,
// contiguous (masked) loads and stores for pair data, masks instead of branches. Only
// mul/add/sub/div/sqrt (no FMA), in the scalar version's order: every lane is
// bit-identical to kernel_scalar. The loss sums are kept per lane and added at the end
// (a fixed order: the same for any number of threads).
template <bool Periodic, bool Capillary, bool Sample, bool Luding>
void kernel_avx512(const Particles& p, PairList& pl, const Domain& dom, const ForceParams& fp, ForceScratch& sc,
                   std::int32_t q0, std::int32_t q1, StepTotals& tot) {
  (void)p;
  const HotParticle* hot = sc.hot.data();
  const std::int32_t* pi = pl.i.data();
  const std::int32_t* pj = pl.j.data();
  const double* dsum = pl.dsum_half.data();
  const double* mred = pl.m_red.data();
  const double* capf0 = pl.cap_f0.data();
  const double* capk = pl.cap_k.data();
  const double* smax = pl.s_max.data();
  const double* ecs = pl.ec_smax.data();
  double* xi = pl.xi.data();
  double* fdn = pl.fdn.data();
  double* fdt = pl.fdt.data();
  std::uint8_t* flags = pl.flags.data();
  double* pfx = sc.pfx.data();
  double* pfy = sc.pfy.data();
  double* ptqi = sc.ptqi.data();
  double* ptqj = sc.ptqj.data();

  const __m512d zero = _mm512_setzero_pd(), half = _mm512_set1_pd(0.5), one = _mm512_set1_pd(1.0);
  const __m512d kn = _mm512_set1_pd(fp.normal.kn), eta_n = _mm512_set1_pd(fp.normal.eta_n);
  const __m512d kt = _mm512_set1_pd(fp.tangential.kt), eta_t = _mm512_set1_pd(fp.tangential.eta_t);
  const __m512d mu = _mm512_set1_pd(fp.tangential.mu), dtv = _mm512_set1_pd(fp.dt), hdt = _mm512_set1_pd(0.5 * fp.dt);
  const __m512d c105 = _mm512_set1_pd(1.05), c25 = _mm512_set1_pd(2.5);
  const __m512d lx = _mm512_set1_pd(dom.lx()), ly = _mm512_set1_pd(dom.ly());
  const __m512d absmask = _mm512_castsi512_pd(_mm512_set1_epi64(0x7fffffffffffffffLL));
  const __m512d signmask = _mm512_castsi512_pd(_mm512_set1_epi64(static_cast<long long>(0x8000000000000000ULL)));
  const __m128i b_contact = _mm_set1_epi8(static_cast<char>(pairflag::contact));
  const __m128i b_bridge = _mm_set1_epi8(static_cast<char>(pairflag::bridge));
  const __m128i b_allowed = _mm_set1_epi8(static_cast<char>(pairflag::bridge_allowed));
  const __m128i b_wall = _mm_set1_epi8(static_cast<char>(pairflag::wall));
  const bool perx = dom.periodic_x, pery = dom.periodic_y;
  const bool with_ledger = fp.ledger;

  __m512d a_dn = zero, a_dt = zero, a_slip = zero, a_bb = zero, a_xx = zero, a_xy = zero, a_yx = zero, a_yy = zero;
  std::int64_t n_form = 0, n_rupt = 0;

  for (std::int32_t q = q0; q < q1; q += 8) {
    const int left = q1 - q;
    const __mmask8 m = left >= 8 ? static_cast<__mmask8>(0xFF) : static_cast<__mmask8>((1u << left) - 1u);
    // idle lanes (beyond the block) read particle 0: valid memory, results masked off
    alignas(32) std::int32_t ii[8], jj[8];
    for (int l = 0; l < 8; ++l) {
      ii[l] = l < left ? pi[q + l] : 0;
      jj[l] = l < left ? pj[q + l] : 0;
    }
    __m512d Xi, Yi, VXi, VYi, Wi, Ri, Xj, Yj, VXj, VYj, Wj, Rj;
    load_transposed(hot, ii, Xi, Yi, VXi, VYi, Wi, Ri);
    load_transposed(hot, jj, Xj, Yj, VXj, VYj, Wj, Rj);
    auto ld = [&](const double* a) { return _mm512_maskz_loadu_pd(m, a + q); };

    __m512d dx = _mm512_sub_pd(Xi, Xj);
    __m512d dy = _mm512_sub_pd(Yi, Yj);
    if constexpr (Periodic) {
      if (perx) dx = _mm512_sub_pd(dx, _mm512_mul_pd(lx, _mm512_roundscale_pd(_mm512_div_pd(dx, lx), _MM_FROUND_TO_NEAREST_INT)));
      if (pery) dy = _mm512_sub_pd(dy, _mm512_mul_pd(ly, _mm512_roundscale_pd(_mm512_div_pd(dy, ly), _MM_FROUND_TO_NEAREST_INT)));
    }
    const __m128i fl = _mm_maskz_loadu_epi8(m, flags + q);
    // idle lanes get r = 1 so nothing there divides by zero
    const __m512d r2 = _mm512_mask_mov_pd(one, m, _mm512_add_pd(_mm512_mul_pd(dx, dx), _mm512_mul_pd(dy, dy)));
    const __m512d r = _mm512_sqrt_pd(r2);
    const __m512d inv_r = _mm512_div_pd(one, r);
    const __m512d nx = _mm512_mul_pd(dx, inv_r), ny = _mm512_mul_pd(dy, inv_r);
    const __m512d ov = _mm512_sub_pd(ld(dsum), r);
    const __m512d dvx = _mm512_sub_pd(VXi, VXj), dvy = _mm512_sub_pd(VYi, VYj);
    const __m512d ri = Ri, rj = Rj;
    const __m512d vn = _mm512_add_pd(_mm512_mul_pd(dvx, nx), _mm512_mul_pd(dvy, ny));
    const __m512d vt = _mm512_sub_pd(_mm512_add_pd(_mm512_mul_pd(_mm512_sub_pd(zero, dvx), ny), _mm512_mul_pd(dvy, nx)),
                                     _mm512_add_pd(_mm512_mul_pd(ri, Wi), _mm512_mul_pd(rj, Wj)));
    const __m512d mm = ld(mred);
    const __mmask8 touching = _mm512_mask_cmp_pd_mask(m, ov, zero, _CMP_GT_OQ);

    const __m512d f_damp = _mm512_mul_pd(_mm512_mul_pd(_mm512_sub_pd(zero, eta_n), mm), vn);
    const __m512d fnc = _mm512_add_pd(_mm512_mul_pd(kn, ov), f_damp);
    const __m512d xi0 = ld(xi);
    const __m512d xi_t = _mm512_add_pd(xi0, _mm512_mul_pd(vt, dtv));
    const __m512d dtr = _mm512_mul_pd(_mm512_mul_pd(_mm512_sub_pd(zero, eta_t), mm), vt);
    const __m512d f_trial = _mm512_add_pd(_mm512_mul_pd(_mm512_sub_pd(zero, kt), xi_t), dtr);
    const __m512d cap = _mm512_mul_pd(mu, _mm512_and_pd(fnc, absmask));
    const __m512d af = _mm512_and_pd(f_trial, absmask);
    const __mmask8 slide = _mm512_cmp_pd_mask(af, cap, _CMP_GT_OQ);
    __m512d ft, xi1, dt1;
    if constexpr (Luding) {
      const __m512d capsgn = _mm512_or_pd(cap, _mm512_and_pd(f_trial, signmask));  // copysign(cap, f_trial)
      ft = _mm512_mask_mov_pd(f_trial, slide, capsgn);
      xi1 = _mm512_mask_mov_pd(xi_t, slide, _mm512_div_pd(_mm512_sub_pd(zero, _mm512_sub_pd(ft, dtr)), kt));
      dt1 = dtr;
    } else {
      const __m512d s = _mm512_mask_mov_pd(one, slide, _mm512_div_pd(cap, _mm512_mask_mov_pd(one, slide, af)));
      ft = _mm512_mul_pd(s, f_trial);
      xi1 = _mm512_mul_pd(s, xi_t);
      dt1 = _mm512_mul_pd(s, dtr);
    }
    // losses
    if (with_ledger) {
      const __m512d fdn0 = ld(fdn), fdt0 = ld(fdt);
      a_dn = _mm512_add_pd(a_dn, _mm512_mul_pd(_mm512_mul_pd(_mm512_sub_pd(zero, _mm512_add_pd(fdn0, _mm512_maskz_mov_pd(touching, f_damp))), hdt), vn));
      a_dt = _mm512_add_pd(a_dt, _mm512_mul_pd(_mm512_mul_pd(_mm512_sub_pd(zero, _mm512_add_pd(fdt0, _mm512_maskz_mov_pd(touching, dt1))), hdt), vt));
      const __m512d slip_c = _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(half, kt), _mm512_add_pd(xi0, xi1)), _mm512_sub_pd(xi_t, xi1));
      const __m512d slip_e = _mm512_mul_pd(_mm512_mul_pd(_mm512_mul_pd(half, kt), xi0), xi_t);
      a_slip = _mm512_add_pd(a_slip, _mm512_maskz_mov_pd(m, _mm512_mask_mov_pd(slip_e, touching, slip_c)));
    }
    _mm512_mask_storeu_pd(xi + q, m, _mm512_maskz_mov_pd(touching, xi1));
    _mm512_mask_storeu_pd(fdn + q, m, _mm512_maskz_mov_pd(touching, f_damp));
    _mm512_mask_storeu_pd(fdt + q, m, _mm512_maskz_mov_pd(touching, dt1));
    __m512d fn = _mm512_maskz_mov_pd(touching, fnc);
    const __m512d ftv = _mm512_maskz_mov_pd(touching, ft);
    // new flags: contact bit from `touching`
    __m128i nfl = _mm_andnot_si128(b_contact, fl);
    nfl = _mm_mask_blend_epi8(static_cast<__mmask16>(touching), nfl, _mm_or_si128(nfl, b_contact));

    if constexpr (Capillary) {
      const __mmask8 allowed = static_cast<__mmask8>(_mm_mask_test_epi8_mask(m, fl, b_allowed));
      const __mmask8 bridged = static_cast<__mmask8>(_mm_mask_test_epi8_mask(m, fl, b_bridge));
      const __mmask8 ge0 = _mm512_mask_cmp_pd_mask(m, ov, zero, _CMP_GE_OQ);
      const __mmask8 form = allowed & static_cast<__mmask8>(~bridged) & ge0;
      const __mmask8 beyond = _mm512_mask_cmp_pd_mask(m, _mm512_sub_pd(zero, ov), ld(smax), _CMP_GT_OQ);
      const __mmask8 rupt = bridged & beyond;
      const __mmask8 alive = static_cast<__mmask8>((bridged & static_cast<__mmask8>(~rupt)) | form);
      n_form += __builtin_popcount(form);
      n_rupt += __builtin_popcount(rupt);
      if (with_ledger) a_bb = _mm512_add_pd(a_bb, _mm512_maskz_mov_pd(rupt, ld(ecs)));
      const __mmask8 sep = _mm512_mask_cmp_pd_mask(m, ov, zero, _CMP_LT_OQ);
      const __m512d sh = _mm512_maskz_mov_pd(sep, _mm512_mul_pd(_mm512_sub_pd(zero, ov), ld(capk)));
      const __m512d den = _mm512_add_pd(_mm512_add_pd(one, _mm512_mul_pd(c105, sh)), _mm512_mul_pd(_mm512_mul_pd(c25, sh), sh));
      fn = _mm512_sub_pd(fn, _mm512_maskz_mov_pd(alive, _mm512_div_pd(ld(capf0), den)));
      nfl = _mm_andnot_si128(b_bridge, nfl);
      nfl = _mm_mask_blend_epi8(static_cast<__mmask16>(alive), nfl, _mm_or_si128(nfl, b_bridge));
    }
    _mm_mask_storeu_epi8(flags + q, static_cast<__mmask16>(m), nfl);

    const __m512d Fx = _mm512_sub_pd(_mm512_mul_pd(fn, nx), _mm512_mul_pd(ftv, ny));
    const __m512d Fy = _mm512_add_pd(_mm512_mul_pd(fn, ny), _mm512_mul_pd(ftv, nx));
    _mm512_mask_storeu_pd(pfx + q, m, Fx);
    _mm512_mask_storeu_pd(pfy + q, m, Fy);
    _mm512_mask_storeu_pd(ptqi + q, m, _mm512_mul_pd(_mm512_sub_pd(zero, ri), ftv));
    _mm512_mask_storeu_pd(ptqj + q, m, _mm512_mul_pd(_mm512_sub_pd(zero, rj), ftv));
    if constexpr (Sample) {
      const __mmask8 wl = static_cast<__mmask8>(_mm_mask_test_epi8_mask(m, fl, b_wall));
      const __m512d arm = _mm512_sub_pd(ri, _mm512_mul_pd(half, ov));
      const __m512d lxv = _mm512_mask_mov_pd(dx, wl, _mm512_mul_pd(arm, nx));
      const __m512d lyv = _mm512_mask_mov_pd(dy, wl, _mm512_mul_pd(arm, ny));
      a_xx = _mm512_add_pd(a_xx, _mm512_maskz_mov_pd(m, _mm512_mul_pd(lxv, Fx)));
      a_xy = _mm512_add_pd(a_xy, _mm512_maskz_mov_pd(m, _mm512_mul_pd(lxv, Fy)));
      a_yx = _mm512_add_pd(a_yx, _mm512_maskz_mov_pd(m, _mm512_mul_pd(lyv, Fx)));
      a_yy = _mm512_add_pd(a_yy, _mm512_maskz_mov_pd(m, _mm512_mul_pd(lyv, Fy)));
    }
  }
  tot.damp_n = _mm512_reduce_add_pd(a_dn);
  tot.damp_t = _mm512_reduce_add_pd(a_dt);
  tot.slip = _mm512_reduce_add_pd(a_slip);
  tot.e_bb = _mm512_reduce_add_pd(a_bb);
  tot.formed = n_form;
  tot.ruptured = n_rupt;
  tot.vxx = _mm512_reduce_add_pd(a_xx);
  tot.vxy = _mm512_reduce_add_pd(a_xy);
  tot.vyx = _mm512_reduce_add_pd(a_yx);
  tot.vyy = _mm512_reduce_add_pd(a_yy);
}
#endif

// Scatter phase of block b, in pair order. Pairs are sorted by i, so the contributions
// to i of one row are summed in registers and stored once per pair without reading
// memory (a chain of read-modify-writes on one address would wait on store forwarding);
// the row sum is added to what i received before as a j: f_i = (earlier rows) + (own
// row). −F goes to j when j is in the block, otherwise the spill phase adds it.
void scatter_phase(Particles& p, const PairList& pl, const ForceScratch& sc, std::size_t b) {
  const std::int32_t B = pl.block_rows;
  const std::int32_t blo = static_cast<std::int32_t>(b) * B, bhi = blo + B;
  const std::int32_t q0 = pl.block_pair_begin[b], q1 = pl.block_pair_begin[b + 1];
  double* __restrict fx = p.fx.data();
  double* __restrict fy = p.fy.data();
  double* __restrict tq = p.tq.data();
  const std::int32_t* __restrict pi = pl.i.data();
  const std::int32_t* __restrict pj = pl.j.data();
  const double* __restrict pfx = sc.pfx.data();
  const double* __restrict pfy = sc.pfy.data();
  const double* __restrict ptqi = sc.ptqi.data();
  const double* __restrict ptqj = sc.ptqj.data();
  std::int32_t cur = -1;
  double bx = 0, by = 0, bt = 0, ax = 0, ay = 0, at = 0;
  for (std::int32_t q = q0; q < q1; ++q) {
    const std::int32_t i = pi[q], j = pj[q];
    if (i != cur) {
      cur = i;
      bx = fx[i];
      by = fy[i];
      bt = tq[i];
      ax = pfx[q];
      ay = pfy[q];
      at = ptqi[q];
    } else {
      ax += pfx[q];
      ay += pfy[q];
      at += ptqi[q];
    }
    fx[i] = bx + ax;
    fy[i] = by + ay;
    tq[i] = bt + at;
    if (j < bhi) {  // j > i ≥ blo
      fx[j] -= pfx[q];
      fy[j] -= pfy[q];
      tq[j] += ptqj[q];
    }
  }
}

template <bool Periodic, bool Capillary, bool Sample, bool Luding>
void block_pass(Particles& p, PairList& pl, const Domain& dom, const ForceParams& fp, ForceScratch& sc, std::size_t b) {
#ifdef WETDEM_HAVE_AVX512_KERNEL
  if (fp.simd)
    kernel_avx512<Periodic, Capillary, Sample, Luding>(p, pl, dom, fp, sc, pl.block_pair_begin[b], pl.block_pair_begin[b + 1],
                                                       sc.block_totals[b]);
  else
#endif
    kernel_scalar<Periodic, Capillary, Sample, Luding>(p, pl, dom, fp, sc, pl.block_pair_begin[b], pl.block_pair_begin[b + 1],
                                                       sc.block_totals[b]);
  scatter_phase(p, pl, sc, b);
}

void spill_phase(Particles& p, const PairList& pl, const ForceScratch& sc, std::size_t b) {
  for (std::int32_t s = pl.spill_block_begin[b]; s < pl.spill_block_begin[b + 1]; ++s) {
    const auto slot = static_cast<std::size_t>(pl.spill_order[static_cast<std::size_t>(s)]);
    const auto k = static_cast<std::size_t>(pl.spill_target[slot]);
    const auto q = static_cast<std::size_t>(pl.spill_pair[slot]);
    p.fx[k] -= sc.pfx[q];
    p.fy[k] -= sc.pfy[q];
    p.tq[k] += sc.ptqj[q];
  }
}

// Zero the forces of the particles [lo, hi) (gravity on the system ones) and pack their
// kernel records.
void pack_rows(HotParticle* __restrict h, const double* __restrict x, const double* __restrict y,
               const double* __restrict vx, const double* __restrict vy, const double* __restrict w,
               const double* __restrict d, std::size_t lo, std::size_t hi) {
  for (std::size_t k = lo; k < hi; ++k) h[k] = {x[k], y[k], vx[k], vy[k], w[k], 0.5 * d[k], 0.0, 0.0};
}

void prepare_rows(Particles& p, const ForceParams& fp, ForceScratch& sc, bool pack, std::size_t lo, std::size_t hi) {
  std::fill(p.fx.begin() + static_cast<std::ptrdiff_t>(lo), p.fx.begin() + static_cast<std::ptrdiff_t>(hi), 0.0);
  std::fill(p.fy.begin() + static_cast<std::ptrdiff_t>(lo), p.fy.begin() + static_cast<std::ptrdiff_t>(hi), 0.0);
  std::fill(p.tq.begin() + static_cast<std::ptrdiff_t>(lo), p.tq.begin() + static_cast<std::ptrdiff_t>(hi), 0.0);
  if (fp.gravity != 0.0)
    for (std::size_t k = lo; k < std::min(hi, p.n_system); ++k) p.fy[k] = -p.m[k] * fp.gravity;
  if (pack) pack_rows(sc.hot.data(), p.x.data(), p.y.data(), p.vx.data(), p.vy.data(), p.w.data(), p.d.data(), lo, hi);
}

// One pass over the blocks of core/parallel.hpp with a static schedule (the same blocks
// on the same thread as the integrator's loops): prepare, kernel + in-block scatter,
// then the spills into each block. Each phase ends at a barrier.
template <bool Periodic, bool Capillary, bool Sample, bool Luding>
StepTotals run_pass(Particles& p, PairList& pl, const Domain& dom, const ForceParams& fp, ForceScratch& sc, int threads,
                    bool pack) {
  const std::size_t n = p.size();
  const auto nb = static_cast<std::ptrdiff_t>(pl.n_blocks());
  const auto nbp = static_cast<std::ptrdiff_t>(par::n_blocks(n));
  const std::size_t rows = par::block_rows(n);
  if (threads > 1 && nb > 1) {
#pragma omp parallel num_threads(threads)
    {
#pragma omp for schedule(static)
      for (std::ptrdiff_t b = 0; b < nbp; ++b) {
        const std::size_t lo = static_cast<std::size_t>(b) * rows;
        prepare_rows(p, fp, sc, pack, lo, std::min(lo + rows, n));
      }
#pragma omp for schedule(static)
      for (std::ptrdiff_t b = 0; b < nb; ++b)
        block_pass<Periodic, Capillary, Sample, Luding>(p, pl, dom, fp, sc, static_cast<std::size_t>(b));
#pragma omp for schedule(static)
      for (std::ptrdiff_t b = 0; b < nb; ++b) spill_phase(p, pl, sc, static_cast<std::size_t>(b));
    }
  } else {
    prepare_rows(p, fp, sc, pack, 0, n);
    for (std::ptrdiff_t b = 0; b < nb; ++b) block_pass<Periodic, Capillary, Sample, Luding>(p, pl, dom, fp, sc, static_cast<std::size_t>(b));
    for (std::ptrdiff_t b = 0; b < nb; ++b) spill_phase(p, pl, sc, static_cast<std::size_t>(b));
  }
  StepTotals tot;
  for (std::size_t b = 0; b < pl.n_blocks(); ++b) tot.add(sc.block_totals[b]);
  return tot;
}

template <bool Periodic, bool Capillary, bool Sample>
StepTotals dispatch_rule(Particles& p, PairList& pl, const Domain& dom, const ForceParams& fp, ForceScratch& sc, int threads,
                         bool pack) {
  return fp.tangential.rule == kernels::SlipRule::luding
             ? run_pass<Periodic, Capillary, Sample, true>(p, pl, dom, fp, sc, threads, pack)
             : run_pass<Periodic, Capillary, Sample, false>(p, pl, dom, fp, sc, threads, pack);
}

}  // namespace

bool simd_kernel_available() {
#ifdef WETDEM_HAVE_AVX512_KERNEL
  return true;
#else
  return false;
#endif
}

StepTotals force_pass(Particles& p, PairList& pl, const Domain& dom, const ForceParams& fp, ForceScratch& sc,
                      bool sample, int threads) {
  if (sc.block_totals.size() != pl.n_blocks() || sc.pfx.size() != pl.size()) sc.resize(pl);
  const bool pack = fp.simd && simd_kernel_available();
  if (pack && sc.hot.size() != p.size()) sc.hot.resize(p.size());
  const bool per = dom.periodic();
  const bool cap = fp.capillary;
  if (per) {
    if (cap) return sample ? dispatch_rule<true, true, true>(p, pl, dom, fp, sc, threads, pack) : dispatch_rule<true, true, false>(p, pl, dom, fp, sc, threads, pack);
    return sample ? dispatch_rule<true, false, true>(p, pl, dom, fp, sc, threads, pack) : dispatch_rule<true, false, false>(p, pl, dom, fp, sc, threads, pack);
  }
  if (cap) return sample ? dispatch_rule<false, true, true>(p, pl, dom, fp, sc, threads, pack) : dispatch_rule<false, true, false>(p, pl, dom, fp, sc, threads, pack);
  return sample ? dispatch_rule<false, false, true>(p, pl, dom, fp, sc, threads, pack) : dispatch_rule<false, false, false>(p, pl, dom, fp, sc, threads, pack);
}

}  // namespace wetdem

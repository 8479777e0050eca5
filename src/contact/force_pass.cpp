#include "contact/force_pass.hpp"

#include <algorithm>
#include <cmath>

#ifdef _OPENMP
#include <omp.h>
#endif

namespace wetdem {

void ForceScratch::resize(const PairList& pl) {
  const auto ns = static_cast<std::size_t>(pl.n_spill);
  spill_fx.assign(ns, 0.0);
  spill_fy.assign(ns, 0.0);
  spill_tq.assign(ns, 0.0);
  block_totals.assign(pl.n_blocks(), StepTotals{});
}

namespace {

template <bool Periodic, bool Capillary, bool Sample>
void block_loop(Particles& p, PairList& pl, const Domain& dom, const ForceParams& fp, ForceScratch& sc,
                std::size_t b, StepTotals& tot) {
  const std::int32_t B = PairList::kBlockRows;
  const std::int32_t blo = static_cast<std::int32_t>(b) * B, bhi = blo + B;
  const std::int32_t q0 = pl.block_pair_begin[b], q1 = pl.block_pair_begin[b + 1];
  const double* __restrict x = p.x.data();
  const double* __restrict y = p.y.data();
  const double* __restrict vx = p.vx.data();
  const double* __restrict vy = p.vy.data();
  const double* __restrict w = p.w.data();
  const double* __restrict d = p.d.data();
  double* __restrict fx = p.fx.data();
  double* __restrict fy = p.fy.data();
  double* __restrict tq = p.tq.data();
  const std::int32_t* __restrict pi = pl.i.data();
  const std::int32_t* __restrict pj = pl.j.data();
  const double* __restrict dsum = pl.dsum_half.data();
  const double* __restrict mred = pl.m_red.data();
  double* __restrict xi = pl.xi.data();
  double* __restrict fdn = pl.fdn.data();
  double* __restrict fdt = pl.fdt.data();
  std::uint8_t* __restrict flags = pl.flags.data();
  const std::int32_t* __restrict slot = pl.spill_slot.data();

  const double kn = fp.normal.kn, eta_n = fp.normal.eta_n;
  const double kt = fp.tangential.kt;
  const double dt = fp.dt, half_dt = 0.5 * fp.dt;
  const double lx = dom.lx(), ly = dom.ly();

  StepTotals t;
  for (std::int32_t q = q0; q < q1; ++q) {
    const std::int32_t i = pi[q], j = pj[q];
    double dx = x[i] - x[j], dy = y[i] - y[j];
    if constexpr (Periodic) {
      if (dom.periodic_x) dx -= lx * std::nearbyint(dx / lx);
      if (dom.periodic_y) dy -= ly * std::nearbyint(dy / ly);
    }
    const double r2 = dx * dx + dy * dy;
    std::uint8_t fl = flags[q];
    const double ds = dsum[q];
    if (!(fl & (pairflag::contact | pairflag::bridge)) && !(r2 < ds * ds)) continue;  // far and stateless

    const double r = std::sqrt(r2);
    const double inv_r = 1.0 / r;
    const double nx = dx * inv_r, ny = dy * inv_r;
    const double ov = ds - r;
    const double dvx = vx[i] - vx[j], dvy = vy[i] - vy[j];
    const double ri = 0.5 * d[i], rj = 0.5 * d[j];
    const double vn = dvx * nx + dvy * ny;
    const double vt = -dvx * ny + dvy * nx - (ri * w[i] + rj * w[j]);
    const double m = mred[q];

    double fn = 0.0, ft = 0.0;
    if (ov > 0.0) {
      const kernels::NormalForce nf = kernels::normal_force(ov, vn, m, fp.normal);
      const double fnc = nf.total();
      const kernels::TangentialResult tr = kernels::tangential_step(xi[q], vt, std::fabs(fnc), m, dt, fp.tangential);
      ft = tr.force;
      fn = fnc;
      t.damp_n -= (fdn[q] + nf.damp) * half_dt * vn;
      t.damp_t -= (fdt[q] + tr.damp) * half_dt * vt;
      t.slip += tr.slip;
      xi[q] = tr.xi;
      fdn[q] = nf.damp;
      fdt[q] = tr.damp;
      fl |= pairflag::contact;
    } else if (fl & pairflag::contact) {
      // the contact opened during this step: its last forces act for the first half
      // step (trapezoid), the spring's remaining energy is released as slip
      t.damp_n -= fdn[q] * half_dt * vn;
      t.damp_t -= fdt[q] * half_dt * vt;
      t.slip += 0.5 * kt * xi[q] * (xi[q] + vt * dt);
      xi[q] = 0.0;
      fdn[q] = 0.0;
      fdt[q] = 0.0;
      fl &= static_cast<std::uint8_t>(~pairflag::contact);
    }
    (void)kn;
    (void)eta_n;

    if constexpr (Capillary) {
      if (fl & pairflag::bridge_allowed) {
        if (!(fl & pairflag::bridge)) {
          if (ov >= 0.0) {  // hysteresis: a bridge forms only when the surfaces touch
            fl |= pairflag::bridge;
            ++t.formed;
          }
        } else if (-ov > pl.s_max[q]) {
          fl &= static_cast<std::uint8_t>(~pairflag::bridge);
          ++t.ruptured;
          t.e_bb += capillary::energy(pl.s_max[q], pl.cap_d[q], fp.cap);
        }
        if (fl & pairflag::bridge) {
          const double s = ov < 0.0 ? -ov * pl.cap_k[q] : 0.0;
          fn -= pl.cap_f0[q] / (1.0 + 1.05 * s + 2.5 * s * s);
        }
      }
    }
    flags[q] = fl;

    // force on i: fn along n, ft along t = (−n_y, n_x)
    const double Fx = fn * nx - ft * ny;
    const double Fy = fn * ny + ft * nx;
    fx[i] += Fx;
    fy[i] += Fy;
    tq[i] -= ri * ft;
    if (j >= blo && j < bhi) {
      fx[j] -= Fx;
      fy[j] -= Fy;
      tq[j] -= rj * ft;
    } else {
      const std::int32_t s = slot[q];
      sc.spill_fx[static_cast<std::size_t>(s)] = -Fx;
      sc.spill_fy[static_cast<std::size_t>(s)] = -Fy;
      sc.spill_tq[static_cast<std::size_t>(s)] = -rj * ft;
    }
    if constexpr (Sample) {
      double lxv = dx, lyv = dy;
      if (p.group[static_cast<std::size_t>(j)] != Group::system) {
        // only the system side of a wall contact: branch to the contact point
        const double arm = ri - 0.5 * ov;
        lxv = arm * nx;
        lyv = arm * ny;
      }
      t.vxx += lxv * Fx;
      t.vxy += lxv * Fy;
      t.vyx += lyv * Fx;
      t.vyy += lyv * Fy;
    }
  }
  // spill slots of pairs skipped this step must read zero
  tot = t;
}

template <bool Periodic, bool Capillary, bool Sample>
StepTotals run_pass(Particles& p, PairList& pl, const Domain& dom, const ForceParams& fp, ForceScratch& sc, int threads) {
  const std::size_t nb = pl.n_blocks();
  std::fill(sc.spill_fx.begin(), sc.spill_fx.end(), 0.0);
  std::fill(sc.spill_fy.begin(), sc.spill_fy.end(), 0.0);
  std::fill(sc.spill_tq.begin(), sc.spill_tq.end(), 0.0);
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (threads > 1 && nb > 1)
  for (std::size_t b = 0; b < nb; ++b) block_loop<Periodic, Capillary, Sample>(p, pl, dom, fp, sc, b, sc.block_totals[b]);
  // spills, gathered per target block in (target, pair) order
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads) if (threads > 1 && nb > 1)
  for (std::size_t b = 0; b < nb; ++b) {
    for (std::int32_t s = pl.spill_block_begin[b]; s < pl.spill_block_begin[b + 1]; ++s) {
      const std::int32_t slot = pl.spill_order[static_cast<std::size_t>(s)];
      const auto k = static_cast<std::size_t>(pl.spill_target[static_cast<std::size_t>(slot)]);
      p.fx[k] += sc.spill_fx[static_cast<std::size_t>(slot)];
      p.fy[k] += sc.spill_fy[static_cast<std::size_t>(slot)];
      p.tq[k] += sc.spill_tq[static_cast<std::size_t>(slot)];
    }
  }
  StepTotals tot;
  for (std::size_t b = 0; b < nb; ++b) tot.add(sc.block_totals[b]);
  return tot;
}

}  // namespace

StepTotals force_pass(Particles& p, PairList& pl, const Domain& dom, const ForceParams& fp, ForceScratch& sc,
                      bool sample, int threads) {
  const std::size_t n = p.size();
  std::fill(p.fx.begin(), p.fx.end(), 0.0);
  std::fill(p.fy.begin(), p.fy.end(), 0.0);
  std::fill(p.tq.begin(), p.tq.end(), 0.0);
  if (fp.gravity != 0.0)
    for (std::size_t k = 0; k < p.n_system; ++k) p.fy[k] = -p.m[k] * fp.gravity;
  (void)n;
  if (sc.block_totals.size() != pl.n_blocks() || sc.spill_fx.size() != static_cast<std::size_t>(pl.n_spill)) sc.resize(pl);
  const bool per = dom.periodic();
  const bool cap = fp.capillary;
  if (per) {
    if (cap) return sample ? run_pass<true, true, true>(p, pl, dom, fp, sc, threads) : run_pass<true, true, false>(p, pl, dom, fp, sc, threads);
    return sample ? run_pass<true, false, true>(p, pl, dom, fp, sc, threads) : run_pass<true, false, false>(p, pl, dom, fp, sc, threads);
  }
  if (cap) return sample ? run_pass<false, true, true>(p, pl, dom, fp, sc, threads) : run_pass<false, true, false>(p, pl, dom, fp, sc, threads);
  return sample ? run_pass<false, false, true>(p, pl, dom, fp, sc, threads) : run_pass<false, false, false>(p, pl, dom, fp, sc, threads);
}

}  // namespace wetdem

#include "diag/profiles.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace wetdem {

namespace {

/// Each map cell that a deposit with weights (wy, ny) along y and (wx, mx) along x reaches
/// (cells [iy × nx + ix]): f(cell, weight), the weight the product of the two.
template <class F>
void for_map_cells(const BinWeight* wy, std::size_t ny, const BinWeight* wx, std::size_t mx, std::size_t nx, F&& f) {
  for (std::size_t e = 0; e < ny; ++e)
    for (std::size_t g = 0; g < mx; ++g)
      f(static_cast<std::size_t>(wy[e].first) * nx + static_cast<std::size_t>(wx[g].first),
        wy[e].second * wx[g].second);
}

}  // namespace

Profiles::Profiles(const ProfileParams& p) : par_(p), kern_(p.kernel, p.width) {}

void Profiles::begin_cycle(const Particles& p, const Domain& dom) {
  State s;
  s.active = true;
  s.periodic = dom.periodic_y;
  if (s.periodic) {
    s.y0 = dom.ylo;
    s.ly = dom.ly();
  } else {
    // the extent of the system disks and the moving walls' disks (not the fixed ones: the
    // shear cell's side columns are taller than any position of its top and bottom walls)
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t k = 0; k < p.size(); ++k) {
      if (k >= p.n_system && p.group[k] == Group::fixed) continue;
      lo = std::min(lo, p.y[k] - 0.5 * p.d[k]);
      hi = std::max(hi, p.y[k] + 0.5 * p.d[k]);
    }
    s.y0 = lo;
    s.ly = hi > lo ? hi - lo : 1.0;
  }
  s.periodic_x = dom.periodic_x;
  if (dom.periodic_x) {
    s.x0 = dom.xlo;
    s.lx = dom.lx();
  } else {
    // the width the system disks fill
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t k = 0; k < p.n_system; ++k) {
      lo = std::min(lo, p.x[k] - 0.5 * p.d[k]);
      hi = std::max(hi, p.x[k] + 0.5 * p.d[k]);
    }
    s.x0 = hi > lo ? lo : 0.0;
    s.lx = hi > lo ? hi - lo : 1.0;
  }
  const auto nb = static_cast<std::size_t>(par_.bins);
  for (auto* v : {&s.e_dn, &s.e_dt, &s.e_sl, &s.e_bb, &s.n_rup, &s.area, &s.mass, &s.mvx, &s.mvy, &s.mvxvy, &s.mvyvy,
                  &s.vir_xy, &s.vir_yy})
    v->assign(nb, 0.0);
  // the fine cells: at most 0.1 d̄ and an eighth of a bin wide
  s.fine_cells = nb * static_cast<std::size_t>(std::max(8.0, std::ceil(s.ly / static_cast<double>(nb) / 0.1)));
  s.fine.assign(kFineFields * s.fine_cells, 0.0);
  if (par_.alpha_bins > 0)
    for (auto* v : {&s.a_dn, &s.a_dt, &s.a_sl, &s.a_bb, &s.a_rup})
      v->assign(static_cast<std::size_t>(2 * par_.alpha_bins) * nb, 0.0);
  if (par_.map) {
    // cells as wide as the bins are tall (about half a d̄ in the default shear cell)
    s.nx = par_.map_bins_x > 0 ? par_.map_bins_x
                               : std::max<std::int64_t>(1, std::llround(s.lx / (s.ly / static_cast<double>(nb))));
    for (auto* v : {&s.m_dn, &s.m_dt, &s.m_sl, &s.m_bb, &s.m_rup, &s.m_area, &s.m_mass, &s.m_mvx, &s.m_mvy})
      v->assign(static_cast<std::size_t>(s.nx) * nb, 0.0);
  }
  // the pairs' deposited marks stay (with what is pending: the passes of the last cycle
  // were deposited at its end, and passes outside cycles are dropped before the next pass)
  s.dep_dn = std::move(st_.dep_dn);
  s.dep_dt = std::move(st_.dep_dt);
  s.dep_sl = std::move(st_.dep_sl);
  s.stale = st_.stale;
  st_ = std::move(s);
}

void Profiles::weights(double y, std::vector<std::pair<std::int32_t, double>>& out) const {
  kern_.weights(y_axis(), y, out);
}

void Profiles::sync(const PairList& pl) {
  State& s = st_;
  if (pl.own_damp_n.size() != pl.size()) {  // the pass keeps no own sums: nothing to deposit
    for (auto* v : {&s.dep_dn, &s.dep_dt, &s.dep_sl}) v->clear();
    return;
  }
  s.dep_dn = pl.own_damp_n;
  s.dep_dt = pl.own_damp_t;
  s.dep_sl = pl.own_slip;
  s.pend_any = false;
  s.stale = false;
}

void Profiles::before_pass(const Particles& p, const PairList& pl, const Domain& dom, bool counting, int alpha_slot) {
  State& s = st_;
  if (!counting) {
    s.stale = true;
    return;
  }
  if (s.stale || s.dep_dn.size() != pl.size()) sync(pl);             // the passes outside cycles are dropped
  if (s.pend_any && alpha_slot != s.pend_slot) deposit(p, pl, dom);  // the sums of the last α slot first
  s.pend_slot = alpha_slot;
}

void Profiles::after_pass(const Particles& p, const PairList& pl, const Domain& dom, const PairRecord& rec,
                          std::int64_t ruptured, bool counting, const std::vector<std::int32_t>* ended) {
  State& s = st_;
  if (!counting) {
    if (ended && s.dep_dn.size() == pl.size())  // their own sums go to zero: so does their mark
      for (const std::int32_t q : *ended) s.dep_dn[q] = s.dep_dt[q] = s.dep_sl[q] = 0.0;
    return;
  }
  s.pend_any = true;
  if (s.dep_dn.size() != pl.size()) return;  // no own sums
  // most passes rupture no bridge; one that does books each at the pair, where it happens
  if (ruptured > 0 && rec.size() == pl.size())
    for (std::size_t q = 0; q < pl.size(); ++q)
      if (rec.event[q] >= PairRecord::kRuptured) deposit_pair(p, pl, dom, q, 0.0, 0.0, 0.0, rec.e_bb(q, pl), 1.0);
  if (!ended) return;
  for (const std::int32_t qi : *ended) {
    const auto q = static_cast<std::size_t>(qi);
    const double dn = pl.own_damp_n[q] - s.dep_dn[q], dt = pl.own_damp_t[q] - s.dep_dt[q],
                 sl = pl.own_slip[q] - s.dep_sl[q];
    s.dep_dn[q] = s.dep_dt[q] = s.dep_sl[q] = 0.0;  // the shares zero the own sums next
    if (dn != 0 || dt != 0 || sl != 0) deposit_pair(p, pl, dom, q, dn, dt, sl, 0.0, 0.0);
  }
}

void Profiles::deposit(const Particles& p, const PairList& pl, const Domain& dom) {
  State& s = st_;
  if (!s.pend_any) return;
  s.pend_any = false;
  if (s.dep_dn.size() != pl.size() || pl.own_damp_n.size() != pl.size()) return;  // not the list of the marks
  const double *on = pl.own_damp_n.data(), *ot = pl.own_damp_t.data(), *os = pl.own_slip.data();
  for (std::size_t q = 0; q < pl.size(); ++q) {
    const double dn = on[q] - s.dep_dn[q], dt = ot[q] - s.dep_dt[q], sl = os[q] - s.dep_sl[q];
    if (dn == 0 && dt == 0 && sl == 0) continue;
    s.dep_dn[q] = on[q];
    s.dep_dt[q] = ot[q];
    s.dep_sl[q] = os[q];
    deposit_pair(p, pl, dom, q, dn, dt, sl, 0.0, 0.0);
  }
}

void Profiles::deposit_pair(const Particles& p, const PairList& pl, const Domain& dom, std::size_t q, double dn,
                            double dt, double sl, double bb, double nr) {
  State& s = st_;
  if (s.fine.empty()) return;  // no cycle
  const KernelAxis ay = y_axis(), ax = x_axis();
  const std::size_t nb = static_cast<std::size_t>(par_.bins), nx = static_cast<std::size_t>(s.nx);
  const bool alpha = s.pend_slot >= 0 && !s.a_dn.empty(), map = !s.m_dn.empty();
  const std::size_t a0 = alpha ? static_cast<std::size_t>(s.pend_slot) * nb : 0;
  const auto i = static_cast<std::size_t>(pl.i[q]), j = static_cast<std::size_t>(pl.j[q]);
  double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j];
  dom.min_image(dx, dy);
  const double r = std::sqrt(dx * dx + dy * dy);
  const double ri = 0.5 * p.d[i], rj = 0.5 * p.d[j];
  // from i towards j (−(dx, dy)/r) by r_i + (r − r_i − r_j)/2
  const double yc = r > 0 ? p.y[i] - dy / r * (ri + 0.5 * (r - ri - rj)) : p.y[i];
  double* fc = s.fine.data() + fine_cell(yc);
  const std::size_t nf = s.fine_cells;
  fc[kFineDn * nf] += dn;
  fc[kFineDt * nf] += dt;
  fc[kFineSl * nf] += sl;
  fc[kFineBb * nf] += bb;
  fc[kFineRup * nf] += nr;
  if (!alpha && !map) return;
  std::size_t nw = 0;
  const BinWeight* wt = ty_.lookup(kern_, ay, yc, nw);
  if (alpha)
    for (std::size_t e = 0; e < nw; ++e) {
      const auto k = a0 + static_cast<std::size_t>(wt[e].first);
      const double w = wt[e].second;
      s.a_dn[k] += w * dn;
      s.a_dt[k] += w * dt;
      s.a_sl[k] += w * sl;
      s.a_bb[k] += w * bb;
      s.a_rup[k] += w * nr;
    }
  if (!map) return;
  const double xc = r > 0 ? p.x[i] - dx / r * (ri + 0.5 * (r - ri - rj)) : p.x[i];
  std::size_t mx = 0;
  const BinWeight* wx = tx_.lookup(kern_, ax, xc, mx);
  for_map_cells(wt, nw, wx, mx, nx, [&](std::size_t c, double w) {
    s.m_dn[c] += w * dn;
    s.m_dt[c] += w * dt;
    s.m_sl[c] += w * sl;
    s.m_bb[c] += w * bb;
    s.m_rup[c] += w * nr;
  });
}

void Profiles::add_sample(const Particles& p, const std::vector<contact::ContactRecord>& contacts) {
  State& s = st_;
  if (s.fine.empty()) return;  // no cycle
  const std::size_t nf = s.fine_cells;
  for (std::size_t k = 0; k < p.n_system; ++k) {
    const double a = 0.25 * std::numbers::pi * p.d[k] * p.d[k], m = p.m[k];
    double* f = s.fine.data() + fine_cell(p.y[k]);
    f[kFineArea * nf] += a;
    f[kFineMass * nf] += m;
    f[kFineMvx * nf] += m * p.vx[k];
    f[kFineMvy * nf] += m * p.vy[k];
    f[kFineMvxvy * nf] += m * p.vx[k] * p.vy[k];
    f[kFineMvyvy * nf] += m * p.vy[k] * p.vy[k];
  }
  for (const contact::ContactRecord& c : contacts) {
    const auto i = static_cast<std::size_t>(c.i), j = static_cast<std::size_t>(c.j);
    const double r = std::sqrt(c.dx * c.dx + c.dy * c.dy);
    if (!(r > 0)) continue;
    const double nx = c.dx / r, ny = c.dy / r;
    // the force on i (contact/pair_eval.hpp): normal (bridge attractive) and tangential along perp(n)
    const double fn = c.fn - c.fcap, fx = fn * nx - c.ft * ny, fy = fn * ny + c.ft * nx;
    const double arm = 0.5 * p.d[i] - 0.5 * c.overlap;  // from the contact point to i's centre
    const bool wall = j >= p.n_system;
    const double lx = wall ? arm * nx : c.dx, ly = wall ? arm * ny : c.dy;
    double* f = s.fine.data() + fine_cell(p.y[i] - arm * ny);
    f[kFineVirXy * nf] += 0.5 * (lx * fy + ly * fx);
    f[kFineVirYy * nf] += ly * fy;
  }
  if (!s.m_area.empty()) add_map_sample(p);
  ++s.n_samples;
}

std::size_t Profiles::fine_cell(double y) const {
  double u = y - st_.y0;
  if (st_.periodic)
    u -= st_.ly * std::floor(u / st_.ly);
  else
    u = std::clamp(u, 0.0, st_.ly);  // outside the range: at its nearest edge
  const double c = u / st_.ly * static_cast<double>(st_.fine_cells);
  return c >= 0.0 && c < static_cast<double>(st_.fine_cells) ? static_cast<std::size_t>(c)
         : c > 0.0                                           ? st_.fine_cells - 1
                                                             : 0;  // u = ly (or rounding past it); a NaN
}

void Profiles::spread() {
  State& s = st_;
  if (s.fine.empty()) return;
  const std::size_t nf = s.fine_cells;
  std::vector<double>* bins[kFineFields] = {&s.e_dn, &s.e_dt, &s.e_sl,  &s.e_bb,  &s.n_rup,  &s.area,  &s.mass,
                                            &s.mvx,  &s.mvy,  &s.mvxvy, &s.mvyvy, &s.vir_xy, &s.vir_yy};
  const KernelAxis ay = y_axis();
  const double h = s.ly / static_cast<double>(nf);
  for (std::size_t c = 0; c < nf; ++c) {
    bool any = false;
    for (std::size_t g = 0; g < kFineFields; ++g) any = any || s.fine[g * nf + c] != 0.0;
    if (!any) continue;
    std::size_t nw = 0;
    const BinWeight* wt = ty_.lookup(kern_, ay, s.y0 + (static_cast<double>(c) + 0.5) * h, nw);
    for (std::size_t g = 0; g < kFineFields; ++g) {
      double& v = s.fine[g * nf + c];
      if (v == 0.0) continue;
      std::vector<double>& out = *bins[g];
      for (std::size_t e = 0; e < nw; ++e) out[static_cast<std::size_t>(wt[e].first)] += wt[e].second * v;
      v = 0.0;
    }
  }
}

void Profiles::add_map_sample(const Particles& p) {
  const KernelAxis ay = y_axis(), ax = x_axis();
  const auto nx = static_cast<std::size_t>(st_.nx);
  for (std::size_t k = 0; k < p.n_system; ++k) {
    const double a = 0.25 * std::numbers::pi * p.d[k] * p.d[k], m = p.m[k];
    std::size_t ny = 0, mx = 0;
    const BinWeight* wy = ty_.lookup(kern_, ay, p.y[k], ny);
    const BinWeight* wx = tx_.lookup(kern_, ax, p.x[k], mx);
    for_map_cells(wy, ny, wx, mx, nx, [&](std::size_t c, double w) {
      st_.m_area[c] += w * a;
      st_.m_mass[c] += w * m;
      st_.m_mvx[c] += w * m * p.vx[k];
      st_.m_mvy[c] += w * m * p.vy[k];
    });
  }
}

/// Height bin b of a row (its edges, centre and area) and its losses, element k of the
/// accumulators: the columns profiles.csv and profiles_alpha.csv share.
template <class Row>
void Profiles::set_bin(Row& r, std::size_t b, double h, const std::vector<double>& dn, const std::vector<double>& dt,
                       const std::vector<double>& sl, const std::vector<double>& bb, const std::vector<double>& rup,
                       std::size_t k) const {
  r.bin = static_cast<std::int64_t>(b);
  r.y_lo = st_.y0 + static_cast<double>(b) * h;
  r.y_hi = st_.y0 + static_cast<double>(b + 1) * h;
  r.y = 0.5 * (r.y_lo + r.y_hi);
  r.area = st_.lx * h;
  r.e_damp_n = dn[k];
  r.e_damp_t = dt[k];
  r.e_slip = sl[k];
  r.e_bb = bb[k];
  r.n_ruptured = rup[k];
}

void Profiles::end_cycle(std::int64_t cycle, Phase phase, std::vector<ProfileRow>& rows) const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const auto nb = static_cast<std::size_t>(par_.bins);
  const double h = st_.ly / static_cast<double>(nb);
  rows.assign(nb, ProfileRow{});
  for (std::size_t b = 0; b < nb; ++b) {
    ProfileRow& r = rows[b];
    r.cycle = cycle;
    r.phase = phase;
    set_bin(r, b, h, st_.e_dn, st_.e_dt, st_.e_sl, st_.e_bb, st_.n_rup, b);
    r.n_samples = st_.n_samples;
    r.phi = st_.n_samples ? st_.area[b] / (static_cast<double>(st_.n_samples) * r.area) : nan;
    r.vx = st_.mass[b] > 0 ? st_.mvx[b] / st_.mass[b] : nan;
    r.vy = st_.mass[b] > 0 ? st_.mvy[b] / st_.mass[b] : nan;
    // the virial and the kinetic part about the bin's mean velocity of the cycle,
    // Σ w m (v − v̄)(v − v̄) = Σ w m v v − (Σ w m v)(Σ w m v) / Σ w m
    const double kxy = st_.mass[b] > 0 ? st_.mvxvy[b] - st_.mvx[b] * st_.mvy[b] / st_.mass[b] : 0.0;
    const double kyy = st_.mass[b] > 0 ? st_.mvyvy[b] - st_.mvy[b] * st_.mvy[b] / st_.mass[b] : 0.0;
    const double norm = st_.n_samples ? static_cast<double>(st_.n_samples) * r.area : nan;
    r.sxy = (st_.vir_xy[b] + kxy) / norm;
    r.syy = (st_.vir_yy[b] + kyy) / norm;
  }
  // dvx/dy: central differences, one-sided in the edge bins (also in a periodic box, where
  // the lab-frame velocity jumps across the sliding boundary)
  for (std::size_t b = 0; b < nb; ++b) {
    if (nb < 2) {
      rows[b].shear_rate = nan;
      continue;
    }
    const std::size_t lo = b == 0 ? 0 : b - 1, hi = b + 1 == nb ? b : b + 1;
    rows[b].shear_rate = (rows[hi].vx - rows[lo].vx) / (static_cast<double>(hi - lo) * h);
  }
}

void Profiles::alpha_rows(std::int64_t cycle, Phase phase, std::vector<ProfileAlphaRow>& rows) const {
  rows.clear();
  if (st_.a_dn.empty()) return;
  const auto nb = static_cast<std::size_t>(par_.bins);
  const double h = st_.ly / static_cast<double>(nb);
  // the edges as alpha_bins.csv computes them (diag/cycle_stats.cpp)
  const double deg = 180.0 / std::numbers::pi, am = par_.alpha_max;
  const int na = static_cast<int>(par_.alpha_bins);
  const double aw = 2.0 * am / na;
  for (int br = 0; br < 2; ++br)
    for (int a = 0; a < na; ++a)
      for (std::size_t b = 0; b < nb; ++b) {
        const std::size_t k = static_cast<std::size_t>(br * na + a) * nb + b;
        ProfileAlphaRow r;
        r.cycle = cycle;
        r.phase = phase;
        r.branch = br == 0 ? "up" : "down";
        r.alpha_bin = a;
        r.alpha_lo = (-am + a * aw) * deg;
        r.alpha_hi = (-am + (a + 1) * aw) * deg;
        set_bin(r, b, h, st_.a_dn, st_.a_dt, st_.a_sl, st_.a_bb, st_.a_rup, k);
        rows.push_back(std::move(r));
      }
}

void Profiles::map(std::int64_t cycle, Phase phase, ProfileMap& m) const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  m = ProfileMap{};
  m.cycle = cycle;
  m.phase = phase;
  m.nx = st_.nx;
  m.ny = par_.bins;
  m.n_samples = st_.n_samples;
  m.x0 = st_.x0;
  m.y0 = st_.y0;
  m.dx = st_.lx / static_cast<double>(std::max<std::int64_t>(1, st_.nx));
  m.dy = st_.ly / static_cast<double>(par_.bins);
  m.e_damp_n = st_.m_dn;
  m.e_damp_t = st_.m_dt;
  m.e_slip = st_.m_sl;
  m.e_bb = st_.m_bb;
  m.n_ruptured = st_.m_rup;
  const std::size_t n = st_.m_area.size();
  m.phi.resize(n);
  m.vx.resize(n);
  m.vy.resize(n);
  const double cell = m.dx * m.dy;
  for (std::size_t c = 0; c < n; ++c) {
    m.phi[c] = st_.n_samples ? st_.m_area[c] / (static_cast<double>(st_.n_samples) * cell) : nan;
    m.vx[c] = st_.m_mass[c] > 0 ? st_.m_mvx[c] / st_.m_mass[c] : nan;
    m.vy[c] = st_.m_mass[c] > 0 ? st_.m_mvy[c] / st_.m_mass[c] : nan;
  }
}

}  // namespace wetdem

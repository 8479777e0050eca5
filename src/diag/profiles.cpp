#include "diag/profiles.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

namespace wetdem {

namespace {
/// Half the kernel's support: 3σ (Gaussian) or the box's half width.
double support(const ProfileParams& p) {
  return p.kernel == ProfileKernel::gaussian ? 3.0 * p.width : p.width;
}
}  // namespace

Profiles::Profiles(const ProfileParams& p) : par_(p) {
  w_.reserve(static_cast<std::size_t>(par_.bins) + 2);
  // the Gaussian's integral at kCdfPoints + 1 points over [−3σ, 3σ], interpolated linearly
  // (a density constant on each interval): a table look-up per bin edge instead of erf
  if (par_.kernel == ProfileKernel::gaussian) {
    const double s = support(par_), inv = 1.0 / (par_.width * std::numbers::sqrt2);
    cdf_.resize(kCdfPoints + 1);
    for (std::size_t i = 0; i <= kCdfPoints; ++i)
      cdf_[i] = 0.5 * std::erf((-s + 2.0 * s * static_cast<double>(i) / static_cast<double>(kCdfPoints)) * inv);
  }
}

double Profiles::cdf(double t) const {
  const double s = support(par_);
  t = std::clamp(t, -s, s);
  if (par_.kernel == ProfileKernel::box) return 0.5 * t / s;
  const double x = (t + s) / (2.0 * s) * static_cast<double>(kCdfPoints);
  const std::size_t i = std::min(static_cast<std::size_t>(x), kCdfPoints - 1);
  const double f = x - static_cast<double>(i);
  return cdf_[i] + f * (cdf_[i + 1] - cdf_[i]);
}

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
  if (dom.periodic_x) {
    s.lx = dom.lx();
  } else {
    // the width the system disks fill
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (std::size_t k = 0; k < p.n_system; ++k) {
      lo = std::min(lo, p.x[k] - 0.5 * p.d[k]);
      hi = std::max(hi, p.x[k] + 0.5 * p.d[k]);
    }
    s.lx = hi > lo ? hi - lo : 1.0;
  }
  const auto nb = static_cast<std::size_t>(par_.bins);
  for (auto* v : {&s.e_dn, &s.e_dt, &s.e_sl, &s.e_bb, &s.n_rup, &s.area, &s.mass, &s.mvx, &s.mvy, &s.mvxvy, &s.mvyvy,
                  &s.vir_xy, &s.vir_yy})
    v->assign(nb, 0.0);
  st_ = std::move(s);
}

void Profiles::weights(double y, std::vector<std::pair<std::int32_t, double>>& out) const {
  out.clear();
  const std::int64_t nb = par_.bins;
  const double h = st_.ly / static_cast<double>(nb), s = support(par_);
  double u = y - st_.y0;
  std::int64_t k0 = 0, k1 = 0;
  if (st_.periodic) {
    u -= st_.ly * std::floor(u / st_.ly);
    k0 = static_cast<std::int64_t>(std::floor((u - s) / h));
    k1 = static_cast<std::int64_t>(std::floor((u + s) / h));
  } else {
    u = std::clamp(u, 0.0, st_.ly);  // outside the range: at its nearest edge
    k0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor((u - s) / h)));
    k1 = std::min<std::int64_t>(nb - 1, static_cast<std::int64_t>(std::floor((u + s) / h)));
  }
  double sum = 0, lo = cdf(static_cast<double>(k0) * h - u);
  for (std::int64_t k = k0; k <= k1; ++k) {
    const double hi = cdf(static_cast<double>(k + 1) * h - u), w = hi - lo;
    lo = hi;
    if (!(w > 0)) continue;
    std::int64_t b = k;  // the periodic image's bin (k lies within one box of the range)
    while (b < 0) b += nb;
    while (b >= nb) b -= nb;
    out.emplace_back(static_cast<std::int32_t>(b), w);
    sum += w;
  }
  if (!(sum > 0)) {  // cannot happen for a finite y (the kernel has mass on either side); NaN: the nearest bin
    out.assign(1, {static_cast<std::int32_t>(
                       std::clamp<std::int64_t>(std::isfinite(u) ? static_cast<std::int64_t>(u / h) : 0, 0, nb - 1)),
                   1.0});
    return;
  }
  const double inv = 1.0 / sum;
  for (auto& [b, w] : out) w *= inv;
}

const std::pair<std::int32_t, double>* Profiles::lookup(double y, std::size_t& n) {
  const std::int64_t cells = par_.bins * kSub;
  const double delta = st_.ly / static_cast<double>(cells);
  if (tab_ly_ != st_.ly || tab_y0_ != st_.y0 || tab_periodic_ != st_.periodic) {
    tab_begin_.assign(static_cast<std::size_t>(cells) + 1, 0);
    tab_.clear();
    for (std::int64_t c = 0; c < cells; ++c) {
      weights(st_.y0 + (static_cast<double>(c) + 0.5) * delta, w_);
      tab_.insert(tab_.end(), w_.begin(), w_.end());
      tab_begin_[static_cast<std::size_t>(c) + 1] = tab_.size();
    }
    tab_y0_ = st_.y0;
    tab_ly_ = st_.ly;
    tab_periodic_ = st_.periodic;
  }
  double u = y - st_.y0;
  if (st_.periodic)
    u -= st_.ly * std::floor(u / st_.ly);
  else
    u = std::clamp(u, 0.0, st_.ly);  // outside the range: at its nearest edge
  const auto c = static_cast<std::size_t>(
      std::clamp<std::int64_t>(std::isfinite(u) ? static_cast<std::int64_t>(u / delta) : 0, 0, cells - 1));
  n = tab_begin_[c + 1] - tab_begin_[c];
  return tab_.data() + tab_begin_[c];
}

void Profiles::add_losses(const Particles& p, const PairList& pl, const Domain& dom, const PairRecord& rec) {
  if (rec.damp_n.size() != pl.size()) return;  // nothing recorded (no pass since the last rebuild)
  for (std::size_t q = 0; q < pl.size(); ++q) {
    const double dn = rec.damp_n[q], dt = rec.damp_t[q], sl = rec.slip[q], bb = rec.e_bb[q];
    const bool ruptured = (static_cast<int>(rec.event[q]) >> 1) & 1;
    if (dn == 0 && dt == 0 && sl == 0 && bb == 0 && !ruptured) continue;
    const auto i = static_cast<std::size_t>(pl.i[q]), j = static_cast<std::size_t>(pl.j[q]);
    double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j];
    dom.min_image(dx, dy);
    const double r = std::sqrt(dx * dx + dy * dy);
    const double ri = 0.5 * p.d[i], rj = 0.5 * p.d[j];
    // from i towards j (−(dx, dy)/r) by r_i + (r − r_i − r_j)/2
    const double yc = r > 0 ? p.y[i] - dy / r * (ri + 0.5 * (r - ri - rj)) : p.y[i];
    std::size_t nw = 0;
    const auto* wt = lookup(yc, nw);
    for (std::size_t e = 0; e < nw; ++e) {
      const auto k = static_cast<std::size_t>(wt[e].first);
      const double w = wt[e].second;
      st_.e_dn[k] += w * dn;
      st_.e_dt[k] += w * dt;
      st_.e_sl[k] += w * sl;
      st_.e_bb[k] += w * bb;
      if (ruptured) st_.n_rup[k] += w;
    }
  }
}

void Profiles::add_sample(const Particles& p, const std::vector<contact::ContactRecord>& contacts) {
  for (std::size_t k = 0; k < p.n_system; ++k) {
    const double a = 0.25 * std::numbers::pi * p.d[k] * p.d[k], m = p.m[k];
    std::size_t nw = 0;
    const auto* wt = lookup(p.y[k], nw);
    for (std::size_t e = 0; e < nw; ++e) {
      const auto n = static_cast<std::size_t>(wt[e].first);
      const double w = wt[e].second;
      st_.area[n] += w * a;
      st_.mass[n] += w * m;
      st_.mvx[n] += w * m * p.vx[k];
      st_.mvy[n] += w * m * p.vy[k];
      st_.mvxvy[n] += w * m * p.vx[k] * p.vy[k];
      st_.mvyvy[n] += w * m * p.vy[k] * p.vy[k];
    }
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
    std::size_t nw = 0;
    const auto* wt = lookup(p.y[i] - arm * ny, nw);
    for (std::size_t e = 0; e < nw; ++e) {
      const auto n = static_cast<std::size_t>(wt[e].first);
      const double w = wt[e].second;
      st_.vir_xy[n] += w * 0.5 * (lx * fy + ly * fx);
      st_.vir_yy[n] += w * ly * fy;
    }
  }
  ++st_.n_samples;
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
    r.bin = static_cast<std::int64_t>(b);
    r.y_lo = st_.y0 + static_cast<double>(b) * h;
    r.y_hi = st_.y0 + static_cast<double>(b + 1) * h;
    r.y = 0.5 * (r.y_lo + r.y_hi);
    r.area = st_.lx * h;
    r.e_damp_n = st_.e_dn[b];
    r.e_damp_t = st_.e_dt[b];
    r.e_slip = st_.e_sl[b];
    r.e_bb = st_.e_bb[b];
    r.n_ruptured = st_.n_rup[b];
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

}  // namespace wetdem

#include "diag/cycle_stats.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "io/files.hpp"

namespace wetdem {

void CycleStats::configure(int nbins, double alpha_max_rad, double ec_ref) {
  nbins_ = nbins;
  alpha_m_ = alpha_max_rad;
  ec_ref_ = ec_ref;
  bins_.assign(static_cast<std::size_t>(2 * nbins_), Acc{});
}

int CycleStats::bin_of(double alpha) const {
  if (alpha_m_ <= 0) return 0;
  const int b = static_cast<int>(std::floor((alpha + alpha_m_) / (2.0 * alpha_m_) * nbins_));
  return std::clamp(b, 0, nbins_ - 1);
}

void CycleStats::begin_cycle(std::int64_t cycle, Phase phase, std::int64_t step, const Stored& s) {
  st_ = State{};
  st_.active = true;
  st_.cycle = cycle;
  st_.phase = phase;
  st_.start_step = step;
  st_.start = s;
  st_.nb_last = s.n_bridges;
  std::fill(bins_.begin(), bins_.end(), Acc{});
}

void CycleStats::add_step(const StepTotals& t, double ew, double alpha, bool rising) {
  st_.e_w += ew;
  st_.e_bb += t.e_bb;
  st_.e_bf += t.e_bf;
  st_.damp_n += t.damp_n;
  st_.damp_t += t.damp_t;
  st_.slip += t.slip;
  st_.formed += t.formed;
  st_.ruptured += t.ruptured;
  Acc& a = bins_[static_cast<std::size_t>((rising ? 0 : 1) * nbins_ + bin_of(alpha))];
  a.e_bb += t.e_bb;
  a.e_w += ew;
  a.e_l_direct += t.damp_n + t.damp_t + t.slip;
  a.n_ruptured += t.ruptured;
  a.n_formed += t.formed;
  ++a.steps;
}

void CycleStats::add_sample(const Sample& s, double alpha, bool rising) {
  st_.sum.p1 += s.p1;
  st_.sum.p2 += s.p2;
  st_.sum.p_cf += s.p_cf;
  st_.sum.p_stress += s.p_stress;
  st_.sum.sxx += s.sxx;
  st_.sum.sxy += s.sxy;
  st_.sum.syy += s.syy;
  st_.sum.gap += s.gap;
  st_.nc_sum += static_cast<double>(s.n_contacts);
  st_.nb_sum += static_cast<double>(s.n_bridges);
  st_.nb_drops += std::max<std::int64_t>(0, st_.nb_last - s.n_bridges);
  st_.nb_last = s.n_bridges;
  ++st_.n_samples;
  Acc& a = bins_[static_cast<std::size_t>((rising ? 0 : 1) * nbins_ + bin_of(alpha))];
  a.pcf_sum += s.p_cf;
  ++a.n_samples;
}

void CycleStats::add_d2min(double mean, double alpha, bool rising) {
  if (!std::isfinite(mean)) return;
  st_.d2_sum += mean;
  ++st_.d2_n;
  Acc& a = bins_[static_cast<std::size_t>((rising ? 0 : 1) * nbins_ + bin_of(alpha))];
  a.d2_sum += mean;
  ++a.d2_n;
}

CycleRow CycleStats::end_cycle(std::int64_t step, const Stored& s, std::vector<BinRow>& rows) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  CycleRow r;
  r.cycle = st_.cycle;
  r.phase = st_.phase;
  r.start_step = st_.start_step;
  r.end_step = step;
  const double ns = static_cast<double>(st_.n_samples);
  auto mean = [&](double v) { return st_.n_samples ? v / ns : nan; };
  r.p1 = mean(st_.sum.p1);
  r.p2 = mean(st_.sum.p2);
  r.p_cf = mean(st_.sum.p_cf);
  r.p_stress = mean(st_.sum.p_stress);
  r.sxx = mean(st_.sum.sxx);
  r.sxy = mean(st_.sum.sxy);
  r.syy = mean(st_.sum.syy);
  r.gap = mean(st_.sum.gap);
  r.mean_contacts = mean(st_.nc_sum);
  r.mean_bridges = mean(st_.nb_sum);
  r.e_w = st_.e_w;
  r.de_kin = s.e_kin() - st_.start.e_kin();
  r.de_kin_rot = s.e_kin_rot - st_.start.e_kin_rot;
  r.de_el_n = s.e_el_n - st_.start.e_el_n;
  r.de_el_t = s.e_el_t - st_.start.e_el_t;
  r.de_el = s.e_el() - st_.start.e_el();
  r.de_cap = s.e_capillary() - st_.start.e_capillary();
  r.de_grav = s.e_grav - st_.start.e_grav;
  r.e_bb = st_.e_bb;
  r.e_damp_n = st_.damp_n;
  r.e_damp_t = st_.damp_t;
  r.e_slip = st_.slip;
  r.e_bf = st_.e_bf;
  r.e_l_paper = r.e_w - r.de_kin - r.de_el - r.de_cap - r.de_grav - r.e_bb;
  r.e_l_balance = r.e_l_paper + r.e_bf;
  r.e_l_direct = st_.damp_n + st_.damp_t + st_.slip;
  r.e_diss = r.e_l_balance + r.e_bb;
  r.residual = r.e_l_balance - r.e_l_direct;
  r.n_formed = st_.formed;
  r.n_ruptured = st_.ruptured;
  r.d2min_mean = st_.d2_n ? st_.d2_sum / static_cast<double>(st_.d2_n) : nan;
  // the end of the cycle is the last point (0 more when it was a sample)
  r.e_bb_count = ec_ref_ * static_cast<double>(st_.nb_drops + std::max<std::int64_t>(0, st_.nb_last - s.n_bridges));

  rows.clear();
  const double deg = 180.0 / std::numbers::pi;
  const double w = 2.0 * alpha_m_ / nbins_;
  for (int b = 0; b < nbins_; ++b) {
    Acc all;
    for (int br = 0; br < 3; ++br) {
      Acc a;
      if (br < 2) {
        a = bins_[static_cast<std::size_t>(br * nbins_ + b)];
        all.e_bb += a.e_bb;
        all.e_w += a.e_w;
        all.e_l_direct += a.e_l_direct;
        all.n_ruptured += a.n_ruptured;
        all.n_formed += a.n_formed;
        all.steps += a.steps;
        all.d2_sum += a.d2_sum;
        all.d2_n += a.d2_n;
        all.pcf_sum += a.pcf_sum;
        all.n_samples += a.n_samples;
      } else {
        a = all;
      }
      BinRow row;
      row.cycle = st_.cycle;
      row.phase = st_.phase;
      row.branch = br == 0 ? "up" : (br == 1 ? "down" : "all");
      row.bin = b;
      row.alpha_lo = (-alpha_m_ + b * w) * deg;
      row.alpha_hi = (-alpha_m_ + (b + 1) * w) * deg;
      row.e_bb = a.e_bb;
      row.e_w = a.e_w;
      row.e_l_direct = a.e_l_direct;
      row.n_ruptured = a.n_ruptured;
      row.n_formed = a.n_formed;
      row.steps = a.steps;
      row.d2min_n = a.d2_n;
      row.d2min_mean = a.d2_n ? a.d2_sum / static_cast<double>(a.d2_n) : nan;
      row.n_samples = a.n_samples;
      row.p_cf = a.n_samples ? a.pcf_sum / static_cast<double>(a.n_samples) : nan;
      rows.push_back(row);
    }
  }
  st_.active = false;
  return r;
}

}  // namespace wetdem

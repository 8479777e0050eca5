#include "diag/dissipation.hpp"

#include <algorithm>

#include "neighbor/pair_flags.hpp"

namespace wetdem {

void LossShares::enable(std::size_t n_ids, PairList& pl) {
  on = true;
  flushed.assign(kChannels * n_ids, 0.0);
  pl.own_losses = true;
  for (auto* v : own_loss_arrays(pl)) v->assign(pl.size(), 0.0);
}

void LossShares::reset(PairList& pl) {
  std::fill(flushed.begin(), flushed.end(), 0.0);
  pl.own_losses = on;
  for (auto* v : own_loss_arrays(pl)) v->assign(on ? pl.size() : 0, 0.0);
}

void LossShares::settle(const Particles& p, PairList& pl) {
  PairRecord none;  // no loss in any pair: only the flush of those that interact no more
  none.damp_n.assign(pl.size(), 0.0);
  none.damp_t = none.slip = none.e_bb = none.damp_n;
  add(none, p, pl);
}

void LossShares::add(const PairRecord& rec, const Particles& p, PairList& pl) {
  const std::size_t np = pl.size();
  const std::uint8_t* flags = pl.flags.data();
  const double *ln = rec.damp_n.data(), *lt = rec.damp_t.data(), *ls = rec.slip.data(), *lb = rec.e_bb.data();
  double *on_ = pl.own_damp_n.data(), *ot = pl.own_damp_t.data(), *os = pl.own_slip.data();
  for (std::size_t q = 0; q < np; ++q) {
    const double n = on_[q] + ln[q], t = ot[q] + lt[q], s = os[q] + ls[q];
    const bool live = (flags[q] & (pairflag::contact | pairflag::bridge)) != 0;
    // a pair that interacts no more hands half of its own losses and of its rupture energy
    // to each of its particles (rare: the branch is predicted)
    if (!live && (n != 0.0 || t != 0.0 || s != 0.0 || lb[q] != 0.0)) [[unlikely]] {
      const double h[kChannels] = {0.5 * n, 0.5 * t, 0.5 * s, 0.5 * lb[q]};
      for (const std::int32_t k : {pl.i[q], pl.j[q]}) {
        double* f = flushed.data() + kChannels * static_cast<std::size_t>(p.id[static_cast<std::size_t>(k)]);
        for (std::size_t c = 0; c < kChannels; ++c) f[c] += h[c];
      }
    }
    on_[q] = live ? n : 0.0;
    ot[q] = live ? t : 0.0;
    os[q] = live ? s : 0.0;
  }
}

std::vector<double> LossShares::share_now(const Particles& p, const PairList& pl) const {
  std::vector<double> s = flushed;
  if (!pl.own_losses) return s;
  for (std::size_t q = 0; q < pl.size(); ++q) {
    const double h[kOwnChannels] = {0.5 * pl.own_damp_n[q], 0.5 * pl.own_damp_t[q], 0.5 * pl.own_slip[q]};
    for (const std::int32_t k : {pl.i[q], pl.j[q]}) {
      double* f = s.data() + kChannels * static_cast<std::size_t>(p.id[static_cast<std::size_t>(k)]);
      for (std::size_t c = 0; c < kOwnChannels; ++c) f[c] += h[c];
    }
  }
  return s;
}

double total_share(const std::vector<double>& shares, std::size_t c) {
  double s = 0.0;
  for (std::size_t k = c; k < shares.size(); k += LossShares::kChannels) s += shares[k];
  return s;
}

}  // namespace wetdem

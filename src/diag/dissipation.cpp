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

void LossShares::flush(std::size_t q, double e_bb, const Particles& p, PairList& pl) {
  const double h[kChannels] = {0.5 * pl.own_damp_n[q], 0.5 * pl.own_damp_t[q], 0.5 * pl.own_slip[q], 0.5 * e_bb};
  for (const std::int32_t k : {pl.i[q], pl.j[q]}) {
    double* f = flushed.data() + kChannels * static_cast<std::size_t>(p.id[static_cast<std::size_t>(k)]);
    for (std::size_t c = 0; c < kChannels; ++c) f[c] += h[c];
  }
  pl.own_damp_n[q] = pl.own_damp_t[q] = pl.own_slip[q] = 0.0;
}

void LossShares::settle(const Particles& p, PairList& pl) {
  const std::uint8_t* flags = pl.flags.data();
  for (std::size_t q = 0; q < pl.size(); ++q) {
    const bool live = (flags[q] & (pairflag::contact | pairflag::bridge)) != 0;
    if (!live && (pl.own_damp_n[q] != 0.0 || pl.own_damp_t[q] != 0.0 || pl.own_slip[q] != 0.0)) flush(q, 0.0, p, pl);
  }
}

void LossShares::add(const PairRecord& rec, const Particles& p, PairList& pl) {
  // the pass has added its losses to the pairs' own sums (ForceParams::own_losses) and
  // marked the pairs that interact no more with something to hand on (rare)
  const double* ev = rec.event.data();
  for (std::size_t q = 0; q < rec.size(); ++q) {
    if (ev[q] >= PairRecord::kFlush) [[unlikely]] {
      const bool ruptured = ev[q] - PairRecord::kFlush >= PairRecord::kRuptured;
      flush(q, ruptured ? pl.ec_smax[q] : 0.0, p, pl);
    }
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

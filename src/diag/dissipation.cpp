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
  ended_.clear();
  for (auto* v : own_loss_arrays(pl)) v->assign(pl.own_losses ? pl.size() : 0, 0.0);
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
  constexpr std::uint8_t live = pairflag::contact | pairflag::bridge;
  for (std::size_t q = 0; q < pl.size(); ++q)
    if (!(pl.flags[q] & live) && (pl.own_damp_n[q] != 0.0 || pl.own_damp_t[q] != 0.0 || pl.own_slip[q] != 0.0))
      flush(q, 0.0, p, pl);
}

void LossShares::mark(const PairList& pl) {
  start_flags.assign(pl.flags.begin(), pl.flags.end());
}

void LossShares::find_ended(const PairList& pl) {
  // a pair that interacted at the pass's start (mark) and interacts no more hands its own
  // sums and its rupture energy to its particles. One that interacted at neither has no
  // loss in the pass: the dashpots and slip act in contact, a rupture ends a bridge. The
  // pairs are scanned in blocks, a byte test per pair; the rare block with an end is
  // walked again pair by pair, in pair order.
  ended_.clear();
  const std::size_t np = pl.size();
  if (start_flags.size() != np) return;  // no marked pass
  constexpr std::uint8_t live = pairflag::contact | pairflag::bridge;
  constexpr std::size_t kBlock = 64;
  const std::uint8_t *f0 = start_flags.data(), *f1 = pl.flags.data();
  for (std::size_t b = 0; b < np; b += kBlock) {
    const std::size_t e = std::min(np, b + kBlock);
    std::uint8_t ended = 0;
    for (std::size_t q = b; q < e; ++q) ended |= static_cast<std::uint8_t>(f0[q] & live & ~((f1[q] & live) ? 0xff : 0));
    if (!ended) [[likely]]
      continue;
    for (std::size_t q = b; q < e; ++q)
      if ((f0[q] & live) && !(f1[q] & live)) ended_.push_back(static_cast<std::int32_t>(q));
  }
}

void LossShares::hand_out(const PairRecord& rec, const Particles& p, PairList& pl) {
  const bool events = rec.size() == pl.size();
  for (const std::int32_t q : ended_) {
    const auto k = static_cast<std::size_t>(q);
    flush(k, events ? rec.e_bb(k, pl) : 0.0, p, pl);
  }
  ended_.clear();
}

std::vector<double> LossShares::share_now(const Particles& p, const PairList& pl) const {
  std::vector<double> s = flushed;
  if (!on || !pl.own_losses) return s;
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

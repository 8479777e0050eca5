#pragma once
// output.dissipation: each particle's share of every loss, and each contact's own losses.
//
// After every force pass whose losses the ledger books (Simulation::step; not the pass of
// the initial forces, whose losses the ledger does not book either), each listed pair's
// losses of that pass (ForceParams::record_losses: exactly the terms the pass's StepTotals
// sum) are split equally between its two particles, per channel:
//
//   d_damp_n  normal dashpot        (Ledger::damp_n)
//   d_damp_t  tangential dashpot    (Ledger::damp_t)
//   d_slip    Coulomb slip, with the spring's turn terms (Ledger::slip)
//   d_bb      bridge rupture E_c(S_max) (Ledger::e_bb)
//
// so that the shares of all particles (walls included) sum to the ledger's channel. The
// energy brought by bridges formed apart (Ledger::e_bf, capillary.formation = "distance")
// is a gain, not a loss: it has no share.
//
// How, cheaply and deterministically: the force pass adds each pair's losses of the first
// three channels to the pair's own sums while it interacts (ForceParams::record_losses,
// PairList::own_*, carried at rebuilds with the history: the contact table's "losses since
// it formed"); in the pass after which it interacts no more (neither touching nor bridged)
// half of those sums, and half of its rupture energy (its ec_smax when the pass's event
// says so), go to each of its two particles (`flushed`, by the particles' stable ids, so
// the spatial sort needs no permutation) and its own sums go back to zero. Which pairs
// stopped is read from the flags at the pass's start (mark) and after it (find_ended);
// they are handed out by hand_out, so that another reader of the own sums (the profiles)
// can take them first. A particle's share is its flushed part plus half the own sums of its
// current pairs (share_now). One serial pass in pair order per step: the same bytes on any
// number of threads; everything is a function of the checkpointed state (flushed, own_*),
// so a resumed run has the bytes of one that never stopped. These arrays of the pair list
// are the only state this module writes besides its own.
#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "contact/force_pass.hpp"
#include "neighbor/pair_list.hpp"
#include "state/particles.hpp"

namespace wetdem {

struct LossShares {
  static constexpr std::size_t kChannels = 4;
  static constexpr std::size_t kOwnChannels = 3;  ///< the pairs' own losses: all but the rupture
  /// The channels' column names (final_state.csv, snapshots, Python), in this order.
  static constexpr std::array<const char*, kChannels> kNames = {"d_damp_n", "d_damp_t", "d_slip", "d_bb"};
  bool on = false;
  /// flushed[kChannels id + c]: what particle id has received of channel c from pairs that
  /// stopped interacting, since the run's start.
  std::vector<double> flushed;
  /// PairList::flags at the start of the booked pass (mark): which pairs stop interacting in it.
  std::vector<std::uint8_t> start_flags;

  std::size_t n_ids() const { return flushed.size() / kChannels; }
  /// Switch on for particles with ids below `n_ids`, and make `pl` keep its pairs' own
  /// losses (zero).
  void enable(std::size_t n_ids, PairList& pl);
  /// Everything back to zero (a new run from another run's state), the pairs' own losses too
  /// (kept, zero, while PairList::own_losses).
  void reset(PairList& pl);
  /// Before a pass the ledger books (after any rebuild): note which pairs interact at its start.
  void mark(const PairList& pl);
  /// After that pass (its list marked): the pairs that interacted at its start and interact
  /// no more, in pair order (ended()).
  void find_ended(const PairList& pl);
  const std::vector<std::int32_t>& ended() const { return ended_; }
  /// Book that pass: the ended pairs' own sums and rupture energies (`rec`, indexed like
  /// `pl`) go to their particles, and their own sums back to zero.
  void hand_out(const PairRecord& rec, const Particles& p, PairList& pl);
  /// Hand the own losses of the pairs that interact no more to their particles (after a
  /// pass that the ledger does not book changed the flags: Simulation::state_changed).
  void settle(const Particles& p, PairList& pl);
  /// Every particle's share now, [kChannels id + c]: flushed + half the own losses of its
  /// current pairs.
  std::vector<double> share_now(const Particles& p, const PairList& pl) const;

 private:
  /// Pair q's own sums and `e_bb`, half to each of its particles; its own sums back to zero.
  void flush(std::size_t q, double e_bb, const Particles& p, PairList& pl);
  std::vector<std::int32_t> ended_;  ///< find_ended: the pairs hand_out hands out
};

/// Σ over all particles of channel c of `shares` (share_now's layout), in id order.
double total_share(const std::vector<double>& shares, std::size_t c);

}  // namespace wetdem

#pragma once
// Profiles across the cell's height, per cycle (output.profiles; docs/dissipation.md
// "Fields"): the losses of each channel and the bridge ruptures, deposited where they
// happened (each pair's contact point), and the sampled packing fraction and mass-weighted
// velocity, coarse-grained over equal bins in y with a kernel whose weights for one
// deposit sum to one, so that each loss profile summed over the bins is its channel's
// total of the cycle (cycles.csv) to rounding. The bins span a y range fixed at the
// cycle's start: the extent of all disks (walls included), or the periodic box height.
// Optionally also the loss profiles per α bin of the wall's cycle (profiles.alpha) and
// x × y maps of the losses, ruptures, packing fraction and velocity (profiles.map), with
// the same kernel along x. In a scenario without cycles the "cycles" are windows of
// profiles.every steps (the simulation decides). Reads state only; the accumulators are
// state between cycle boundaries (checkpointed).
//
// What keeps it cheap (output.profiles costs at most some 15 % of a step):
// - the losses are not spread pair by pair every step: the force pass adds each pair's
//   losses to the pair's own sums (PairList::own_*, ForceParams::record_losses), and what
//   those sums gained since the pair's last deposit (own − State::dep_*) is deposited at
//   its contact point of the moment (deposit) before the pair list changes (every
//   neighbour rebuild), when the α slot changes and when the cycle ends; a pair whose own
//   sums the shares are about to hand out (output.dissipation) is deposited then. Between
//   rebuilds no particle moves more than half the Verlet skin, so a deposit lies within
//   one skin (0.3 d̄ by default) of where each of its losses happened. A rupture is
//   deposited in the pass that books it, where it happens;
// - a deposit or a sample adds to the fine cells of the height (State::fine: at most
//   0.1 d̄ and 1/8 of a bin wide), and the kernel spreads each fine cell, as a deposit at
//   its centre, into the bins once, at the cycle's end (spread). The maps and α rows are
//   spread at each deposit.
// The sums of a cycle are all in its rows, so the totals are exact.
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "contact/contact_table.hpp"
#include "contact/force_pass.hpp"
#include "diag/coarse_kernel.hpp"
#include "diag/phase.hpp"
#include "neighbor/domain.hpp"
#include "neighbor/pair_list.hpp"
#include "state/particles.hpp"

namespace wetdem {

/// The keys profiles.bins, profiles.kernel, profiles.width (in d̄: the Gaussian's σ,
/// truncated at 3σ, or the box's half width), profiles.alpha, profiles.map, profiles.map_bins_x.
struct ProfileParams {
  std::int64_t bins = 24;
  ProfileKernel kernel = ProfileKernel::gaussian;
  double width = 0.5;
  std::int64_t alpha_bins = 0;  ///< profiles.alpha: the α bins of analysis.alpha_bins (0: off)
  double alpha_max = 0;         ///< the wall's amplitude α_m (rad), for the bins' edges
  bool map = false;             ///< profiles.map
  std::int64_t map_bins_x = 0;  ///< 0: cells as wide as the height bins are tall
};

/// One row of profiles.csv: one bin of one cycle. Energies are the bin's share of the
/// cycle's channel total (sum over the bins: the total); divide by `area` for a density.
struct ProfileRow {
  std::int64_t cycle = 0;
  Phase phase = Phase::compress;
  std::int64_t bin = 0;
  double y_lo = 0, y_hi = 0, y = 0, area = 0;
  double e_damp_n = 0, e_damp_t = 0, e_slip = 0, e_bb = 0, n_ruptured = 0;
  double phi = 0, vx = 0, vy = 0, shear_rate = 0, sxy = 0, syy = 0;
  std::int64_t n_samples = 0;
};

/// One row of profiles_alpha.csv: one height bin of one α bin (branch up or down) of one
/// cycle; Σ over the height bins = alpha_bins.csv's row of that branch and α bin.
struct ProfileAlphaRow {
  std::int64_t cycle = 0;
  Phase phase = Phase::compress;
  std::string branch;  ///< "up" or "down"
  std::int64_t alpha_bin = 0;
  double alpha_lo = 0, alpha_hi = 0;  ///< degrees
  std::int64_t bin = 0;
  double y_lo = 0, y_hi = 0, y = 0, area = 0;
  double e_damp_n = 0, e_damp_t = 0, e_slip = 0, e_bb = 0, n_ruptured = 0;
};

/// The x × y map of one cycle (profiles.map): cell (ix, iy) at [iy * nx + ix], x fastest.
struct ProfileMap {
  std::int64_t cycle = 0;
  Phase phase = Phase::compress;
  std::int64_t nx = 0, ny = 0, n_samples = 0;
  double x0 = 0, y0 = 0, dx = 0, dy = 0;
  std::vector<double> e_damp_n, e_damp_t, e_slip, e_bb, n_ruptured;  ///< the cell's share of the total
  std::vector<double> phi, vx, vy;                                   ///< sample means (NaN: no mass)
};

class Profiles {
 public:
  explicit Profiles(const ProfileParams& p = {});
  /// A cycle begins: fix the bins from the particles and the domain now, clear the sums.
  void begin_cycle(const Particles& p, const Domain& dom);
  /// Before a force pass (after any rebuild) whose losses go to α slot `alpha_slot`
  /// (profiles.alpha: branch × alpha_bins + α bin; < 0: none), if `counting` (the pass is
  /// in a cycle or window); with another slot than the pending sums', those are deposited
  /// first. After passes that did not count, their losses are dropped: nothing is pending.
  void before_pass(const Particles& p, const PairList& pl, const Domain& dom, bool counting, int alpha_slot);
  /// After that pass (its losses added to the pairs' own sums): its ruptures deposited where
  /// they happen (`rec`: the pass's events; `ruptured`: StepTotals::ruptured), and the
  /// pending sums of the pairs in `ended` (pairs whose own sums are handed out and zeroed
  /// next: LossShares::ended) deposited now.
  void after_pass(const Particles& p, const PairList& pl, const Domain& dom, const PairRecord& rec,
                  std::int64_t ruptured, bool counting, const std::vector<std::int32_t>* ended);
  /// What the pairs' own sums gained since their last deposit, deposited at their contact
  /// points now (on the line of centres, halfway across the gap or overlap; minimum image),
  /// in pair order: before `pl` changes, and before the rows of a cycle are read.
  void deposit(const Particles& p, const PairList& pl, const Domain& dom);
  /// The pairs' own sums as they are now count as deposited (a new list, or own sums the
  /// shares changed outside a pass): nothing is pending.
  void sync(const PairList& pl);
  /// The fine cells into the bins (and cleared): after the last deposit of a cycle, before
  /// its rows are read.
  void spread();
  /// A sample: the system disks' areas, masses, momenta and their products at their
  /// centres, and each pair's virial ℓ ⊗ F at its contact point (`contacts`: the forces of
  /// the last pass, contact::contact_table; ℓ as in the pass's virial: r_i − r_j, or from
  /// the contact point to the system disk's centre for a wall pair).
  void add_sample(const Particles& p, const std::vector<contact::ContactRecord>& contacts);
  /// The rows of the cycle (one per bin).
  void end_cycle(std::int64_t cycle, Phase phase, std::vector<ProfileRow>& rows) const;
  /// profiles.alpha: the rows of the cycle per α bin (up, then down; α bins; height bins).
  void alpha_rows(std::int64_t cycle, Phase phase, std::vector<ProfileAlphaRow>& rows) const;
  /// profiles.map: the map of the cycle.
  void map(std::int64_t cycle, Phase phase, ProfileMap& m) const;

  /// The weights of a deposit at height y: (bin, weight) pairs, weights summing to one.
  /// A deposit outside a non-periodic range is placed at its nearest edge.
  void weights(double y, std::vector<std::pair<std::int32_t, double>>& out) const;
  /// The bins in y, and (profiles.map) in x, of the cycle.
  KernelAxis y_axis() const { return {st_.y0, st_.ly, par_.bins, st_.periodic}; }
  KernelAxis x_axis() const { return {st_.x0, st_.lx, st_.nx, st_.periodic_x}; }

  // state (checkpointed)
  struct State {
    bool active = false;
    bool periodic = false;                              ///< the bins wrap (periodic y)
    double y0 = 0, ly = 0;                              ///< the bins' range [y0, y0 + ly)
    double lx = 0;                                      ///< the cell's width (the bins' area is lx × ly / bins)
    std::vector<double> e_dn, e_dt, e_sl, e_bb, n_rup;  ///< per bin
    std::vector<double> area, mass, mvx, mvy;           ///< per bin, summed over samples
    std::vector<double> mvxvy, mvyvy;                   ///< Σ w m vx vy, Σ w m vy² (kinetic stress)
    std::vector<double> vir_xy, vir_yy;                 ///< Σ w (ℓx Fy + ℓy Fx)/2, Σ w ℓy Fy
    std::int64_t n_samples = 0;
    // profiles.alpha: [slot × bins + bin], slot = branch (0 up, 1 down) × alpha_bins + α bin
    std::vector<double> a_dn, a_dt, a_sl, a_bb, a_rup;
    // profiles.map: the x bins [x0, x0 + lx) and the cells [iy × nx + ix]
    double x0 = 0;
    bool periodic_x = false;
    std::int64_t nx = 0;
    std::vector<double> m_dn, m_dt, m_sl, m_bb, m_rup, m_area, m_mass, m_mvx, m_mvy;
    // each listed pair's own sums (PairList::own_*) at its last deposit, indexed like the
    // pair list: what they gained since is pending, all of α slot pend_slot; pend_any: a
    // pass counted since the last deposit; stale: the last pass did not count (its losses
    // are dropped before the next that does)
    std::vector<double> dep_dn, dep_dt, dep_sl;
    std::int64_t pend_slot = -1;
    bool pend_any = false;
    bool stale = false;
    // the fine cells of the height [field × fine_cells + cell], field as kFine*: what the
    // cycle's deposits and samples added since the last spread
    std::size_t fine_cells = 0;
    std::vector<double> fine;
  };
  // the fields of State::fine: the losses, the ruptures, then the samples' sums
  static constexpr std::size_t kFineDn = 0, kFineDt = 1, kFineSl = 2, kFineBb = 3, kFineRup = 4, kFineArea = 5,
                               kFineMass = 6, kFineMvx = 7, kFineMvy = 8, kFineMvxvy = 9, kFineMvyvy = 10,
                               kFineVirXy = 11, kFineVirYy = 12, kFineFields = 13;
  State& state() { return st_; }
  const State& state() const { return st_; }
  const ProfileParams& params() const { return par_; }

  /// Losses (and ruptures) deposited at pair q's contact point now, into the cycle's fine
  /// cells and, with profiles.alpha or profiles.map, into α slot pend_slot's rows and the map.
  void deposit_pair(const Particles& p, const PairList& pl, const Domain& dom, std::size_t q, double dn, double dt,
                    double sl, double bb, double nr);

 private:
  void add_map_sample(const Particles& p);
  /// The fine cell of height y (outside a non-periodic range: its nearest edge's).
  std::size_t fine_cell(double y) const;
  template <class Row>
  void set_bin(Row& r, std::size_t b, double h, const std::vector<double>& dn, const std::vector<double>& dt,
               const std::vector<double>& sl, const std::vector<double>& bb, const std::vector<double>& rup,
               std::size_t k) const;
  ProfileParams par_;
  CoarseKernel kern_;
  KernelTable ty_, tx_;
  State st_;
};

}  // namespace wetdem

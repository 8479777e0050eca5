#pragma once
// Verlet pair list with per-pair contact history.
//
// Pairs (i, j) with i < j are stored sorted by (i, j) in structure-of-arrays form. Every
// listed pair owns its history slot (tangential spring ξ, the dashpot forces of the last
// step for the trapezoid energy ledger, contact and bridge flags); a pair that is only a
// neighbour has zero history. At a rebuild the history of every pair that is touching
// or bridged is carried to the new list through the particles' stable ids, so a
// re-ordering of particles (spatial sort) never loses a contact.
//
// A pair is listed if r < (di+dj)/2 + reach + skin, where reach is the largest
// interaction distance beyond contact (the largest bridge rupture distance when wet, 0
// when dry; the contact layer computes it, src/contact/bridge_setup.hpp). The list is rebuilt when some particle moved
// more than skin/2 since the last build, so no contact can form and no bridge can rupture between rebuilds without its
// pair being listed.
//
// Deterministic threading. Rows (the i of a pair) are cut into the fixed blocks of
// core/parallel.hpp (block_rows particles, a function of N only). Within a block, forces are scattered directly; a
// contribution to a j outside the block goes to a spill slot and is added afterwards, in pair order. The sum seen by
// every particle therefore has one fixed order, whatever the number of threads: 1 and N threads give bit-identical
// trajectories.
#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

#include "core/parallel.hpp"
#include "neighbor/domain.hpp"
#include "neighbor/pair_flags.hpp"
#include "state/particles.hpp"

namespace wetdem {

struct PairList {
  std::int32_t block_rows = static_cast<std::int32_t>(par::kBlock);  ///< par::block_rows(n), set by build_blocks

  // topology
  std::vector<std::int32_t> i, j;
  // per-pair constants: geometry and inertia (set by the builder)
  std::vector<double> dsum_half;  ///< (di + dj) / 2
  std::vector<double> m_red;      ///< reduced mass (non-system particles count with m = 1)
  // per-pair constants of the capillary law: set after each build by
  // contact::setup_bridges (src/contact/bridge_setup.hpp), zero for a pair without a bridge
  std::vector<double> cap_d;    ///< reduced diameter 2 di dj / (di + dj)
  std::vector<double> cap_f0;   ///< π d σ cosθ (force at contact), 0 if no bridge allowed
  std::vector<double> cap_k;    ///< sqrt(d / 2V)
  std::vector<double> s_max;    ///< rupture distance
  std::vector<double> ec_smax;  ///< E_c(S_max): the energy a rupture dissipates
  // history
  std::vector<double> xi;   ///< tangential spring
  std::vector<double> fdn;  ///< normal dashpot force of the last step
  std::vector<double> fdt;  ///< tangential dashpot force of the last step
  std::vector<std::uint8_t> flags;
  /// output.dissipation (diag/dissipation.hpp): each pair's own losses since it began to
  /// interact, per channel (normal and tangential dashpot, Coulomb slip; a rupture ends the
  /// interaction, so it has none), carried at rebuilds with the history; empty unless
  /// `own_losses`, which the builder keeps.
  bool own_losses = false;
  std::vector<double> own_damp_n, own_damp_t, own_slip;

  // deterministic block scatter
  std::vector<std::int32_t> block_pair_begin;   ///< size n_blocks + 1
  std::vector<std::int32_t> spill_slot;         ///< per pair: slot for the j contribution, or -1
  std::vector<std::int32_t> spill_order;        ///< slots sorted by (target particle, slot)
  std::vector<std::int32_t> spill_target;       ///< target particle of each slot
  std::vector<std::int32_t> spill_pair;         ///< pair of each slot
  std::vector<std::int32_t> spill_block_begin;  ///< into spill_order, per target block (n_blocks_all + 1)
  std::int32_t n_spill = 0;

  std::size_t size() const { return i.size(); }
  std::size_t n_blocks() const { return block_pair_begin.empty() ? 0 : block_pair_begin.size() - 1; }
  void clear();
};

/// PairList::own_damp_n, own_damp_t, own_slip, in that order.
std::array<std::vector<double>*, 3> own_loss_arrays(PairList& pl);
std::array<const std::vector<double>*, 3> own_loss_arrays(const PairList& pl);

/// What the rebuild check compares: the positions against those of the last build
/// (rx, ry), each particle allowed a displacement² up to `lim`. `always`: rebuild whatever
/// the particles did (no build yet, or the Lees–Edwards images used up the skin).
struct DriftCheck {
  const double* rx = nullptr;
  const double* ry = nullptr;
  double lim = 0;
  bool always = true;
};

/// The particles of [lo, hi) beyond the check's room (a NaN position counts too).
std::size_t count_far(const double* x, const double* y, const DriftCheck& c, std::size_t lo, std::size_t hi);

/// Neighbour-list builder: cell grid, optional spatial sort, history carry-over.
class NeighborBuilder {
 public:
  struct Stats {
    std::int64_t builds = 0;
    std::int64_t sorts = 0;
  };

  NeighborBuilder() = default;
  NeighborBuilder(double skin, bool sort_particles) : skin_(skin), sort_(sort_particles) {}

  /// Rebuild `pl` for the current positions. May permute system particles of `p`
  /// (spatial sort); then `perm` (new -> old) is returned non-empty. History is carried.
  /// Periodic directions are wrapped into the box first. `reach`: the largest interaction
  /// distance beyond contact (list cutoff (di+dj)/2 + reach + skin). `threads`: every pass
  /// of the build over a large pack's particles or pairs runs on that many threads (the
  /// same list, order and history as on one).
  void build(Particles& p, const Domain& dom, double reach, PairList& pl, std::vector<std::int32_t>& perm,
             int threads = 1);

  /// The rebuild check of the step, to be run by rows (count_far) inside another pass over
  /// the particles (the fused kick_drift stage, integrate/velocity_verlet.hpp): has some
  /// particle moved more than skin/2 since the last build (less the half the Lees–Edwards
  /// images have travelled since: dom.le_travel)?
  DriftCheck drift_check(std::size_t n, const Domain* dom = nullptr) const;
  /// The same check over all particles at once (tests).
  bool needs_rebuild(const Particles& p, const Domain* dom = nullptr) const;

  double skin() const { return skin_; }
  const Stats& stats() const { return stats_; }
  Stats& stats() { return stats_; }
  const std::vector<double>& ref_x() const { return ref_x_; }
  const std::vector<double>& ref_y() const { return ref_y_; }
  /// dom.le_travel at the last build.
  double travel_at_build() const { return travel_; }
  /// Restore reference positions (checkpoint restart).
  void set_reference(std::vector<double> rx, std::vector<double> ry, double travel = 0) {
    ref_x_ = std::move(rx);
    ref_y_ = std::move(ry);
    travel_ = travel;
  }

 private:
  void sort_by_cell(Particles& p, std::size_t ncell, std::vector<std::int64_t>& cell_id,
                    std::vector<std::int32_t>& perm, int threads);
  double skin_ = 0.3;
  bool sort_ = true;
  std::vector<double> ref_x_, ref_y_;
  double travel_ = 0;  ///< Domain::le_travel at the last build
  Stats stats_;
  /// The buffers of a build (pair_list.cpp), kept for the next: fresh arrays of a large
  /// pack would page-fault in again at every rebuild. None of their contents outlives a
  /// build; a copy of the builder starts without them.
  struct Scratch;
  struct ScratchHolder {
    ScratchHolder();
    ScratchHolder(const ScratchHolder&);
    ScratchHolder& operator=(const ScratchHolder&);
    ScratchHolder(ScratchHolder&&) noexcept;
    ScratchHolder& operator=(ScratchHolder&&) noexcept;
    ~ScratchHolder();
    Scratch& get();
    std::unique_ptr<Scratch> s;
  };
  ScratchHolder scratch_;
};

/// Build the spill structure (block scatter) for the current list; exposed for tests.
/// `threads`: a large list's slots are numbered on that many threads (the same structure).
void build_blocks(PairList& pl, std::size_t n_particles, int threads = 1);

}  // namespace wetdem

#pragma once
// The force pass evaluates the contact laws (src/contact/laws/, composed per pair in
// contact/pair_eval.hpp) for every listed pair, updates the per-pair history, scatters
// forces and torques in a fixed order (see PairList), and returns what this step
// dissipated, channel by channel, for the energy ledger. Per block of rows it runs the
// pair loop over the block's pairs (contact/pair_loop.hpp): packs of pairs on the best
// SIMD instruction set the CPU has (chosen at run time among those the build compiled,
// CMake option WETDEM_SIMD), the remainder one by one; every 512 pairs, a plain loop adds
// their forces and torques to the particles of the block, in pair order. Contributions to
// particles of later blocks are added afterwards (spill phase), in pair order.
// Energy accounting: docs/model.md §5 and contact/pair_eval.hpp.
// Plain: it names the laws' parameters (contact/force_params.hpp), not their code.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "contact/force_params.hpp"
#include "contact/kernel_args.hpp"
#include "contact/step_totals.hpp"
#include "neighbor/domain.hpp"
#include "neighbor/pair_list.hpp"
#include "state/particles.hpp"

namespace wetdem {

/// True when a SIMD pair loop is compiled in and runs on this CPU.
bool simd_kernel_available();
/// The name of the pair loop the force pass uses with fp.simd ("avx512", "avx2", "neon"
/// or "scalar").
const char* simd_kernel_name();
/// Every SIMD pair loop compiled in that runs on this CPU, best first.
std::vector<const contact::KernelTable*> simd_kernels_here();

/// What each listed pair did in the last force pass: its bridge event, and e_bf when
/// bridges form apart (ForceParams::record_events or record_losses; a rupture's e_bb is the
/// pair's PairList::ec_smax, the very number the pass books). Its losses in the ledger's
/// other channels go to the pair's own sums (record_losses: PairList::own_*), exactly the
/// terms the pass's StepTotals sum (docs/model.md §5). Indexed like the pair list of that
/// pass (valid until the next rebuild); arrays not asked for stay empty. The event is a
/// double so that the SIMD loops store it as they store the forces.
struct PairRecord {
  static constexpr double kFormed = 1.0;    ///< a bridge formed in the pass
  static constexpr double kRuptured = 2.0;  ///< a bridge ruptured in the pass
  std::vector<double> e_bf;                 ///< energy of a bridge formed apart
  std::vector<double> event;                ///< 0, kFormed, kRuptured (or their sum)
  bool wet = false;                         ///< written by wet passes (a dry one leaves event zero)
  void resize(std::size_t n_pairs, bool e_bf);
  std::size_t size() const { return event.size(); }
  /// The rupture energy pair q's pass booked: its ec_smax if its bridge ruptured, else 0.
  double e_bb(std::size_t q, const PairList& pl) const { return event[q] >= kRuptured ? pl.ec_smax[q] : 0.0; }
};

/// Scratch space of the force pass, sized at rebuilds (no allocation in the step loop):
/// the packed particle records, and the share of j of every pair whose j lies in a later
/// block, written by the pair loop and added by the spill phase.
struct ForceScratch {
  std::vector<HotParticle> hot;                      ///< packed at the start of every pass
  std::vector<double> spill_fx, spill_fy, spill_tq;  ///< per spill slot: −F and the torque on j
  std::vector<StepTotals> block_totals;
  PairRecord rec;  ///< ForceParams::record_*: what each pair did in the last pass
  void resize(const PairList& pl);
};

/// The force pass's first part, by rows: zero the forces of rows [lo, hi) (gravity on the
/// system ones) and pack their records for the SIMD loop. force_pass runs it itself; a
/// stage that has just moved the particles runs it inside its own pass over them (the fused
/// kick_drift stage, integrate/velocity_verlet.hpp), while the rows are in cache, and then
/// calls force_pass with `prepared`. Rows may be prepared from several threads at once.
class ForcePrep {
 public:
  /// Sizes the records (not thread-safe: construct it before the parallel pass).
  ForcePrep(Particles& p, const ForceParams& fp, ForceScratch& sc);
  void rows(std::size_t lo, std::size_t hi) const;

 private:
  Particles* p_;
  double gravity_;
  HotParticle* hot_ = nullptr;
  contact::PackFn pack_ = nullptr;
};

/// Compute forces on every particle (system: total force incl. gravity; others: the
/// force of the system on them) at the current positions, with the current velocities
/// (the half-step velocities of velocity Verlet). Updates pair history.
/// `sample`: also accumulate the contact virial. `prepared`: ForcePrep::rows has run on
/// every row since the particles last moved or were reordered.
StepTotals force_pass(Particles& p, PairList& pl, const Domain& dom, const ForceParams& fp, ForceScratch& scratch,
                      bool sample, int threads, bool prepared = false);

}  // namespace wetdem

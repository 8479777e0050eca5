#pragma once
// The bridge events of a run (output.events, OUT/events.csv; docs/outputs.md): one row per
// bridge formation and rupture, read from what the force pass recorded per pair
// (ForceParams::record_events, ForceScratch::rec: the very terms its StepTotals sum), so
// that the rows add up to the ledger: Σ energy over ruptures = e_bb, over formations apart
// = e_bf, and the row counts are its formed / ruptured counts.
//
// Only the blocks whose totals counted an event are scanned (ForceScratch::block_totals),
// so a step without events costs one pass over the blocks. The birth step of every live
// bridge (for the age at rupture) is state: a map keyed by the particles' stable ids,
// saved in the checkpoint (sim/checkpoint.cpp), so a resumed run writes the same rows.
#include <cstdint>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "contact/force_pass.hpp"
#include "diag/cycle_clock.hpp"
#include "diag/phase.hpp"
#include "neighbor/domain.hpp"
#include "neighbor/pair_list.hpp"
#include "state/particles.hpp"

namespace wetdem {

enum class BridgeEventKind : std::int32_t {
  form_contact = 0,   ///< formed between touching disks (E_c booked: 0)
  form_distance = 1,  ///< formed between disks apart (capillary.formation = "distance"; e_bf)
  rupture = 2,        ///< ruptured (e_bb: E_c(S_max) of the pair)
};
const char* bridge_event_kind_name(BridgeEventKind k);

/// One row of events.csv.
struct BridgeEvent {
  std::int64_t step = 0;  ///< the step whose force pass saw it (0: the initial pass)
  double t = 0;           ///< step × dt
  Phase phase = Phase::compress;
  std::int64_t cycle = 0;
  double alpha = 0;  ///< degrees
  BridgeEventKind kind = BridgeEventKind::form_contact;
  std::int64_t id_i = 0, id_j = 0;  ///< stable ids, id_i < id_j
  double x = 0, y = 0;              ///< halfway between the two surfaces on the line of centres, in the box
  double gap = 0;                   ///< surface separation r − (d_i + d_j)/2 (minimum image)
  double energy = 0;                ///< the E_c the ledger booked for it (e_bb, e_bf, 0; 0 in the initial pass)
  double age = 0;                   ///< rupture: (step − birth step) × dt; formations: 0
  std::int64_t wall = 0;            ///< 1: one of the two is not a system particle (a wall)
};

/// Where one force pass happened, for its rows.
struct EventClock {
  std::int64_t step = 0;
  double dt = 0;
  Phase phase = Phase::compress;
  const CycleClock* clock = nullptr;  ///< nullptr: no cycles (cycle 0, α 0)
};

class BridgeEventLog {
 public:
  /// Append the events of the force pass just done (its records in `sc`) to fresh(),
  /// sorted by ids, and keep the births and deaths. `distance`: capillary.formation =
  /// "distance" (a formation with the disks apart is form_distance). `booked`: the ledger
  /// books the pass's e_bf (a step; not the initial pass, whose bridges are part of the
  /// stored energy at the start: their rows have energy 0).
  void collect(const EventClock& at, const Particles& p, const PairList& pl, const Domain& dom, const ForceScratch& sc,
               bool distance, bool booked = true);
  /// The rows collected since clear_fresh().
  const std::vector<BridgeEvent>& fresh() const { return fresh_; }
  void clear_fresh() { fresh_.clear(); }
  /// Forget every bridge, then take the bridges of `pl` as born at `step` (a state loaded
  /// from another run, `--from`: their age counts from there).
  void adopt(std::int64_t step, const Particles& p, const PairList& pl);
  /// The live bridges' births, sorted by key (the checkpoint), and back.
  void births(std::vector<std::uint64_t>& keys, std::vector<std::int64_t>& steps) const;
  void set_births(const std::vector<std::uint64_t>& keys, const std::vector<std::int64_t>& steps);
  std::size_t live() const { return birth_.size(); }

  /// The map key of the pair of stable ids (a, b), order-free.
  static std::uint64_t key(std::int32_t a, std::int32_t b);

 private:
  std::unordered_map<std::uint64_t, std::int64_t> birth_;
  std::vector<BridgeEvent> fresh_;
};

}  // namespace wetdem

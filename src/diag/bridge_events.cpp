#include "diag/bridge_events.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "core/error.hpp"

namespace wetdem {

const char* bridge_event_kind_name(BridgeEventKind k) {
  switch (k) {
    case BridgeEventKind::form_contact:
      return "form_contact";
    case BridgeEventKind::form_distance:
      return "form_distance";
    case BridgeEventKind::rupture:
      return "rupture";
  }
  return "?";
}

std::uint64_t BridgeEventLog::key(std::int32_t a, std::int32_t b) {
  const auto lo = static_cast<std::uint32_t>(std::min(a, b)), hi = static_cast<std::uint32_t>(std::max(a, b));
  return (static_cast<std::uint64_t>(lo) << 32) | hi;
}

namespace {

/// A point given relative to the box: into it (the periodic directions; under Lees–Edwards
/// a point above or below the box is the image of one inside, shifted by le_shift).
void into_box(const Domain& dom, double& x, double& y) {
  if (dom.lees_edwards) {
    if (y >= dom.yhi) {
      y -= dom.ly();
      x -= dom.le_shift;
    } else if (y < dom.ylo) {
      y += dom.ly();
      x += dom.le_shift;
    }
  }
  x = dom.wrap_x(x);
  y = dom.wrap_y(y);
}

}  // namespace

void BridgeEventLog::collect(const EventClock& at, const Particles& p, const PairList& pl, const Domain& dom,
                             const ForceScratch& sc, bool distance, bool booked) {
  const std::size_t first = fresh_.size();
  const PairRecord& rec = sc.rec;
  const double cycle_alpha = at.clock ? at.clock->alpha_at(at.step) * 180.0 / std::numbers::pi : 0.0;
  const std::int64_t cycle = at.clock ? at.clock->cycle_of(at.step) : 0;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t b = 0; b < pl.n_blocks() && b < sc.block_totals.size(); ++b) {
    const StepTotals& bt = sc.block_totals[b];
    if (bt.formed == 0 && bt.ruptured == 0) continue;
    const auto q0 = static_cast<std::size_t>(pl.block_pair_begin[b]);
    const auto q1 = static_cast<std::size_t>(pl.block_pair_begin[b + 1]);
    if (q1 > rec.size()) throw RuntimeError("bridge events: the force pass kept no records (record_events off)");
    for (std::size_t q = q0; q < q1; ++q) {
      const double ev = rec.event[q];
      if (ev == 0.0) continue;
      const auto i = static_cast<std::size_t>(pl.i[q]), j = static_cast<std::size_t>(pl.j[q]);
      double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j];
      dom.min_image(dx, dy);
      const double r = std::sqrt(dx * dx + dy * dy);
      BridgeEvent e;
      e.step = at.step;
      e.t = static_cast<double>(at.step) * at.dt;
      e.phase = at.phase;
      e.cycle = cycle;
      e.alpha = cycle_alpha;
      e.id_i = std::min(p.id[i], p.id[j]);
      e.id_j = std::max(p.id[i], p.id[j]);
      e.gap = r - pl.dsum_half[q];
      // halfway between the surfaces on the line from i to j
      const double from_i = 0.5 * p.d[i] + 0.5 * e.gap;
      e.x = p.x[i] - dx / r * from_i;
      e.y = p.y[i] - dy / r * from_i;
      into_box(dom, e.x, e.y);
      e.wall = (i >= p.n_system || j >= p.n_system) ? 1 : 0;
      const std::uint64_t k = key(p.id[i], p.id[j]);
      if (ev == PairRecord::kRuptured) {
        e.kind = BridgeEventKind::rupture;
        e.energy = pl.ec_smax[q];  // what the pass booked: select(ruptured, ec_smax, 0)
        const auto it = birth_.find(k);
        e.age = it == birth_.end() ? nan : static_cast<double>(at.step - it->second) * at.dt;
        if (it != birth_.end()) birth_.erase(it);
      } else if (ev == PairRecord::kFormed) {
        // the evaluator's test for a bridge formed apart is overlap < 0, i.e. gap > 0
        e.kind = distance && e.gap > 0.0 ? BridgeEventKind::form_distance : BridgeEventKind::form_contact;
        e.energy = booked && !rec.e_bf.empty() ? rec.e_bf[q] : 0.0;  // e_bf kept when bridges form apart
        e.age = 0.0;
        birth_[k] = at.step;
      } else {
        throw RuntimeError("bridge events: a pair both formed and ruptured a bridge in one pass");
      }
      fresh_.push_back(e);
    }
  }
  std::sort(
      fresh_.begin() + static_cast<std::ptrdiff_t>(first), fresh_.end(),
      [](const BridgeEvent& a, const BridgeEvent& b) { return a.id_i != b.id_i ? a.id_i < b.id_i : a.id_j < b.id_j; });
}

void BridgeEventLog::adopt(std::int64_t step, const Particles& p, const PairList& pl) {
  birth_.clear();
  for (std::size_t q = 0; q < pl.size(); ++q)
    if (pl.flags[q] & pairflag::bridge)
      birth_[key(p.id[static_cast<std::size_t>(pl.i[q])], p.id[static_cast<std::size_t>(pl.j[q])])] = step;
}

void BridgeEventLog::births(std::vector<std::uint64_t>& keys, std::vector<std::int64_t>& steps) const {
  std::vector<std::pair<std::uint64_t, std::int64_t>> v(birth_.begin(), birth_.end());
  std::sort(v.begin(), v.end());
  keys.clear();
  steps.clear();
  for (const auto& [k, s] : v) {
    keys.push_back(k);
    steps.push_back(s);
  }
}

void BridgeEventLog::set_births(const std::vector<std::uint64_t>& keys, const std::vector<std::int64_t>& steps) {
  birth_.clear();
  for (std::size_t k = 0; k < keys.size() && k < steps.size(); ++k) birth_[keys[k]] = steps[k];
}

}  // namespace wetdem

#include "sim/snapshot_frame.hpp"

#include <utility>

#include "contact/contact_table.hpp"

namespace wetdem {

SnapshotFrame snapshot_frame(const Simulation& sim) {
  const Particles& p = sim.particles();
  std::vector<double> d2;
  const auto& last = sim.last_d2min();
  if (!last.empty()) {
    d2.resize(p.n_system);
    for (std::size_t k = 0; k < p.n_system; ++k) d2[k] = last[static_cast<std::size_t>(sim.slot_of_id(p.id[k]))];
  }
  SnapshotFrame f{p, sim.domain(), sim.time(), sim.alpha(), sim.cycle(), sim.step_count(), {}, {}};
  std::vector<SnapshotData::Edge> edges;
  for (const contact::ContactRecord& c : contact::contact_table(p, sim.pairs(), sim.domain(), sim.force_params()))
    edges.push_back({c.i, c.j, c.fn, c.ft, c.fcap, c.contact, c.bridge, c.dx, c.dy, c.overlap});
  f.data = snapshot_data(p, std::move(edges), d2);
  return f;
}

}  // namespace wetdem

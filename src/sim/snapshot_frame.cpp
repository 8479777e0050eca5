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
  const LossShares& sh = sim.loss_shares();
  const auto own = own_loss_arrays(sim.pairs());
  for (const contact::ContactRecord& c : contact::contact_table(p, sim.pairs(), sim.domain(), sim.force_params())) {
    edges.push_back({c.i, c.j, c.fn, c.ft, c.fcap, c.contact, c.bridge, c.dx, c.dy, c.overlap, {}});
    if (sh.on)
      for (std::size_t k = 0; k < LossShares::kOwnChannels; ++k)
        edges.back().loss[k] = (*own[k])[static_cast<std::size_t>(c.q)];
  }
  f.data = snapshot_data(p, std::move(edges), d2);
  if (sh.on) {  // output.dissipation: the shares by particle index
    f.data.losses = true;
    const std::vector<double> now = sim.loss_shares_now();
    for (std::size_t k = 0; k < LossShares::kChannels; ++k) {
      f.data.loss[k].resize(p.size());
      for (std::size_t i = 0; i < p.size(); ++i)
        f.data.loss[k][i] = now[LossShares::kChannels * static_cast<std::size_t>(p.id[i]) + k];
    }
  }
  return f;
}

}  // namespace wetdem

#include "contact/bridge_setup.hpp"

#include <algorithm>
#include <limits>

#include "contact/laws/capillary.hpp"
#include "core/parallel.hpp"

namespace wetdem::contact {

BridgeSetup make_bridge_setup(const Particles& p, bool enabled, bool wall_bridges, const capillary::Params& params) {
  BridgeSetup bs;
  bs.enabled = enabled;
  bs.wall_bridges = wall_bridges;
  bs.params = params;
  if (!enabled || p.size() == 0) return bs;
  double dmin = std::numeric_limits<double>::infinity(), dmax = 0;
  for (std::size_t k = 0; k < p.size(); ++k) {
    if (p.group[k] != Group::system && !wall_bridges) continue;
    dmin = std::min(dmin, p.d[k]);
    dmax = std::max(dmax, p.d[k]);
  }
  bs.reach = std::max(capillary::s_max(dmin, params), capillary::s_max(dmax, params));
  return bs;
}

void setup_bridges(const Particles& p, const BridgeSetup& bs, PairList& pl, int threads) {
  par::for_ranges(pl.size(), threads, [&](std::size_t lo, std::size_t hi, int) {
    for (std::size_t q = lo; q < hi; ++q) {
      const std::int32_t a = pl.i[q], b = pl.j[q];
      const double dr = capillary::reduced_diameter(p.d[a], p.d[b]);
      pl.cap_d[q] = dr;
      const bool wallpair = (pl.flags[q] & pairflag::wall) != 0;
      if (bs.enabled && (!wallpair || bs.wall_bridges)) {
        pl.flags[q] |= pairflag::bridge_allowed;
        pl.cap_f0[q] = capillary::force_at_contact(dr, bs.params);
        pl.cap_k[q] = capillary::separation_scale(dr, bs.params);
        pl.s_max[q] = capillary::s_max(dr, bs.params);
        pl.ec_smax[q] = capillary::energy(pl.s_max[q], dr, bs.params);
      }
    }
  });
}

}  // namespace wetdem::contact

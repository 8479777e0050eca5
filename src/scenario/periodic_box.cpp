#include "scenario/periodic_box.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace wetdem {

InteractionRange interaction_range(const Particles& p, bool capillary, const capillary::Params& bridge) {
  InteractionRange r;
  if (p.size() == 0) return r;
  r.dmax = *std::max_element(p.d.begin(), p.d.end());
  const double dmin = *std::min_element(p.d.begin(), p.d.end());
  r.reach = capillary ? std::max(capillary::s_max(dmin, bridge), capillary::s_max(r.dmax, bridge)) : 0.0;
  return r;
}

std::string periodic_length_too_small(double length, const InteractionRange& r) {
  if (length > r.need()) return {};
  return fmt::format(
      "a periodic box must be wider than twice the interaction range, 2 × (largest diameter {} + bridge reach "
      "{:.4g}) = {:.4g}, or a particle would meet a neighbour and its image at once",
      r.dmax, r.reach, r.need());
}

}  // namespace wetdem

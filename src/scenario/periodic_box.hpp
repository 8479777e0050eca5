#pragma once
// The size a periodic box needs: more than twice the interaction range (the largest
// diameter plus the bridge reach) along each periodic direction, or a particle would meet a
// neighbour and one of its images at once (or itself), and minimum-image physics would be
// silently wrong. One check for every periodic box: the particles scenario's (at the start,
// run/runner.cpp) and the Lees–Edwards box's (at the start and as its servo shrinks it).
#include <string>

#include "contact/laws/capillary.hpp"
#include "state/particles.hpp"

namespace wetdem {

struct InteractionRange {
  double dmax = 0;   ///< the largest diameter of the pack
  double reach = 0;  ///< the largest bridge rupture distance (0 when dry)
  double need() const { return 2.0 * (dmax + reach); }
};

/// The interaction range of the particles `p` (all of them, walls and driven ones included).
InteractionRange interaction_range(const Particles& p, bool capillary, const capillary::Params& bridge);

/// Empty when a periodic length `length` is larger than twice the range; else why it is
/// not ("a periodic box must be wider than twice the interaction range, 2 × (largest
/// diameter … + bridge reach …) = …, or a particle would meet a neighbour and its image at
/// once"), for the caller to put after the key or the box side it names.
std::string periodic_length_too_small(double length, const InteractionRange& r);

}  // namespace wetdem

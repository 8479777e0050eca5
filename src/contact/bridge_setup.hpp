#pragma once
// Which pairs may hold a capillary bridge, and their constants (docs/model.md §3): the
// capillary law's part of the pair list, set after every neighbour build. The constants
// depend on the pair's reduced diameter only, so they are computed once per listed pair
// and the pair loop reads them (force at contact, Ŝ/S, S_max, E_c(S_max)).
#include <vector>

#include "contact/laws/law_params.hpp"
#include "neighbor/pair_list.hpp"
#include "state/particles.hpp"

namespace wetdem::contact {

struct BridgeSetup {
  bool enabled = false;
  bool wall_bridges = true;  ///< bridges between system and wall particles
  capillary::Params params;
  double reach = 0.0;  ///< largest S_max over all pairs (list cutoff extension)
};

/// The setup for the particles p: `reach` is the largest S_max of any pair that may hold
/// a bridge (S_max is monotonic in the reduced diameter, so the extreme diameters bound it).
BridgeSetup make_bridge_setup(const Particles& p, bool enabled, bool wall_bridges, const capillary::Params& params);

/// Set the bridge_allowed flags and the capillary constants of every pair of pl (on
/// `threads` threads for a large list: each pair's constants are its own).
void setup_bridges(const Particles& p, const BridgeSetup& bs, PairList& pl, int threads = 1);

}  // namespace wetdem::contact

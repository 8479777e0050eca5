#pragma once
// The contacts and bridges of the current state as a table (one record per touching or
// bridged pair), with their forces from the contact laws: what snapshots, contact dumps
// and the stored energies read. A const view: it never changes the state.
//
// The forces are those of the last force pass, recovered from the pair history: the
// normal spring at the current overlap plus the stored dashpot force, the tangential
// spring plus its stored dashpot force, and the Willett force at the current separation.
#include <cstdint>
#include <vector>

#include "contact/force_params.hpp"
#include "neighbor/domain.hpp"
#include "neighbor/pair_list.hpp"
#include "state/particles.hpp"

namespace wetdem::contact {

struct ContactRecord {
  std::int32_t q;     ///< pair index in the list
  std::int32_t i, j;  ///< particle indices
  double dx, dy;      ///< r_i − r_j (minimum image)
  double overlap;     ///< (di + dj)/2 − r (the surface separation is S = −overlap)
  double fn;          ///< normal contact force on i along n = (r_i − r_j)/r, repulsive > 0 (0 when not touching)
  double ft;          ///< tangential contact force on i along t = perp(n) (0 when not touching)
  double fcap;        ///< attractive bridge force magnitude (0 without a bridge)
  bool contact, bridge;
};

/// Every touching or bridged pair of pl, in pair order.
std::vector<ContactRecord> contact_table(const Particles& p, const PairList& pl, const Domain& dom,
                                         const ForceParams& fp);

}  // namespace wetdem::contact

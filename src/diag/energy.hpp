#pragma once
// Stored energies (state functions, evaluated on demand from a const view of the
// state) and the cumulative energy ledger (path quantities, fed by the force pass each
// step). See docs/outputs.md for each quantity and its paper symbol.
#include <cstdint>

#include "contact/force_params.hpp"
#include "contact/step_totals.hpp"
#include "neighbor/domain.hpp"
#include "neighbor/pair_list.hpp"
#include "state/particles.hpp"

namespace wetdem {

struct Stored {
  double e_kin_trans = 0, e_kin_rot = 0;  ///< E_k of system particles
  double e_el_n = 0, e_el_t = 0;          ///< Σ kn x²/2 (incl. wall contacts), Σ kt ξ²/2
  double e_cap = 0;                       ///< Σ E_c(S) over bridges with S ≥ 0 (paper's E_c)
  double e_cap_overlap = 0;               ///< Σ F_c(0) S over bridges with S < 0 (≤ 0)
  double e_grav = 0;                      ///< Σ m g y (0 without gravity)
  std::int64_t n_contacts = 0, n_bridges = 0;
  double max_overlap = 0;  ///< largest overlap over the smaller diameter of its pair
  double e_kin() const { return e_kin_trans + e_kin_rot; }
  double e_el() const { return e_el_n + e_el_t; }
  double e_capillary() const { return e_cap + e_cap_overlap; }
  double total() const { return e_kin() + e_el() + e_capillary() + e_grav; }
};

/// Evaluate the stored energies and counts at the current positions and velocities.
Stored stored_energies(const Particles& p, const PairList& pl, const Domain& dom, const ForceParams& fp);

/// Kinetic energy only (cheap; for the compression test).
double kinetic_energy(const Particles& p);

/// Cumulative energy ledger (from the start of the run).
struct Ledger {
  double e_w = 0;     ///< work done by the walls on the system, ∫ Σ F_j·v_j dt
  double e_bb = 0;    ///< bridge rupture: Σ E_c(S_max) over ruptures
  double e_bf = 0;    ///< brought by bridges formed apart (capillary.formation = "distance"; docs/model.md §5.2)
  double damp_n = 0;  ///< normal dashpot loss
  double damp_t = 0;  ///< tangential dashpot loss
  double slip = 0;    ///< Coulomb slip loss (incl. spring shortening and release)
  std::int64_t formed = 0, ruptured = 0;
  double e_l_direct() const { return damp_n + damp_t + slip; }
  void add(const StepTotals& s, double ew) {
    e_w += ew;
    e_bb += s.e_bb;
    e_bf += s.e_bf;
    damp_n += s.damp_n;
    damp_t += s.damp_t;
    slip += s.slip;
    formed += s.formed;
    ruptured += s.ruptured;
  }
};

}  // namespace wetdem

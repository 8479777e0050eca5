#pragma once
// The force pass: one loop over the pair list that evaluates the contact kernels
// (normal, tangential, capillary) for every listed pair, scatters forces and torques in
// a fixed order (see PairList), updates the per-pair history, and returns what this
// step dissipated, channel by channel, for the energy ledger.
//
// Energy accounting (docs/model.md): velocity Verlet changes the kinetic energy by the
// trapezoid work ½(F_old + F_new)·Δr of every force. The dashpot losses are therefore
// integrated with the trapezoid too, from the dashpot forces of the previous step kept
// in the pair history; a contact that opens during the step still gets the half-step
// of its last forces. Bridge rupture counts E_c(S_max) once.
#include <cstdint>
#include <vector>

#include "contact/kernels/capillary.hpp"
#include "contact/kernels/normal.hpp"
#include "contact/kernels/tangential.hpp"
#include "neighbor/domain.hpp"
#include "neighbor/pair_list.hpp"
#include "state/particles.hpp"

namespace wetdem {

struct ForceParams {
  kernels::NormalParams normal;
  kernels::TangentialParams tangential;
  capillary::Params cap;
  bool capillary = false;
  double dt = 0.02;
  double gravity = 0.0;  ///< g in simulation units acting along −y on system particles (0: off)
};

/// What one force pass dissipated and counted (summed over blocks in block order).
struct StepTotals {
  double damp_n = 0, damp_t = 0, slip = 0, e_bb = 0;
  std::int64_t formed = 0, ruptured = 0;
  // Σ ℓ ⊗ F over pairs (only when sampling): ℓ from the contact point side of the system
  double vxx = 0, vxy = 0, vyx = 0, vyy = 0;
  void add(const StepTotals& o) {
    damp_n += o.damp_n; damp_t += o.damp_t; slip += o.slip; e_bb += o.e_bb;
    formed += o.formed; ruptured += o.ruptured;
    vxx += o.vxx; vxy += o.vxy; vyx += o.vyx; vyy += o.vyy;
  }
};

/// Scratch space of the force pass, sized at rebuilds (no allocation in the step loop).
struct ForceScratch {
  std::vector<double> spill_fx, spill_fy, spill_tq;
  std::vector<StepTotals> block_totals;
  void resize(const PairList& pl);
};

/// Compute forces on every particle (system: total force incl. gravity; others: the
/// force of the system on them) at the current positions, with the current velocities
/// (the half-step velocities of velocity Verlet). Updates pair history.
/// `sample`: also accumulate the contact virial.
StepTotals force_pass(Particles& p, PairList& pl, const Domain& dom, const ForceParams& fp, ForceScratch& scratch,
                      bool sample, int threads);

}  // namespace wetdem

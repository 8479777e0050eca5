#pragma once
// The force pass evaluates the contact kernels (normal, tangential, capillary) for every
// listed pair, updates the per-pair history, scatters forces and torques in a fixed order
// (see PairList), and returns what this step dissipated, channel by channel, for the
// energy ledger. Per block of rows it runs two phases:
//   kernel   a branch-free loop over the block's pairs (the compiler vectorises it: the
//            kernels are inline and written with selects), writing each pair's force and
//            torques to scratch arrays;
//   scatter  a plain loop adding them to the particles, in pair order.
// Contributions to particles of other blocks are added afterwards, in pair order.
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
  bool simd = true;      ///< use the AVX-512 pair kernel when compiled in (bit-identical per pair)
  bool ledger = true;    ///< sum the losses (false only to measure their cost: bench/ab_force)
};

/// True when the AVX-512 pair kernel is compiled in.
bool simd_kernel_available();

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

/// Scratch space of the force pass, sized at rebuilds (no allocation in the step loop):
/// the force on i and the two torques of every pair, written by the kernel phase and
/// read by the scatter phase.
/// What the pair kernel reads of a particle, packed in one cache line so the AVX-512
/// kernel loads eight particles with eight vector loads and transposes them in registers
/// (on this hardware much faster than one gather per field).
struct alignas(64) HotParticle {
  double x, y, vx, vy, w, r, pad0, pad1;
};

struct ForceScratch {
  std::vector<HotParticle> hot;  ///< packed at the start of every pass
  std::vector<double> pfx, pfy, ptqi, ptqj;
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

#pragma once
// What the force pass is told, as plain structs (no SIMD, no law code): the laws'
// parameters of a run (PairLaws, filled once by resolve(), sim/sim_config.cpp, and read
// as they are by the pair loops, the stored energies and the contact table) and the
// pass's own switches (ForceParams).
#include <cstddef>

#include "contact/laws/law_params.hpp"

namespace wetdem::contact {

struct KernelTable;

/// The contact laws of a run: each law's parameters with its model selector, and the
/// switches between the laws (docs/model.md §2.3).
struct PairLaws {
  laws::NormalParams normal;
  laws::TangentialParams tangential;
  capillary::Params bridge;   ///< capillary bridge parameters (docs/model.md §3), its rupture rule and formation
  bool wet = false;           ///< capillary bridges on (capillary.enabled)
  bool friction_net = false;  ///< material.friction_normal = "net": Coulomb cap on contact minus capillary force
  double dt = 0.0;
};

}  // namespace wetdem::contact

namespace wetdem {

struct ForceParams {
  contact::PairLaws law;  ///< the run's laws (SimConfig::law)
  double gravity = 0.0;   ///< g in simulation units acting along −y on system particles (0: off)
  bool simd = true;       ///< use the SIMD pair loop when one runs on this CPU (bit-identical per pair)
  /// Force this pair loop (tests and benchmarks: one of simd_kernels_here()); nullptr: the
  /// best one (`simd`) or the reference.
  const contact::KernelTable* kernel = nullptr;
  bool ledger = true;  ///< sum the losses (false only to measure their cost: bench/ab_force)
  /// Keep each pair's bridge event of the pass (ForceScratch::rec: event, and e_bf when
  /// bridges form apart; a rupture books the pair's ec_smax), for the bridge events
  /// (output.events). Off, the loop stores nothing more.
  bool record_events = false;
  /// Keep each pair's losses of the pass too (rec: damp_n, damp_t, slip, e_bb, e_bf with
  /// the events), for the per-particle shares of the losses (output.dissipation).
  bool record_losses = false;
  /// From this many particles the SIMD loop prefetches pair data and j records ahead: the
  /// 64-byte records (N of them) no longer fit in a 1–2 MiB L2 (docs/performance.md). It
  /// computes nothing differently; tests lower it to cover the path.
  std::size_t prefetch_min_particles = 16384;
};

}  // namespace wetdem

#pragma once
// What a pair kernel reads and writes, as plain pointers and numbers: the interface
// between the force pass (src/contact/force_pass.cpp, compiled for the build's baseline
// instruction set) and the pair loops compiled once per instruction set
// (src/contact/arch/*.cpp). Nothing here owns memory or uses the standard library's
// containers, so the per-instruction-set translation units share no inline code with the
// rest of the program. Plain: no SIMD, no law code (the laws are in pair_eval.hpp, which
// only the loops include).
#include <cstddef>
#include <cstdint>

#include "contact/force_params.hpp"
#include "contact/step_totals.hpp"
#include "neighbor/pair_flags.hpp"

namespace wetdem {

/// What the pair kernel reads of a particle, packed in one cache line so the SIMD
/// kernels load W particles with W vector loads and transpose them in registers
/// (on this hardware much faster than one gather per field).
struct alignas(64) HotParticle {
  double x, y, vx, vy, omega, r, pad0, pad1;
};

namespace contact {

struct KernelArgs {
  // particles: packed records (SIMD kernels and their remainder) and the arrays (reference)
  const HotParticle* hot = nullptr;
  const double *x = nullptr, *y = nullptr, *vx = nullptr, *vy = nullptr, *omega = nullptr, *d = nullptr;
  // pairs
  const std::int32_t *pi = nullptr, *pj = nullptr;
  const double *dsum_half = nullptr, *m_red = nullptr;
  const double *cap_f0 = nullptr, *cap_k = nullptr, *s_max = nullptr, *ec_smax = nullptr;
  double *xi = nullptr, *fdn = nullptr, *fdt = nullptr;
  std::uint8_t* flags = nullptr;
  // the scatter (contact/pair_loop.hpp, scatter_chunk): forces and torques of the
  // particles; the rows of a block are the particles [b·block_rows, (b+1)·block_rows); a
  // pair whose j lies in a later block leaves its share of j in its spill slot
  double *fx = nullptr, *fy = nullptr, *tq = nullptr;
  std::int32_t block_rows = 0;
  const std::int32_t* spill_slot = nullptr;
  double *spill_fx = nullptr, *spill_fy = nullptr, *spill_tq = nullptr;
  // laws and box
  PairLaws law;
  double lx = 0, ly = 0;
  bool periodic_x = false, periodic_y = false;
  bool lees_edwards = false;  ///< then periodic in x and y, with the images below
  double le_shift = 0, le_vx = 0, le_vy = 0;
  bool ledger = true;  ///< sum the losses (false only to measure their cost)
  // ForceParams::record_events: per pair, its bridge event (PairRecord::kFormed +
  // PairRecord::kRuptured), and e_bf when bridges form apart; record_losses: the pair's
  // own sums (PairList::own_*) to which the pass adds its dashpot and slip losses (the
  // terms the ledger sums). Null when off.
  double *rec_event = nullptr, *rec_e_bf = nullptr;
  double *rec_damp_n = nullptr, *rec_damp_t = nullptr, *rec_slip = nullptr;
  bool prefetch = false;  ///< prefetch pairs and j records ahead (large packs; contact/pair_loop.hpp)
};

/// One variant of the pair loop over the pairs [q0, q1) of a block.
using KernelFn = void (*)(const KernelArgs&, std::int32_t q0, std::int32_t q1, StepTotals& out);

/// Fill the packed records [lo, hi) from the particle arrays (r = 0.5 d).
using PackFn = void (*)(HotParticle* h, const double* x, const double* y, const double* vx, const double* vy,
                        const double* w, const double* d, std::size_t lo, std::size_t hi);

}  // namespace contact
}  // namespace wetdem

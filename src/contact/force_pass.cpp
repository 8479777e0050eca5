// The force pass (see force_pass.hpp for the phases and the energy accounting).
#include "contact/force_pass.hpp"

#include "contact/kernel_table.hpp"
#include "contact/laws/law_models.hpp"

#include <algorithm>
#include <cmath>
#include <optional>

#include "core/buffers.hpp"
#include "core/error.hpp"

#ifdef _OPENMP
#include <omp.h>
#endif

namespace wetdem {

void ForceScratch::resize(const PairList& pl) {
  const auto ns = static_cast<std::size_t>(pl.n_spill);
  // after every rebuild: in the memory of the last list's slots when it is enough
  buf::assign_with_room(spill_fx, ns, 0.0);
  buf::assign_with_room(spill_fy, ns, 0.0);
  buf::assign_with_room(spill_tq, ns, 0.0);
  block_totals.assign(pl.n_blocks(), StepTotals{});
}

void PairRecord::resize(std::size_t n_pairs, bool with_e_bf) {
  // zeros: a dry pass writes no event or e_bf
  buf::assign_with_room(event, n_pairs, 0.0);
  buf::assign_with_room(e_bf, with_e_bf ? n_pairs : 0, 0.0);
}

namespace contact {
// The instruction sets this build did not compile (CMake option WETDEM_SIMD) have no loop.
#if !WETDEM_SIMD_AVX512
const KernelTable* kernels_avx512() {
  return nullptr;
}
#endif
#if !WETDEM_SIMD_AVX2
const KernelTable* kernels_avx2() {
  return nullptr;
}
#endif
#if !WETDEM_SIMD_NEON
const KernelTable* kernels_neon() {
  return nullptr;
}
#endif
}  // namespace contact

namespace {

// The compiled SIMD loops that the running CPU can execute, best first (decided once).
std::vector<const contact::KernelTable*> find_simd_tables() {
  std::vector<const contact::KernelTable*> out;
#if defined(__x86_64__) || defined(__i386__)
  __builtin_cpu_init();
  if (contact::kernels_avx512() && __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512bw") &&
      __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("avx512cd"))
    out.push_back(contact::kernels_avx512());
  if (contact::kernels_avx2() && __builtin_cpu_supports("avx2")) out.push_back(contact::kernels_avx2());
#endif
  if (contact::kernels_neon()) out.push_back(contact::kernels_neon());
  return out;
}

const std::vector<const contact::KernelTable*>& simd_tables() {
  static const std::vector<const contact::KernelTable*> t = find_simd_tables();
  return t;
}

const contact::KernelTable* simd_table() {
  return simd_tables().empty() ? nullptr : simd_tables().front();
}

// The pair loop of `fp`: the one it names, else the best SIMD loop here (fp.simd), else the
// reference.
const contact::KernelTable* pair_loop_table(const ForceParams& fp) {
  const contact::KernelTable* t = fp.kernel ? fp.kernel : (fp.simd ? simd_table() : nullptr);
  return t ? t : contact::kernels_scalar();
}

contact::KernelArgs kernel_args(Particles& p, PairList& pl, const Domain& dom, const ForceParams& fp,
                                ForceScratch& sc) {
  contact::KernelArgs a;
  a.hot = sc.hot.data();
  a.x = p.x.data();
  a.y = p.y.data();
  a.vx = p.vx.data();
  a.vy = p.vy.data();
  a.omega = p.omega.data();
  a.d = p.d.data();
  a.pi = pl.i.data();
  a.pj = pl.j.data();
  a.dsum_half = pl.dsum_half.data();
  a.m_red = pl.m_red.data();
  a.cap_f0 = pl.cap_f0.data();
  a.cap_k = pl.cap_k.data();
  a.s_max = pl.s_max.data();
  a.ec_smax = pl.ec_smax.data();
  a.xi = pl.xi.data();
  a.fdn = pl.fdn.data();
  a.fdt = pl.fdt.data();
  a.flags = pl.flags.data();
  a.fx = p.fx.data();
  a.fy = p.fy.data();
  a.tq = p.tq.data();
  a.block_rows = pl.block_rows;
  a.spill_slot = pl.spill_slot.data();
  a.spill_fx = sc.spill_fx.data();
  a.spill_fy = sc.spill_fy.data();
  a.spill_tq = sc.spill_tq.data();
  a.law = fp.law;
  a.lx = dom.lx();
  a.ly = dom.ly();
  a.periodic_x = dom.periodic_x;
  a.periodic_y = dom.periodic_y;
  a.lees_edwards = dom.lees_edwards;
  a.le_shift = dom.le_shift;
  a.le_vx = dom.le_vx;
  a.le_vy = dom.le_vy;
  a.ledger = fp.ledger;
  a.prefetch = p.size() >= fp.prefetch_min_particles;
  if (fp.record_events || fp.record_losses) {
    // e_bf is 0 unless bridges form apart: only then is it kept
    const bool with_e_bf = fp.law.wet && fp.law.bridge.formation == capillary::Formation::distance;
    const std::size_t n_bf = with_e_bf ? pl.size() : 0;
    if (sc.rec.size() != pl.size() || sc.rec.e_bf.size() != n_bf || sc.rec.wet != fp.law.wet) {
      sc.rec.resize(pl.size(), with_e_bf);
      sc.rec.wet = fp.law.wet;
    }
    a.rec_event = sc.rec.event.data();
    if (n_bf) a.rec_e_bf = sc.rec.e_bf.data();
    if (fp.record_losses) {
      if (!pl.own_losses || pl.own_damp_n.size() != pl.size() || pl.own_damp_t.size() != pl.size() ||
          pl.own_slip.size() != pl.size())
        throw RuntimeError("force_pass: record_losses needs the pairs' own sums (PairList::own_losses)");
      a.rec_damp_n = pl.own_damp_n.data();
      a.rec_damp_t = pl.own_damp_t.data();
      a.rec_slip = pl.own_slip.data();
    }
  }
  return a;
}

// Block b: its pairs, whose forces the pair loop adds to the particles of the block
// (contact/pair_loop.hpp, scatter_chunk).
void block_pass(const PairList& pl, const contact::KernelArgs& a, contact::KernelFn kernel, ForceScratch& sc,
                std::size_t b) {
  kernel(a, pl.block_pair_begin[b], pl.block_pair_begin[b + 1], sc.block_totals[b]);
}

void spill_phase(Particles& p, const PairList& pl, const ForceScratch& sc, std::size_t b) {
  for (std::int32_t s = pl.spill_block_begin[b]; s < pl.spill_block_begin[b + 1]; ++s) {
    const auto slot = static_cast<std::size_t>(pl.spill_order[static_cast<std::size_t>(s)]);
    const auto k = static_cast<std::size_t>(pl.spill_target[slot]);
    p.fx[k] -= sc.spill_fx[slot];
    p.fy[k] -= sc.spill_fy[slot];
    p.tq[k] += sc.spill_tq[slot];
  }
}

// One pass over the blocks of core/parallel.hpp with a static schedule (the same blocks
// on the same thread as the integrator's loops): prepare, kernel + in-block scatter,
// then the spills into each block. Each phase ends at a barrier.
StepTotals run_pass(Particles& p, PairList& pl, const contact::KernelArgs& a, contact::KernelFn kernel,
                    ForceScratch& sc, int threads, const ForcePrep* prep) {
  const std::size_t n = p.size();
  const auto nb = static_cast<std::ptrdiff_t>(pl.n_blocks());
  const auto nbp = static_cast<std::ptrdiff_t>(par::n_blocks(n));
  const std::size_t rows = par::block_rows(n);
  if (threads > 1 && nb > 1) {
#pragma omp parallel num_threads(threads)
    {
      if (prep) {
#pragma omp for schedule(static)
        for (std::ptrdiff_t b = 0; b < nbp; ++b) {
          const std::size_t lo = static_cast<std::size_t>(b) * rows;
          prep->rows(lo, std::min(lo + rows, n));
        }
      }
#pragma omp for schedule(static)
      for (std::ptrdiff_t b = 0; b < nb; ++b) block_pass(pl, a, kernel, sc, static_cast<std::size_t>(b));
#pragma omp for schedule(static)
      for (std::ptrdiff_t b = 0; b < nb; ++b) spill_phase(p, pl, sc, static_cast<std::size_t>(b));
    }
  } else {
    if (prep) prep->rows(0, n);
    for (std::ptrdiff_t b = 0; b < nb; ++b) block_pass(pl, a, kernel, sc, static_cast<std::size_t>(b));
    for (std::ptrdiff_t b = 0; b < nb; ++b) spill_phase(p, pl, sc, static_cast<std::size_t>(b));
  }
  StepTotals tot;
  for (std::size_t b = 0; b < pl.n_blocks(); ++b) tot.add(sc.block_totals[b]);
  return tot;
}

}  // namespace

bool simd_kernel_available() {
  return simd_table() != nullptr;
}

std::vector<const contact::KernelTable*> simd_kernels_here() {
  return simd_tables();
}

const char* simd_kernel_name() {
  return simd_table() ? simd_table()->name : "scalar";
}

ForcePrep::ForcePrep(Particles& p, const ForceParams& fp, ForceScratch& sc)
    : p_(&p), gravity_(fp.gravity), pack_(pair_loop_table(fp)->pack) {
  if (pack_ && sc.hot.size() != p.size()) sc.hot.resize(p.size());
  hot_ = sc.hot.data();
}

void ForcePrep::rows(std::size_t lo, std::size_t hi) const {
  Particles& p = *p_;
  std::fill(p.fx.begin() + static_cast<std::ptrdiff_t>(lo), p.fx.begin() + static_cast<std::ptrdiff_t>(hi), 0.0);
  std::fill(p.fy.begin() + static_cast<std::ptrdiff_t>(lo), p.fy.begin() + static_cast<std::ptrdiff_t>(hi), 0.0);
  std::fill(p.tq.begin() + static_cast<std::ptrdiff_t>(lo), p.tq.begin() + static_cast<std::ptrdiff_t>(hi), 0.0);
  if (gravity_ != 0.0)
    for (std::size_t k = lo; k < std::min(hi, p.n_system); ++k) p.fy[k] = -p.m[k] * gravity_;
  if (pack_) pack_(hot_, p.x.data(), p.y.data(), p.vx.data(), p.vy.data(), p.omega.data(), p.d.data(), lo, hi);
}

StepTotals force_pass(Particles& p, PairList& pl, const Domain& dom, const ForceParams& fp, ForceScratch& sc,
                      bool sample, int threads, bool prepared) {
  if (sc.block_totals.size() != pl.n_blocks() || sc.spill_fx.size() != static_cast<std::size_t>(pl.n_spill))
    sc.resize(pl);
  const contact::KernelTable* table = pair_loop_table(fp);
  std::optional<ForcePrep> prep;
  if (!prepared)
    prep.emplace(p, fp, sc);
  else if (table->pack && sc.hot.size() != p.size())
    throw RuntimeError("force_pass: called as prepared, but no particle records were packed");
  const contact::KernelArgs a = kernel_args(p, pl, dom, fp, sc);
  const contact::KernelFn kernel =
      table->fn[dom.periodic() ? 1 : 0][fp.law.wet ? 1 : 0][sample ? 1 : 0][contact::law_choice(fp.law)];
  return run_pass(p, pl, a, kernel, sc, threads, prep ? &*prep : nullptr);
}

}  // namespace wetdem

// Google Benchmark micro-benchmarks of the step stages on the compressed default shear
// cell (wet and dry): neighbour build, force pass, integration, ledger. The per-stage
// times of whole runs come from wetdem_bench. BM_Triad measures the machine: the memory
// bandwidth one core gets from each cache level and from memory, the floor of the large
// packs' stages (docs/performance.md). Not a test: it asserts nothing.
#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

#include "diag/energy.hpp"
#include "integrate/velocity_verlet.hpp"
#include "scenario/shear_cell_scenario.hpp"
#include "scenarios.hpp"

using namespace wetdem;

namespace {

Simulation& cell(bool wet) {
  static std::unique_ptr<Simulation> s[2];
  auto& p = s[wet ? 1 : 0];
  if (!p) {
    p = std::make_unique<Simulation>(bench::cell_config(1.0, wet, {"output.progress=false"}));
    bench::compress(*p, 400000);
    for (int k = 0; k < 2000; ++k) p->step();  // into the shear
  }
  return *p;
}

void BM_NeighborBuild(benchmark::State& st) {
  Simulation& sim = cell(st.range(0));
  for (auto _ : st) sim.rebuild();
  st.counters["pairs"] = static_cast<double>(sim.pairs().size());
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(sim.particles().size()));
}

void BM_ForcePass(benchmark::State& st) {
  Simulation& sim = cell(st.range(0));
  ForceScratch sc;
  Particles p = sim.particles();
  PairList pl = sim.pairs();
  ForceParams fp = sim.force_params();
  for (auto _ : st) {
    StepTotals t = force_pass(p, pl, sim.domain(), fp, sc, false, 1);
    benchmark::DoNotOptimize(t);
  }
  st.counters["pairs"] = static_cast<double>(pl.size());
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(p.size()));
}

void BM_Integrate(benchmark::State& st) {
  Simulation& sim = cell(st.range(0));
  Particles p = sim.particles();
  for (auto _ : st) {
    half_kick(p, 1e-12);
    drift(p, 1e-12);
    half_kick(p, 1e-12);
    benchmark::ClobberMemory();
  }
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(p.size()));
}

void BM_Ledger(benchmark::State& st) {
  // what the ledger stage does every step: wall work and servo from the wall forces
  Simulation& sim = cell(st.range(0));
  Particles p = sim.particles();
  ShearProtocol pr = as_shear_cell(sim.scenario()).protocol_state();
  for (auto _ : st) {
    double w = pr.after_force(p, true);
    benchmark::DoNotOptimize(w);
  }
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(p.size()));
}

void BM_StoredEnergies(benchmark::State& st) {
  // evaluated only at output steps and cycle ends
  Simulation& sim = cell(st.range(0));
  for (auto _ : st) {
    Stored s = sim.stored();
    benchmark::DoNotOptimize(s);
  }
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(sim.particles().size()));
}

void BM_Step(benchmark::State& st) {
  Simulation& sim = cell(st.range(0));
  sim.timers().set_enabled(false);
  for (auto _ : st) sim.step();
  st.SetItemsProcessed(st.iterations() * static_cast<std::int64_t>(sim.particles().size()));
}

// STREAM's triad a = b + s c over three arrays of range(0) doubles each (24 bytes per
// element counted, STREAM's convention: the write-allocate read of `a` comes on top).
void BM_Triad(benchmark::State& st) {
  const auto n = static_cast<std::size_t>(st.range(0));
  std::vector<double> a(n, 0.0), b(n, 1.0), c(n, 2.0);
  const double s = 1.0000001;
  for (auto _ : st) {
    double* __restrict pa = a.data();
    const double* __restrict pb = b.data();
    const double* __restrict pc = c.data();
    for (std::size_t k = 0; k < n; ++k) pa[k] = pb[k] + s * pc[k];
    benchmark::ClobberMemory();
  }
  st.SetBytesProcessed(st.iterations() * static_cast<std::int64_t>(24 * n));
}

}  // namespace

BENCHMARK(BM_Triad)->Arg(1 << 12)->Arg(1 << 16)->Arg(1 << 20)->Arg(1 << 22)->Arg(1 << 25);
BENCHMARK(BM_Triad)->Arg(1 << 20)->Arg(1 << 25)->Threads(2)->UseRealTime();  // what two cores share
BENCHMARK(BM_NeighborBuild)->Arg(0)->Arg(1);
BENCHMARK(BM_ForcePass)->Arg(0)->Arg(1);
BENCHMARK(BM_Integrate)->Arg(1);
BENCHMARK(BM_Ledger)->Arg(1);
BENCHMARK(BM_StoredEnergies)->Arg(0)->Arg(1);
BENCHMARK(BM_Step)->Arg(0)->Arg(1);
BENCHMARK_MAIN();

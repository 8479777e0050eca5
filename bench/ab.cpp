// A/B timing of two force-pass variants on the compressed default cell, interleaved in one
// process (this machine's speed drifts by ±30 % over seconds: only interleaved
// comparisons mean something). Developer tool: edit the two ForceParams to compare other
// variants. `ab_force [dry|wet]` compares the scalar reference loop with the best SIMD
// loop of this CPU, `ab_force [dry|wet] avx2` (or avx512, neon) with that one, and
// `ab_force [dry|wet] ledger` the cost of the energy ledger inside the SIMD loop, and
// `ab_force wet events` that of keeping each pair's bridge event (output.events), and
// `ab_force [dry|wet] losses` that of keeping each pair's losses (output.dissipation,
// output.profiles).
// (Against the previous build: bench/ab_builds.py.)
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

#include "contact/kernel_table.hpp"
#include "scenarios.hpp"

using namespace wetdem;

int main(int argc, char** argv) {
  const bool wet = argc > 1 && std::string(argv[1]) == "wet";
  Simulation sim(bench::cell_config(1.0, wet, {"output.progress=false"}));
  bench::compress(sim, 400000);
  for (int k = 0; k < 2000; ++k) sim.step();
  Particles p = sim.particles();
  PairList pl = sim.pairs();
  ForceScratch sc;
  ForceParams a = sim.force_params(), b = sim.force_params();
  const std::string what = argc > 2 ? argv[2] : "";
  const bool ledger_ab = what == "ledger", events_ab = what == "events", losses_ab = what == "losses";
  if (losses_ab) {
    a.record_losses = a.record_events = false;  // variant A: the loop keeps no per-pair record
    b.record_losses = true;                     // variant B: it adds the losses to the pairs' own sums and
    b.record_events = true;                     // keeps the events (the outputs' loop)
    pl.own_losses = true;
    for (auto* v : own_loss_arrays(pl)) v->assign(pl.size(), 0.0);
  } else if (events_ab) {
    a.record_events = false;  // variant A: the loop stores no per-pair event
    b.record_events = true;   // variant B: it does (output.events)
  } else if (ledger_ab) {
    a.ledger = false;  // variant A: the SIMD loop without the loss sums
    b.ledger = true;   // variant B: with them (what runs)
  } else {
    a.simd = false;  // variant A: the scalar reference loop
    b.simd = true;   // variant B: the best SIMD loop, or the one named
    for (const auto* k : simd_kernels_here())
      if (what == k->name) b.kernel = k;
    if (!what.empty() && !b.kernel) {
      std::fprintf(stderr, "ab_force: no SIMD loop '%s' runs here (built with WETDEM_SIMD?)\n", what.c_str());
      return 2;
    }
  }
  const char* b_name = losses_ab   ? "losses kept"
                       : events_ab ? "events kept"
                       : ledger_ab ? "with ledger"
                                   : (b.kernel ? b.kernel->name : simd_kernel_name());
  std::vector<double> ta, tb;
  for (int round = 0; round < 200; ++round) {
    for (int v = 0; v < 2; ++v) {
      const ForceParams& fp = v ? b : a;
      const auto t0 = std::chrono::steady_clock::now();
      for (int k = 0; k < 200; ++k) force_pass(p, pl, sim.domain(), fp, sc, false, 1);
      const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / 200;
      (v ? tb : ta).push_back(us);
    }
  }
  auto stat = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return std::make_pair(v.front(), v[v.size() / 2]);
  };
  const auto [amin, amed] = stat(ta);
  const auto [bmin, bmed] = stat(tb);
  std::printf("%s force pass: A (%s) min %.2f median %.2f us | B (%s) min %.2f median %.2f us | B/A median %.3f\n",
              wet ? "wet" : "dry",
              losses_ab   ? "no records"
              : events_ab ? "no events"
              : ledger_ab ? "no ledger"
                          : "scalar loop",
              amin, amed, b_name, bmin, bmed, bmed / amed);
}

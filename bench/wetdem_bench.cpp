// Whole-run benchmark: build a scenario, bring it to its working state, run STEPS steps
// and print one line with ns per particle-step, ms per stage and the state hash (so speed
// and determinism are checked together, Jolt's habit). Not a test: it asserts nothing.
//
//   wetdem_bench [cell|cell_dry] [scale=1] [steps=20000] [threads=1] [key=value ...]
//   e.g. wetdem_bench cell 100 2000 2    (a cell of ~55k system particles on 2 threads)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "scenarios.hpp"

using namespace wetdem;

int main(int argc, char** argv) {
  const std::string kind = argc > 1 ? argv[1] : "cell";
  const double scale = argc > 2 ? std::atof(argv[2]) : 1.0;
  const long steps = argc > 3 ? std::atol(argv[3]) : 20000;
  const int threads = argc > 4 ? std::atoi(argv[4]) : 1;
  std::vector<std::string> extra = {"output.progress=false"};
  for (int k = 5; k < argc; ++k) extra.push_back(argv[k]);
  const bool wet = kind == "cell";
  Simulation sim(bench::cell_config(scale, wet, extra));
  sim.set_threads(threads);
  bench::compress(sim, 400000);
  const auto t0 = std::chrono::steady_clock::now();
  for (long k = 0; k < steps; ++k) {
    sim.step();
    if (sim.finished()) break;
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double n = static_cast<double>(sim.particles().size());
  std::printf("%s scale=%g N=%zu (system %zu) steps=%ld threads=%d phase=%s ns/particle-step=%.2f", kind.c_str(), scale,
              sim.particles().size(), sim.particles().n_system, steps, threads, phase_name(sim.phase()),
              s * 1e9 / (n * static_cast<double>(steps)));
  for (std::size_t st = 0; st < static_cast<std::size_t>(Stage::count); ++st)
    std::printf(" %s=%.6fms", stage_name(static_cast<Stage>(st)),
                sim.timers().seconds(static_cast<Stage>(st)) * 1e3 / static_cast<double>(steps) * 1.0);
  std::printf(" pairs=%zu contacts=%lld bridges=%lld builds=%lld hash=%016llx\n", sim.pairs().size(),
              static_cast<long long>(sim.stored().n_contacts), static_cast<long long>(sim.stored().n_bridges),
              static_cast<long long>(sim.neighbor().stats().builds), static_cast<unsigned long long>(sim.state_hash()));
  return 0;
}

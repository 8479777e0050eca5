#include "run/progress.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <unistd.h>

#include "run/scenario.hpp"
#include "sim/simulation.hpp"
#include "wetdem_version.hpp"

namespace wetdem::run {

Progress::Progress(bool quiet, const Simulation& sim)
    : quiet_(quiet), plain_(::isatty(STDERR_FILENO) == 0), last_(clock::now()), last_step_(sim.step_count()) {}

void Progress::banner(const Simulation& sim, const SimConfig& cfg, const std::string& out, bool resumed) const {
  if (quiet_) return;
  const auto& p = sim.particles();
  std::fprintf(stderr, "wetdem %s: %s, %zu system + %zu wall particles, dt = %g, output in %s/%s\n",
               WETDEM_VERSION_FULL, sim.scenario().type(), p.n_system, p.size() - p.n_system, cfg.dt, out.c_str(),
               resumed ? " (resumed)" : "");
  if (const ScenarioReport* r = sim.scenario().report(); r && !r->shortened_banner().empty())
    std::fprintf(stderr, "%s\n", r->shortened_banner().c_str());
}

std::string eta_text(const Simulation& sim, const SimConfig& cfg, double rate) {
  (void)cfg;  // the scenario answers: its cycles left
  const std::int64_t s = sim.step_count();
  if (!has_cycles(sim)) return fmt::format("{:.0f} s", static_cast<double>(sim.end_step() - s) / std::max(rate, 1.0));
  const std::int64_t left_cycles = sim.scenario().cycles()->cycles_left();
  if (left_cycles < 0) return "?";
  const CycleClock& clock = *sim.clock();
  const std::int64_t in_cycle = clock.offset_in_cycle(s);
  const double left =
      static_cast<double>(left_cycles) * static_cast<double>(clock.steps_per_cycle()) - static_cast<double>(in_cycle);
  return fmt::format("≤ {:.0f} s", std::max(0.0, left / std::max(rate, 1.0)));
}

void Progress::tick(const Simulation& sim, const SimConfig& cfg, bool done) {
  if (quiet_) return;
  const auto now = clock::now();
  const double since = std::chrono::duration<double>(now - last_).count();
  // a terminal redraws one line every 2 s; a log gets a plain line every 30 s
  if (!(since > (plain_ ? 30.0 : 2.0) || done)) return;
  const std::int64_t s = sim.step_count();
  const double rate = static_cast<double>(s - last_step_) / std::max(since, 1e-9);
  const std::string eta = eta_text(sim, cfg, rate);
  std::fprintf(stderr,
               plain_ ? "[%-11s] cycle %3lld  t = %-11.6g  %9.0f steps/s  left %s\n"
                      : "\r[%-11s] cycle %3lld  t = %-11.6g  %9.0f steps/s  left %s     ",
               phase_name(sim.phase()), static_cast<long long>(sim.cycle()), sim.time(), rate, eta.c_str());
  if (done && !plain_) std::fprintf(stderr, "\n");
  last_ = now;
  last_step_ = s;
}

void Progress::interrupted(int sig, std::int64_t step, const std::string& out) const {
  if (quiet_) return;
  std::fprintf(stderr, "\nstopped by signal %d at step %lld; checkpoint written; resume with: wetdem run --resume %s\n",
               sig, static_cast<long long>(step), out.c_str());
}

namespace {

double number(const io::JsonDoc& j, const char* key) {
  const auto it = j.find(key);
  return it != j.end() && it->is_number() ? it->get<double>() : std::nan("");
}

std::string pm(double mean, double err) {
  if (!std::isfinite(mean)) return "n/a";
  return std::isfinite(err) ? fmt::format("{:>11.4g} ± {:<10.2g}", mean, err)
                            : fmt::format("{:>11.4g} ± {:<10}", mean, "n/a");
}

}  // namespace

std::string result_text(const io::JsonDoc& summary, bool builtin_default) {
  std::string s;
  const auto m = summary.find("measure");
  if (m != summary.end() && m->contains("per_cycle") && m->value("cycles", 0) > 0) {
    const io::JsonDoc& pc = (*m)["per_cycle"];
    const std::int64_t n = m->value("cycles", std::int64_t{0});
    s += fmt::format("result over {} measure cycle{} (mean ± standard error of the cycle values{}):\n", n,
                     n == 1 ? "" : "s", n < 2 ? "; one cycle gives no error" : "");
    struct Row {
      const char* label;
      const char* col;
      bool per_particle;
      const char* unit;
      bool box_only = false;  ///< only a sheared box's (its p is σyy; the shear cell's is P_cf)
    };
    for (const Row& r :
         {Row{"P_cf", "p_cf", false, "pressure (cycle mean of the confining pressure)"},
          Row{"mu_eff", "mu_eff", false, "– (−σxy/σyy of the cycle means)"},
          Row{"p", "syy", false, "pressure (cycle mean of σyy)", true}, Row{"shear rate", "shear_rate", false, "1/τc"},
          Row{"I", "inertial_number", false, "– (inertial number)"},
          Row{"Co", "cohesion_number", false, "– (cohesion number, 0 dry)"},
          Row{"strain", "strain", false, "– (γ at the cycle ends)"},
          Row{"E_diss", "e_diss", true, "energy per particle per cycle"},
          Row{"E_bb", "e_bb", true, "energy per particle per cycle (bridge rupture)"},
          Row{"E_l", "e_l_balance", true, "energy per particle per cycle (contact losses)"},
          Row{"residual", "residual", true, "energy per particle per cycle (E_l balance − measured)"}}) {
      if (!pc.contains(r.col) || (r.box_only && !pc.contains("mu_eff"))) continue;
      const io::JsonDoc& c = pc[r.col];
      s += fmt::format("  {:<11}{}  {}\n", r.label,
                       pm(number(c, r.per_particle ? "mean_per_particle" : "mean"),
                          number(c, r.per_particle ? "stderr_per_particle" : "stderr")),
                       r.unit);
    }
  }
  const auto ph = summary.find("phases");
  if (ph != summary.end())
    for (const auto& p : *ph) {
      const std::string reason = p.value("reason", std::string());
      if (reason.find("reached") == std::string::npos) continue;
      if (builtin_default) {
        s += fmt::format(
            "NOTE: phase {} ended at its limit ({}), as the built-in default's shortened protocol does by design; "
            "a converged pack needs a longer protocol (examples/paper_wet.toml)\n",
            p.value("phase", std::string("?")), reason);
        continue;
      }
      s += fmt::format(
          "WARNING: phase {} ended at its limit ({}) instead of converging: the pack may not be stationary "
          "when measured; raise the limit or check the tolerance (docs/config.md, [protocol])\n",
          p.value("phase", std::string("?")), reason);
    }
  return s;
}

void Progress::finished(const Simulation& sim, const io::JsonDoc& summary, double wall_seconds,
                        const std::string& out) const {
  if (quiet_) return;
  std::fputs(result_text(summary, builtin_default_).c_str(), stderr);
  const long long steps = static_cast<long long>(sim.step_count());
  if (has_cycles(sim) && sim.phase() != Phase::done)
    std::fprintf(stderr,
                 "stopped at time.t_end = %g (step %lld, phase %s, cycle %lld) before the protocol finished: "
                 "not a complete run; %.1f s; outputs in %s/\n",
                 sim.time(), steps, phase_name(sim.phase()), static_cast<long long>(sim.cycle()), wall_seconds,
                 out.c_str());
  else
    std::fprintf(stderr, "done: %lld steps in %.1f s; outputs in %s/\n", steps, wall_seconds, out.c_str());
}

}  // namespace wetdem::run

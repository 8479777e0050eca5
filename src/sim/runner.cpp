#include "sim/runner.hpp"

#include <fmt/format.h>

#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <limits>
#include <sstream>

#include "core/error.hpp"
#include "io/files.hpp"
#include "io/particle_csv.hpp"
#include "io/snapshot.hpp"
#include "sim/checkpoint.hpp"
#include "sim/simulation.hpp"

namespace wetdem {

namespace {

volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int sig) { g_signal = sig; }

using clock_t_ = std::chrono::steady_clock;

const std::vector<std::string> kTimeseries = {
    "t", "step", "phase", "cycle", "alpha", "e_kin", "e_kin_rot", "e_el_n", "e_el_t", "e_cap", "e_cap_overlap",
    "e_grav", "e_w", "e_bb", "e_damp_n", "e_damp_t", "e_slip", "e_l_direct", "e_l_balance", "residual",
    "n_contacts", "n_bridges", "n_formed", "n_ruptured", "p1", "p2", "p_cf", "p_stress", "sxx", "sxy", "syy", "gap",
    "top_y", "top_vy", "top_fy", "bottom_y", "bottom_vy", "bottom_fy"};

std::string timeseries_row(const Simulation& sim, const Sample& s) {
  const Stored st = sim.stored();
  const Ledger& L = sim.ledger();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double dstored = st.total() - sim.stored_at_start().total();
  const double e_l_bal = L.e_w - dstored - L.e_bb;
  io::CsvRow r;
  r.add(sim.time()).add(sim.step_count()).add(std::string(phase_name(sim.phase()))).add(sim.cycle());
  r.add(sim.alpha() * 180.0 / 3.14159265358979323846);
  r.add(st.e_kin()).add(st.e_kin_rot).add(st.e_el_n).add(st.e_el_t).add(st.e_cap).add(st.e_cap_overlap).add(st.e_grav);
  r.add(L.e_w).add(L.e_bb).add(L.damp_n).add(L.damp_t).add(L.slip).add(L.e_l_direct()).add(e_l_bal).add(e_l_bal - L.e_l_direct());
  r.add(st.n_contacts).add(st.n_bridges).add(L.formed).add(L.ruptured);
  r.add(s.p1).add(s.p2).add(s.p_cf).add(s.p_stress).add(s.sxx).add(s.sxy).add(s.syy).add(s.gap);
  if (sim.is_shear_cell()) {
    const auto& top = sim.protocol().walls[1];
    const auto& bot = sim.protocol().walls[0];
    r.add(top.base).add(top.vel).add(top.force_y).add(bot.base).add(bot.vel).add(bot.force_y);
  } else {
    for (int k = 0; k < 6; ++k) r.add(nan);
  }
  return r.str();
}

struct MeasureStats {
  std::vector<std::vector<double>> rows;
};

std::string summary_json(const Simulation& sim, const SimConfig& c, const std::string& status, double wall_s,
                         std::int64_t steps_this_process, double wall_this_process, const std::vector<CycleRow>& measure,
                         int threads, const std::string& message) {
  io::Json j;
  j.begin_object();
  j.kv("wetdem_version", WETDEM_VERSION);
  j.kv("status", status);
  if (!message.empty()) j.kv("message", message);
  j.kv("scenario", c.scenario);
  const bool shortened = c.scenario == "shear_cell" &&
                         (std::fabs(c.period - SimConfig::paper_period()) > 1e-6 * SimConfig::paper_period() || c.measure_cycles < 15);
  j.kv("shortened", shortened);
  if (shortened)
    j.kv("shortened_note", fmt::format("protocol.period = {} (paper {:.6g}), protocol.measure_cycles = {} (paper 15): "
                                       "a shortened protocol; see examples/paper_wet.toml for the paper's",
                                       c.period, SimConfig::paper_period(), c.measure_cycles));
  const auto& p = sim.particles();
  j.kv("steps", sim.step_count());
  j.kv("t", sim.time());
  j.kv("dt", c.dt);
  j.kv("n_system", static_cast<std::int64_t>(p.n_system));
  j.kv("n_particles", static_cast<std::int64_t>(p.size()));
  j.kv("threads", threads);
  j.kv("wall_seconds", wall_s);
  const double denom = static_cast<double>(steps_this_process) * static_cast<double>(p.size());
  j.kv("ns_per_particle_step", steps_this_process > 0 ? wall_this_process * 1e9 / denom : std::nan(""));
  j.kv("ns_per_system_particle_step",
       steps_this_process > 0 ? wall_this_process * 1e9 / (static_cast<double>(steps_this_process) * static_cast<double>(p.n_system)) : std::nan(""));
  j.kv("state_hash", fmt::format("{:016x}", sim.state_hash()));
  j.begin_object("derived");
  j.kv("kn_sim", c.kn);
  j.kv("kt_sim", c.kt);
  j.kv("eta_n", c.eta_n);
  j.kv("eta_t", c.eta_t);
  j.kv("mu", c.mu);
  j.kv("sigma_sim", c.sigma_sim);
  j.kv("tau_c_seconds", c.tau_c_s);
  j.kv("m_bar_kg", c.mass_kg);
  j.kv("g_sim", c.g_sim);
  if (sim.is_shear_cell()) {
    j.kv("steps_per_cycle", sim.protocol().steps_per_cycle());
    j.kv("period_effective", sim.protocol().period_effective());
    j.kv("lx", sim.geometry().lx);
  }
  j.end_object();
  const Ledger& L = sim.ledger();
  const Stored st = sim.stored();
  j.begin_object("ledger");
  j.kv("e_w", L.e_w);
  j.kv("e_bb", L.e_bb);
  j.kv("e_damp_n", L.damp_n);
  j.kv("e_damp_t", L.damp_t);
  j.kv("e_slip", L.slip);
  j.kv("e_l_direct", L.e_l_direct());
  const double e_l_bal = L.e_w - (st.total() - sim.stored_at_start().total()) - L.e_bb;
  j.kv("e_l_balance", e_l_bal);
  j.kv("residual", e_l_bal - L.e_l_direct());
  j.kv("n_formed", L.formed);
  j.kv("n_ruptured", L.ruptured);
  j.end_object();
  j.begin_object("stored_final");
  j.kv("e_kin", st.e_kin());
  j.kv("e_kin_rot", st.e_kin_rot);
  j.kv("e_el_n", st.e_el_n);
  j.kv("e_el_t", st.e_el_t);
  j.kv("e_cap", st.e_cap);
  j.kv("e_cap_overlap", st.e_cap_overlap);
  j.kv("e_grav", st.e_grav);
  j.kv("n_contacts", st.n_contacts);
  j.kv("n_bridges", st.n_bridges);
  j.end_object();
  if (sim.is_shear_cell()) {
    j.begin_array("phases");
    for (const auto& h : sim.protocol().history()) {
      j.begin_object();
      j.kv("phase", phase_name(h.phase));
      j.kv("start_step", h.start_step);
      j.kv("end_step", h.end_step);
      j.kv("cycles", h.cycles);
      j.kv("reason", h.reason);
      j.end_object();
    }
    j.end_array();
    // averages over the measure cycles: mean and standard error, totals and per particle
    j.begin_object("measure");
    j.kv("cycles", static_cast<std::int64_t>(measure.size()));
    const auto& cols = CycleStats::cycle_columns();
    const double ns = static_cast<double>(p.n_system);
    j.begin_object("per_cycle");
    for (std::size_t k = 0; k < cols.size(); ++k) {
      if (cols[k] == "phase" || cols[k] == "cycle" || cols[k] == "start_step" || cols[k] == "end_step") continue;
      double sum = 0, sq = 0;
      std::size_t n = 0;
      for (const auto& r : measure) {
        const double v = CycleStats::cycle_values(r)[k];
        if (!std::isfinite(v)) continue;
        sum += v;
        ++n;
      }
      const double mean = n ? sum / static_cast<double>(n) : std::nan("");
      for (const auto& r : measure) {
        const double v = CycleStats::cycle_values(r)[k];
        if (std::isfinite(v)) sq += (v - mean) * (v - mean);
      }
      const double se = n > 1 ? std::sqrt(sq / static_cast<double>(n - 1) / static_cast<double>(n)) : std::nan("");
      j.begin_object(cols[k]);
      j.kv("mean", mean);
      j.kv("stderr", se);
      j.kv("mean_per_particle", mean / ns);
      j.kv("stderr_per_particle", se / ns);
      j.end_object();
    }
    j.end_object();
    j.end_object();
  }
  j.begin_object("timers_seconds");
  for (std::size_t s = 0; s < static_cast<std::size_t>(Stage::count); ++s)
    j.kv(stage_name(static_cast<Stage>(s)), sim.timers().seconds(static_cast<Stage>(s)));
  j.end_object();
  j.kv("neighbor_builds", sim.neighbor().stats().builds);
  j.end_object();
  return j.str();
}

std::vector<CycleRow> read_measure_rows(const std::string& cycles_path) {
  // cycles.csv rows of the measure phase, re-read on resume so the summary covers all
  std::vector<CycleRow> out;
  if (!io::file_exists(cycles_path)) return out;
  std::istringstream in(io::read_file(cycles_path));
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::size_t a = 0;
    for (std::size_t k = 0; k <= line.size(); ++k)
      if (k == line.size() || line[k] == ',') {
        f.push_back(line.substr(a, k - a));
        a = k + 1;
      }
    if (f.size() != CycleStats::cycle_columns().size() || f[1] != "measure") continue;
    CycleRow r;
    r.phase = Phase::measure;
    auto d = [&](std::size_t k) { return std::strtod(f[k].c_str(), nullptr); };
    r.cycle = std::strtoll(f[0].c_str(), nullptr, 10);
    r.start_step = std::strtoll(f[2].c_str(), nullptr, 10);
    r.end_step = std::strtoll(f[3].c_str(), nullptr, 10);
    double* fields[] = {&r.p1, &r.p2, &r.p_cf, &r.p_stress, &r.sxx, &r.sxy, &r.syy, &r.gap, &r.e_w, &r.de_kin,
                        &r.de_el, &r.de_cap, &r.de_grav, &r.e_bb, &r.e_l_balance, &r.e_l_direct, &r.e_diss,
                        &r.residual, &r.e_damp_n, &r.e_damp_t, &r.e_slip, &r.de_el_n, &r.de_el_t, &r.de_kin_rot};
    for (std::size_t k = 0; k < 24; ++k) *fields[k] = d(4 + k);
    r.n_formed = std::strtoll(f[28].c_str(), nullptr, 10);
    r.n_ruptured = std::strtoll(f[29].c_str(), nullptr, 10);
    r.mean_bridges = d(30);
    r.mean_contacts = d(31);
    r.d2min_mean = d(32);
    out.push_back(r);
  }
  return out;
}

}  // namespace

const std::vector<std::string>& timeseries_columns() { return kTimeseries; }

int run_simulation(const config::Tree& tree_in, const RunOptions& opt) {
  namespace fs = std::filesystem;
  const std::string out = opt.out_dir;
  const std::string ck_path = out + "/checkpoint.bin";
  config::Tree tree = tree_in;
  RunnerState rs;
  if (opt.resume) {
    rs = read_checkpoint_header(ck_path);
    tree = config::Tree{};
    config::parse_toml(rs.config_text, ck_path + " (config)", tree);
  }
  const SimConfig cfg = resolve(tree);
  const std::string cfg_text = config::render(tree, resolved_extras(cfg));
  Simulation sim(cfg);  // InputErrors (bad particle file, dt too large) surface here, before any output
  sim.set_threads(opt.threads);
  io::make_dirs(out);
  if (opt.resume) {
    load_checkpoint(ck_path, sim, rs);
  } else {
    rs = RunnerState{};
    rs.config_text = cfg_text;
  }

  const bool cell = sim.is_shear_cell();
  const bool quiet = opt.quiet || !cfg.progress;
  io::StreamFile ts, cyc, bins;
  ts.open(out + "/timeseries.csv", opt.resume ? rs.off_timeseries : 0);
  if (!opt.resume) ts.write(io::csv_header(kTimeseries));
  if (cell) {
    cyc.open(out + "/cycles.csv", opt.resume ? rs.off_cycles : 0);
    bins.open(out + "/alpha_bins.csv", opt.resume ? rs.off_bins : 0);
    if (!opt.resume) {
      cyc.write(io::csv_header(CycleStats::cycle_columns()));
      bins.write(io::csv_header(CycleStats::bin_columns()));
    }
  }
  SnapshotWriter snaps(out, cfg.snapshot_format);
  if (cfg.snapshot_every > 0) snaps.open(opt.resume, rs.snapshot_count, rs.off_snap_index, rs.off_dump);
  std::vector<CycleRow> measure = opt.resume ? read_measure_rows(out + "/cycles.csv.partial") : std::vector<CycleRow>{};
  if (!opt.resume) {
    io::write_atomic(out + "/config.toml", cfg_text);
    ts.write(timeseries_row(sim, sim.make_sample(sim.last_totals())));
    if (cfg.snapshot_every > 0) snaps.write(sim);
  }

  if (!quiet) {
    std::fprintf(stderr, "wetdem %s: %s, %zu system + %zu wall particles, dt = %g, output in %s/%s\n", WETDEM_VERSION,
                 cfg.scenario.c_str(), sim.particles().n_system, sim.particles().size() - sim.particles().n_system, cfg.dt,
                 out.c_str(), opt.resume ? " (resumed)" : "");
    if (cell && (std::fabs(cfg.period - SimConfig::paper_period()) > 1e-6 * SimConfig::paper_period() || cfg.measure_cycles < 15))
      std::fprintf(stderr,
                   "NOTE: shortened protocol (period T = %g vs the paper's %.6g; %lld measure cycles vs 15). "
                   "examples/paper_wet.toml runs the paper's protocol.\n",
                   cfg.period, SimConfig::paper_period(), static_cast<long long>(cfg.measure_cycles));
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  g_signal = 0;

  const auto t0 = clock_t_::now();
  auto last_progress = t0;
  std::int64_t last_progress_step = sim.step_count();
  const std::int64_t start_step = sim.step_count();
  auto elapsed = [&] { return std::chrono::duration<double>(clock_t_::now() - t0).count(); };

  auto checkpoint = [&] {
    ts.flush();
    if (cell) {
      cyc.flush();
      bins.flush();
    }
    rs.off_timeseries = ts.offset();
    rs.off_cycles = cell ? cyc.offset() : 0;
    rs.off_bins = cell ? bins.offset() : 0;
    snaps.flush();
    rs.snapshot_count = snaps.count();
    rs.off_snap_index = snaps.index_offset();
    rs.off_dump = snaps.dump_offset();
    const double saved = rs.wall_seconds;
    rs.wall_seconds = saved + elapsed();
    write_checkpoint(ck_path, sim, rs);
    rs.wall_seconds = saved;
  };
  auto write_summary = [&](const std::string& status, const std::string& msg) {
    io::write_atomic(out + "/summary.json", summary_json(sim, cfg, status, rs.wall_seconds + elapsed(),
                                                         sim.step_count() - start_step, elapsed(), measure, opt.threads, msg));
  };

  try {
    bool done = sim.finished();
    while (!done) {
      StepEvents ev = sim.step();
      const std::int64_t s = sim.step_count();
      {
        StageScope sc(sim.timers(), Stage::output);
        if (ev.cycle_ended) {
          cyc.write(CycleStats::cycle_csv_row(ev.cycle_row));
          for (const auto& b : ev.bin_rows) bins.write(CycleStats::bin_csv_row(b));
          if (ev.cycle_row.phase == Phase::measure) measure.push_back(ev.cycle_row);
        }
        done = ev.done || sim.finished();
        if (s % cfg.output_every == 0 || done) ts.write(timeseries_row(sim, ev.sampled ? ev.sample : sim.make_sample(sim.last_totals())));
        if (cfg.snapshot_every > 0 && (s % cfg.snapshot_every == 0 || done)) snaps.write(sim);
      }
      if (s % cfg.health_every == 0 || done) sim.check_health();
      if (!done && cfg.checkpoint_every > 0 && s % cfg.checkpoint_every == 0) checkpoint();
      if (g_signal) {
        checkpoint();
        write_summary("interrupted", fmt::format("stopped by signal {} at step {}; resume with: wetdem run --resume {}",
                                                 static_cast<int>(g_signal), s, out));
        if (!quiet) std::fprintf(stderr, "\nstopped by signal %d at step %lld; checkpoint written; resume with: wetdem run --resume %s\n",
                                 static_cast<int>(g_signal), static_cast<long long>(s), out.c_str());
        return 128 + static_cast<int>(g_signal);
      }
      if (!quiet) {
        const auto now = clock_t_::now();
        const double since = std::chrono::duration<double>(now - last_progress).count();
        if (since > 2.0 || done) {
          const double rate = static_cast<double>(s - last_progress_step) / since;
          std::string eta = "?";
          if (cell && sim.phase() != Phase::compress) {
            const ShearProtocol& pr = sim.protocol();
            std::int64_t left_cycles = cfg.measure_cycles;
            if (sim.phase() == Phase::shear_servo) left_cycles += cfg.servo_max_cycles + cfg.fixed_max_cycles;
            if (sim.phase() == Phase::shear_fixed) left_cycles += cfg.fixed_max_cycles;
            const std::int64_t in_cycle = (s - pr.shear_start()) % pr.steps_per_cycle();
            const double left = static_cast<double>(left_cycles) * static_cast<double>(pr.steps_per_cycle()) - static_cast<double>(in_cycle);
            eta = fmt::format("≤ {:.0f} s", std::max(0.0, left / std::max(rate, 1.0)));
          } else if (!cell) {
            eta = fmt::format("{:.0f} s", static_cast<double>(sim.end_step() - s) / std::max(rate, 1.0));
          }
          std::fprintf(stderr, "\r[%-11s] cycle %3lld  t = %-11.6g  %9.0f steps/s  left %s     ", phase_name(sim.phase()),
                       static_cast<long long>(sim.cycle()), sim.time(), rate, eta.c_str());
          if (done) std::fprintf(stderr, "\n");
          last_progress = now;
          last_progress_step = s;
        }
      }
    }
  } catch (const HealthError& e) {
    // keep what was done: checkpoint, streams, final state, summary
    try {
      checkpoint();
      io::write_atomic(out + "/final_state.csv", io::final_state_csv(sim.particles()));
      write_summary("failed", e.what());
    } catch (...) {
    }
    std::fprintf(stderr, "\nwetdem: run stopped: %s\n(outputs so far are in %s as *.partial, checkpoint.bin holds the state)\n",
                 e.what(), out.c_str());
    return 1;
  }

  ts.finish();
  if (cell) {
    cyc.finish();
    bins.finish();
  }
  snaps.finish();
  io::write_atomic(out + "/final_state.csv", io::final_state_csv(sim.particles()));
  write_summary("complete", "");
  if (!quiet) std::fprintf(stderr, "done: %lld steps in %.1f s; outputs in %s/\n", static_cast<long long>(sim.step_count()),
                           rs.wall_seconds + elapsed(), out.c_str());
  return 0;
}

}  // namespace wetdem

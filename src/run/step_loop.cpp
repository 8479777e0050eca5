#include "run/step_loop.hpp"

#include <fmt/format.h>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>

#include <unistd.h>

#include "io/files.hpp"
#include "run/output_schemas.hpp"
#include "run/resume.hpp"
#include "run/runner.hpp"
#include "run/scenario.hpp"
#include "run/signals.hpp"

namespace wetdem::run {

RunContext::RunContext(Simulation& s, const SimConfig& c, std::string out_dir, int nthreads, bool quiet,
                       RunnerState state)
    : sim(s),
      cfg(c),
      out(std::move(out_dir)),
      threads(nthreads),
      rs(std::move(state)),
      files(out, c, has_cycles(s)),
      progress(quiet, s),
      start_step(s.step_count()) {}

double RunContext::elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void RunContext::checkpoint() {
  files.flush(rs);
  const double saved = rs.wall_seconds;
  rs.wall_seconds = saved + elapsed();
  write_checkpoints(out, sim, rs);
  rs.wall_seconds = saved;
}

void write_checkpoints(const std::string& out, const Simulation& sim, const RunnerState& rs) {
  // two alternating checkpoints: the new one is written whole (as checkpoint.new.bin), then
  // the previous one becomes checkpoint.prev.bin and the new one checkpoint.bin; a failed
  // write (disk full) leaves both as they were. checkpoint.bin exists at every moment: the
  // previous one is kept by a hard link and the new one replaces it by an atomic rename (a
  // kill between two renames would otherwise leave none); without hard links, a rename.
  const std::string ck = checkpoint_path(out), prev = previous_checkpoint_path(out), next = out + "/checkpoint.new.bin";
  write_checkpoint(next, sim, rs);
  if (io::file_exists(ck)) {
    ::unlink(prev.c_str());
    if (::link(ck.c_str(), prev.c_str()) != 0 && ::rename(ck.c_str(), prev.c_str()) != 0)
      throw RuntimeError(fmt::format("cannot keep '{}' as '{}': {}", ck, prev, std::strerror(errno)));
  }
  if (::rename(next.c_str(), ck.c_str()) != 0)
    throw RuntimeError(fmt::format("cannot rename '{}' to '{}': {}", next, ck, std::strerror(errno)));
}

void RunContext::write_summary(const std::string& status, const std::string& message, const std::string& failure) {
  SummaryInput in;
  in.status = status;
  in.message = message;
  in.failure = failure;
  in.wall_seconds = rs.wall_seconds + elapsed();
  in.steps_this_process = sim.step_count() - start_step;
  in.wall_this_process = elapsed();
  in.threads = threads;
  in.config_text = rs.config_text;
  if (status == "failed")
    in.ended_by = failure;
  else if (status == "interrupted")
    in.ended_by = "signal";
  else
    in.ended_by = ended_by_t_end(sim) ? "t_end" : "protocol";
  last_summary = summary_doc(sim, cfg, measure, in);
  io::write_atomic(out + "/summary.json", io::json_text(last_summary));
}

bool ended_by_t_end(const Simulation& sim) {
  return !has_cycles(sim) || sim.phase() != Phase::done;
}

StepEvents guarded_step(Simulation& sim, const SimConfig& cfg) {
  try {
    return sim.step();
  } catch (const HealthError&) {
    throw;
  } catch (const RuntimeError& e) {
    // a numerical failure inside the step (the neighbour build refuses a position that
    // jumped past the skin or is not finite)
    const std::int64_t s1 = sim.step_count() + 1;
    const double t1 = static_cast<double>(s1) * cfg.dt;
    const Particles& p = sim.particles();
    for (std::size_t k = 0; k < p.n_system; ++k)
      if (!std::isfinite(p.x[k]) || !std::isfinite(p.y[k]) || !std::isfinite(p.vx[k]) || !std::isfinite(p.vy[k]) ||
          !std::isfinite(p.omega[k]))
        throw HealthError(
            fmt::format("step {} (t = {:.6g}): particle id {} has a non-finite state (x = {}, y = {}, "
                        "vx = {}, vy = {}, omega = {}): the integration blew up; reduce time.dt (now {}) "
                        "[noticed by: {}]",
                        s1, t1, p.id[k], p.x[k], p.y[k], p.vx[k], p.vy[k], p.omega[k], cfg.dt, e.what()));
    throw HealthError(fmt::format("step {} (t = {:.6g}): {}", s1, t1, e.what()));
  }
}

int step_loop(RunContext& run) {
  Simulation& sim = run.sim;
  const SimConfig& cfg = run.cfg;
  bool done = sim.finished();
  while (!done) {
    StepEvents ev = guarded_step(sim, cfg);
    const std::int64_t s = sim.step_count();
    {
      StageScope sc(sim.timers(), Stage::output);
      run.files.events(sim);  // the step's own rows: before the lengths an extension continues from
      if (ev.cycle_ended) {
        if (const ShearBoxState* b = shear_box(sim)) add_box_observables(ev.cycle_row, *b);
        run.files.cycle(ev);
        if (ev.cycle_row.phase == Phase::measure) run.measure.push_back(ev.cycle_row);
      }
      if (ev.window_ended) run.files.window(ev);
      done = ev.done || sim.finished();
      if (done) {
        // the rows of the last step come after the lengths an extension of this run
        // continues from (docs/extend.md): off the output grid only the end writes them,
        // and on it they show the end (the phase `done`)
        RunnerState grid;
        run.files.flush(grid);
        run.rs.at_end = true;
        run.rs.end_off_timeseries = grid.off_timeseries;
        run.rs.end_off_cycles = grid.off_cycles;
        run.rs.end_off_bins = grid.off_bins;
        run.rs.end_off_profiles = grid.off_profiles;
        run.rs.end_off_profiles_alpha = grid.off_profiles_alpha;
        run.rs.end_off_snap_index = grid.off_snap_index;
        run.rs.end_off_dump = grid.off_dump;
        run.rs.end_off_events = grid.off_events;
        run.rs.end_snapshot_count = grid.snapshot_count;
      }
      if (s % cfg.output_every == 0 || done)
        run.files.timeseries(sim, ev.sampled ? ev.sample : sim.make_sample(sim.last_totals()));
      if ((cfg.snapshot_every > 0 && s % cfg.snapshot_every == 0) || (done && run.files.snapshots_on()))
        run.files.snapshot(sim);
    }
    if (s % cfg.health_every == 0 || done) sim.check_health();
    if (!done && cfg.checkpoint_every > 0 && s % cfg.checkpoint_every == 0) run.checkpoint();
    if (const int sig = pending_signal()) {
      run.checkpoint();
      run.write_summary(
          "interrupted",
          fmt::format("stopped by signal {} at step {}; resume with: wetdem run --resume {}", sig, s, run.out), "");
      run.progress.interrupted(sig, s, run.out);
      return 128 + sig;
    }
    if (!done && run.callback && run.callback_every > 0 && s % run.callback_every == 0 && !run.callback(sim)) {
      run.checkpoint();
      run.write_summary(
          "interrupted",
          fmt::format("stopped by the callback at step {}; resume with: wetdem run --resume {}", s, run.out), "");
      return kStoppedByCallback;
    }
    run.progress.tick(sim, cfg, done);
  }
  // The final state: a kill while the outputs are being finished is resumed from here
  // without stepping again.
  run.checkpoint();
  return 0;
}

}  // namespace wetdem::run

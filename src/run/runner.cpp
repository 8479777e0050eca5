#include "run/runner.hpp"

#include <cstdlib>

#include <csignal>

#include <fmt/format.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <new>
#include <optional>
#include <sstream>
#include <stdexcept>

#include "core/error.hpp"
#include "io/files.hpp"
#include "run/output_schemas.hpp"
#include "run/resume.hpp"
#include "run/run_files.hpp"
#include "run/scenario.hpp"
#include "run/signals.hpp"
#include "run/step_loop.hpp"
#include "run/summary.hpp"
#include "sim/checkpoint.hpp"
#include "sim/simulation.hpp"
#include "wetdem_version.hpp"

namespace wetdem {

/// The scenario's checks of the built state before the first step (a particles scenario:
/// its periodic box against the interaction range).
void check_periodic_box(const Simulation& sim, const SimConfig& c) {
  (void)c;
  const std::string why = sim.scenario().check_initial(sim.particles());
  if (!why.empty()) throw InputError(why);
}

namespace {

void check_initial(const Simulation& sim, const SimConfig& cfg, bool fresh);

/// The simulation of the run, checked before anything is written: whatever fails here is
/// the input's fault (InputError). On resume the particles come from the checkpoint where
/// the scenario takes them (ScenarioType::with_particles): its input file is not needed again.
std::unique_ptr<Simulation> build_simulation(const SimConfig& cfg, const RunOptions& opt,
                                             const std::string& checkpoint = "") {
  std::unique_ptr<Simulation> sim;
  try {
    if (opt.resume && run::takes_checkpoint_particles(cfg))
      sim = std::make_unique<Simulation>(cfg, read_checkpoint_particles(checkpoint));
    else
      sim = std::make_unique<Simulation>(cfg);
  } catch (const RuntimeError& e) {
    throw InputError(fmt::format("the initial configuration cannot be set up: {}", e.what()));
  } catch (const std::bad_alloc&) {
    throw InputError(
        "the initial configuration does not fit in this machine's memory (std::bad_alloc while building it): "
        "reduce the number of particles (or the box) or the particle file");
  } catch (const std::length_error& e) {
    throw InputError(
        fmt::format("the initial configuration is too large to hold ({}): reduce the number of particles (or "
                    "the box) or the particle file",
                    e.what()));
  }
  sim->set_threads(opt.threads);
  check_initial(*sim, cfg, !opt.resume);
  return sim;
}

/// The checks of a built Simulation before its first step: the periodic box, and for a new
/// run (`fresh`) the initial health check, whose failure is a bad input (exit 2).
void check_initial(const Simulation& sim_ref, const SimConfig& cfg, bool fresh) {
  const Simulation* sim = &sim_ref;
  check_periodic_box(*sim, cfg);
  if (fresh) {
    // an input that fails a health check before the first step is a bad input (exit 2)
    try {
      sim->check_health(false);  // the displacement and energy checks need a step (exit 1 then)
    } catch (const HealthError& e) {
      const std::string why = e.what();
      const bool placement = why.find("overlap") != std::string::npos || why.find("left the cell") != std::string::npos;
      throw InputError(fmt::format("the initial configuration fails a health check, before any step: {}{}", why,
                                   placement
                                       ? ". In an input file this means particles overlap too much or lie outside the "
                                         "cell: move them apart, or raise health.max_overlap"
                                       : ""));
    }
  }
}

/// The first line of OUT/config.toml: the program that wrote it (a TOML comment, so the
/// file still reads back as the config).
std::string config_toml_header() {
  return "# written by wetdem " WETDEM_VERSION_FULL "\n";
}

/// Fault injection for the tests of the extension's switch: WETDEM_TEST_KILL_SWITCH_AT=k
/// kills the process (SIGKILL, as a power cut) right after step k (1–6) of the switch
/// (prepare_changed_resume), or of the end of the run (7: the streams finished, 8:
/// final_state.csv written; execute).
void switch_point(int k) {
  static const char* at = std::getenv("WETDEM_TEST_KILL_SWITCH_AT");
  if (at && std::atoi(at) == k) std::raise(SIGKILL);
}

/// OUT/final_state.csv of the run's state (with the losses' shares under
/// output.dissipation), written atomically.
void write_final_state(const std::string& out, const Simulation& sim) {
  const std::vector<double> shares = sim.loss_shares_now();
  io::write_atomic_with(out + "/final_state.csv", [&](io::Sink& s) {
    run::final_state_csv(s, sim.particles(), sim.loss_shares().on ? &shares : nullptr, sim.threads());
  });
}

/// Step to the end and finish the outputs; on a failure keep what can be kept.
int execute(run::RunContext& run) {
  const std::string& out = run.out;
  try {
    if (const int rc = run::step_loop(run)) return rc;
  } catch (const HealthError& e) {
    // keep what was done: checkpoint, streams, final state, summary
    try {
      run.checkpoint();
      write_final_state(out, run.sim);
      run.write_summary("failed", e.what(), "health");
    } catch (...) {
    }
    std::fprintf(stderr,
                 "\nwetdem: run stopped: %s\n(outputs so far are in %s as *.partial, checkpoint.bin holds the state "
                 "at the failure, final_state.csv the particles)\n",
                 e.what(), out.c_str());
    return 1;
  } catch (const RuntimeError& e) {
    // an output could not be written (disk full, ...): checkpoint.bin keeps the last good
    // state, so `wetdem run --resume` continues once the cause is fixed
    try {
      run.write_summary("failed", e.what(), "io");
    } catch (...) {
    }
    if (!io::file_exists(run::checkpoint_path(out)) && !io::file_exists(run::previous_checkpoint_path(out)))
      throw RuntimeError(
          fmt::format("{} (run stopped at step {}, before its first checkpoint; free space or fix the output "
                      "directory, then start the run again)",
                      e.what(), run.sim.step_count()));
    throw RuntimeError(
        fmt::format("{} (run stopped at step {}; once that is fixed, continue from the last checkpoint with: "
                    "wetdem run --resume {})",
                    e.what(), run.sim.step_count(), out));
  }
  run.files.finish();
  switch_point(7);
  write_final_state(out, run.sim);
  switch_point(8);
  run.write_summary("complete", "", "");
  run.progress.finished(run.sim, run.last_summary, run.rs.wall_seconds + run.elapsed(), out);
  return 0;
}

/// The run a new run starts from (`--from DIR`).
struct FromSource {
  std::string dir, checkpoint, run_id;
  RunnerState rs;
  config::Tree tree;  ///< its config
};

/// Check the source directory of --from (a wetdem run with a checkpoint of its own run)
/// and complete the new config `t` with its particle-set keys; refuse (InputError) a new
/// config that changes them. Reads only.
FromSource read_from_source(const std::string& dir, config::Tree& t, const std::string& out, bool config_file_given) {
  namespace fs = std::filesystem;
  FromSource src;
  src.tree = config::Tree(t.keys());
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw InputError(
        fmt::format("--from '{}': no such run directory (give the --out directory of the run to start from)", dir));
  src.dir = fs::absolute(dir).lexically_normal().string();
  while (src.dir.size() > 1 && src.dir.back() == '/') src.dir.pop_back();
  if (src.dir.find_first_of("\"\n\r\\") != std::string::npos)
    throw InputError(
        fmt::format("--from '{}': the path holds a quote, backslash or line break, which the new run's config.toml "
                    "cannot record; rename the directory",
                    dir));
  if (fs::exists(out, ec) && fs::equivalent(out, dir, ec))
    throw InputError(
        fmt::format("--from '{}' --out '{}': the new run needs a directory of its own (never two runs in one); "
                    "to continue the run in '{}' use --resume",
                    dir, out, dir));
  const run::RunMark m = run::read_run_mark(dir);
  if (!m.valid)
    throw InputError(fmt::format("--from '{}': {}/{} {}: this is not the directory of a wetdem run", dir, dir,
                                 run::kRunMark, m.present ? "is damaged" : "is missing"));
  if (const long pid = run::run_lock_holder(dir))
    throw InputError(
        fmt::format("--from '{}': the run there is still going (pid {} holds {}/{}), and its checkpoint may be "
                    "replaced while it is read: wait for it to end or stop it (SIGINT writes a checkpoint)",
                    dir, pid, dir, run::kRunLock));
  src.rs = run::read_newest_checkpoint_header(src.dir, "starting", src.checkpoint);
  if (src.rs.run_id != m.run_id)
    throw InputError(
        fmt::format("--from '{}': {} belongs to another run (run id {}) than the directory's (run id {}): it was "
                    "copied there; refusing to start from it",
                    dir, src.checkpoint, src.rs.run_id, m.run_id));
  src.run_id = src.rs.run_id;
  config::parse_toml(src.rs.config_text, src.checkpoint + " (config)", src.tree);
  if (!config_file_given) {
    // no CONFIG: the source's config, with the --set overrides on top
    config::Tree merged = src.tree;
    for (const auto& [k, v] : t.values()) merged.set(k, v.value, v.origin);
    merged.base_dir = t.base_dir;
    t = std::move(merged);
  }
  std::string changed;
  for (const std::string& k : run::from_fixed_keys()) {
    const std::string a = config::value_to_string(src.tree.get(k));
    if (t.is_set(k)) {
      const std::string b = config::value_to_string(t.get(k));
      if (a != b)
        changed +=
            fmt::format("{}{} = {} ({}; the source run has {})", changed.empty() ? "" : ", ", k, b, t.origin(k), a);
    } else if (src.tree.is_set(k)) {
      t.set(k, src.tree.get(k), fmt::format("--from {}", src.dir));
    }
  }
  if (!changed.empty()) {
    std::string list;
    for (const auto& k : run::from_fixed_keys()) list += (list.empty() ? "" : ", ") + k;
    throw InputError(
        fmt::format("--from '{}': the new config changes what makes the particles or the scenario: {}. A run from "
                    "another's state keeps its particles: leave these keys out (they are taken from the source) "
                    "or give the source's values: {}",
                    dir, changed, list));
  }
  return src;
}

/// The source of a run started `--from` that stopped before its first checkpoint, read
/// from the provenance comments of its config.toml (empty: the run did not start --from).
/// Its restart must start from that source's state again, never from the config alone:
/// the source must still hold the checkpoint it started from (the same run id and step),
/// else the resume is refused (InputError). `t`: the run's config (from its config.toml).
std::optional<FromSource> branch_source_for_restart(const std::string& out, const std::string& config_text,
                                                    config::Tree& t) {
  std::string from, run_id;
  long long step = -1;
  std::istringstream in(config_text);
  for (std::string line; std::getline(in, line);) {
    if (line.empty() || line[0] != '#') break;
    const auto quoted = [&](const char* key, std::string& v) {
      const std::string k = std::string("# provenance.") + key + " = \"";
      if (line.rfind(k, 0) == 0 && line.size() > k.size() && line.back() == '"')
        v = line.substr(k.size(), line.size() - k.size() - 1);
    };
    quoted("from", from);
    quoted("run_id", run_id);
    if (line.rfind("# provenance.step = ", 0) == 0) step = std::atoll(line.c_str() + 20);
  }
  if (from.empty()) return std::nullopt;
  const std::string why = fmt::format(
      "--resume '{}': this run was started with --from '{}' and stopped before its first "
      "checkpoint, so it can only start again from that run's state (step {}, run id {})",
      out, from, step, run_id);
  FromSource src;
  try {
    src = read_from_source(from, t, out, true);
  } catch (const InputError& e) {
    throw InputError(
        fmt::format("{}, which cannot be read now: {}; start a new run instead (wetdem run --from SOURCE --out NEW)",
                    why, e.what()));
  }
  const std::int64_t now = read_checkpoint_step(src.checkpoint);
  if (src.run_id != run_id || now != step)
    throw InputError(
        fmt::format("{}, but '{}' now holds another state (run id {}, step {}): it was continued or replaced "
                    "since; start a new run instead (wetdem run --from SOURCE --out NEW)",
                    why, from, src.run_id, now));
  return src;
}

/// The new run's Simulation: the source's particles, pair history and scenario state,
/// made a new run at step 0 (Simulation::start_as_new_run) and checked like a fresh one.
std::unique_ptr<Simulation> build_from(const SimConfig& cfg, const FromSource& src, int threads) {
  std::unique_ptr<Simulation> sim;
  try {
    const std::vector<ParticleSpec> specs = read_checkpoint_particles(src.checkpoint);
    sim = run::takes_checkpoint_particles(cfg) ? std::make_unique<Simulation>(cfg, specs)
                                               : std::make_unique<Simulation>(cfg);
    load_checkpoint_as_new_run(src.checkpoint, *sim);
    const std::string why = sim->start_as_new_run();
    if (!why.empty()) throw InputError(fmt::format("--from '{}': {}", src.dir, why));
  } catch (const RuntimeError& e) {
    throw InputError(fmt::format("--from '{}': the new run's initial state cannot be set up: {}", src.dir, e.what()));
  }
  sim->set_threads(threads);
  check_initial(*sim, cfg, true);
  return sim;
}

}  // namespace

std::unique_ptr<Simulation> simulation_from_run(const std::string& dir, config::Tree& tree, bool config_file_given,
                                                int threads) {
  const FromSource src = read_from_source(dir, tree, "", config_file_given);
  return build_from(resolve(tree), src, threads);
}

namespace {

/// `--resume DIR --set ...` changed end conditions of the run just loaded into `sim`
/// (built from the changed config `cfg`): check them against the state, reopen a protocol
/// that ended, and, for a run that had reached its end, switch the directory over to the
/// extended run. Throws InputError (nothing written then).
void prepare_changed_resume(Simulation& sim, const SimConfig& cfg, RunnerState& rs, const std::string& out,
                            const std::string& new_config_text, bool& extended) {
  const std::int64_t step = sim.step_count();
  if (sim.end_step() >= 0 && (sim.end_step() < step || (!rs.at_end && sim.end_step() == step)))
    throw InputError(
        fmt::format("--resume --set time.t_end = {}: the run has already reached t = {} (step {}); allowed "
                    "time.t_end > {} (or 0 for a shear cell: no limit)",
                    cfg.t_end, sim.time(), step, sim.time()));
  ScenarioExtension* ext = sim.scenario().extension();
  if (sim.clock() && ext && ext->extend_key()) {
    // the scenario's end condition (its measure cycles)
    const char* key = ext->extend_key();
    const std::int64_t want = ext->extend_wanted();
    const std::int64_t done = ext->measure_cycles_done();
    const bool ended = sim.scenario().phase() == Phase::done;
    if (done > 0 && (want < done || (!ended && want == done)))
      throw InputError(fmt::format("--resume --set {} = {}: the run has done {} measure cycles; allowed {} ≥ {}", key,
                                   want, done, key, ended ? done : done + 1));
    if (ended && want > done && !sim.reopen())
      throw InputError(fmt::format("--resume --set {}: this run's protocol cannot be continued", key));
    // a run cut by time.t_end took its last sample off the sampling grid, into its statistics
    if (rs.at_end && !ended && step % cfg.sample_every != 0 && step % cfg.output_every != 0)
      throw InputError(
          fmt::format("--resume --set: this run stopped at time.t_end = {} (step {}), off the sampling grid "
                      "(analysis.sample_every = {}): its last cycle statistics took a sample a longer run would "
                      "not have taken, so it cannot be extended exactly; start a new run from it with --from",
                      sim.time(), step, cfg.sample_every));
  }
  extended = false;
  if (rs.at_end) {
    if (sim.finished())
      throw InputError(
          fmt::format("--resume --set: under the changed end conditions the run still ends where it ended (step {}, "
                      "t = {}): nothing to continue; raise {}time.t_end",
                      step, sim.time(), ext && ext->extend_key() ? std::string(ext->extend_key()) + " or " : ""));
    if (cfg.h5md)
      throw InputError(
          "--resume --set: this run writes output.h5md (trajectory.h5), which an extension cannot take back to "
          "the run's grid; start a new run from it with --from");
    extended = true;
  }
  // The switch, in an order where a kill at any moment leaves a directory that --resume
  // continues: (1) the finished streams become NAME.partial again and summary.json goes (the
  // run is no longer "complete"; nothing is cut yet, so the old final checkpoint still fits
  // them); (2) the mark takes the new config, keeping the old one's hash as the previous
  // config; (3) the new checkpoint (the changed config; for an extension the lengths before
  // the last step's rows), as checkpoint.bin and checkpoint.prev.bin; (4) config.toml; (5)
  // the mark without the old config. The streams are cut to those lengths when they are
  // opened.
  if (extended) {
    for (const char* name : {"timeseries.csv", "cycles.csv", "alpha_bins.csv", "events.csv", "profiles.csv",
                             "profiles_alpha.csv", "snapshots/index.csv", "snapshots/dump.lammpstrj"}) {
      const std::string f = out + "/" + name, part = f + ".partial";
      std::error_code ec;
      if (!std::filesystem::exists(part, ec) && std::filesystem::is_regular_file(f, ec)) {
        std::filesystem::rename(f, part, ec);
        if (ec) throw RuntimeError(fmt::format("cannot rename '{}' to '{}': {}", f, part, ec.message()));
      }
    }
    // the finished run's summary says "complete": left in place, a kill after the extended
    // run's streams are finished (before its own summary) would look like a finished run
    std::error_code ec;
    std::filesystem::remove(out + "/summary.json", ec);
    if (ec) throw RuntimeError(fmt::format("cannot remove '{}/summary.json': {}", out, ec.message()));
  }
  switch_point(1);
  const std::uint64_t old_hash = run::text_hash(rs.config_text);
  rs.config_text = new_config_text;
  run::write_run_mark(out, rs.run_id, rs.config_text, old_hash);
  switch_point(2);
  if (extended) {
    rs.at_end = false;
    rs.off_timeseries = rs.end_off_timeseries;
    rs.off_cycles = rs.end_off_cycles;
    rs.off_bins = rs.end_off_bins;
    rs.off_profiles = rs.end_off_profiles;
    rs.off_profiles_alpha = rs.end_off_profiles_alpha;
    rs.off_snap_index = rs.end_off_snap_index;
    rs.off_dump = rs.end_off_dump;
    rs.off_events = rs.end_off_events;
    rs.snapshot_count = rs.end_snapshot_count;
    rs.end_rows_pending = true;
  }
  // written twice: checkpoint.prev.bin must not keep the old config's state (a fallback to
  // it after the streams are cut would finish the old run over the new rows)
  run::write_checkpoints(out, sim, rs);
  switch_point(3);
  run::write_checkpoints(out, sim, rs);
  switch_point(4);
  io::write_atomic(out + "/config.toml", rs.config_text);
  switch_point(5);
  run::write_run_mark(out, rs.run_id,
                      rs.config_text);  // (5) the switch is complete: the old config is no longer the run's
  switch_point(6);
}

}  // namespace

void check_before_first_step(const SimConfig& cfg) {
  RunOptions o;
  o.resume = false;
  (void)build_simulation(cfg, o);
}

std::vector<std::string> timeseries_columns() {
  return run::timeseries_schema().names();
}

int run_simulation(const config::Tree& given, const RunOptions& opt) {
  const std::string& out = opt.out_dir;
  // from here on SIGINT/SIGTERM only set a flag: a signal during the start-up stops the run
  // at its first step with a checkpoint (exit 128 + signal), never leaving a directory that
  // --resume refuses
  const run::SignalGuard signals;
  if (opt.resume) run::check_resume_sets(opt.resume_sets);  // before anything is read
  std::optional<run::RunLock> lock;
  std::error_code ec;
  if (opt.resume && std::filesystem::is_directory(out, ec)) lock.emplace(out);  // before anything of it is read
  const bool setting = opt.resume && !opt.resume_sets.empty();
  const bool from = !opt.from_dir.empty();
  config::Tree given_tree = given;
  std::optional<FromSource> src;
  if (from) src = read_from_source(opt.from_dir, given_tree, out, opt.config_file_given);
  run::StartDecision start = run::decide_start(given_tree, out, opt.resume, setting);
  // a branch killed before its first checkpoint starts again from its source's state
  if (start.from_start && !setting) src = branch_source_for_restart(out, start.config_file_text, start.tree);
  std::vector<std::string> changes;
  if (setting) {
    if (start.from_start)
      throw InputError(
          fmt::format("--resume '{}' --set: the run has no checkpoint yet (it was stopped before its first one); "
                      "start it again with the changed config: wetdem run {}/config.toml --set ... --out NEW",
                      out, out));
    changes = run::apply_resume_sets(start.tree, opt.resume_sets);
    // no value changed: an ordinary resume (a complete run has nothing to do)
    if (changes.empty()) {
      const std::string status = run::summary_field(out, "status");
      if (status == "complete" && io::file_exists(out + "/timeseries.csv") &&
          !io::file_exists(out + "/timeseries.csv.partial")) {
        if (!opt.quiet) std::fprintf(stderr, "wetdem: the run in %s is already complete; nothing to do\n", out.c_str());
        return 0;
      }
    }
  }
  if (start.nothing_to_do) {
    if (!opt.quiet) std::fprintf(stderr, "wetdem: the run in %s is already complete; nothing to do\n", out.c_str());
    return 0;
  }
  // a resume of a run killed before its first checkpoint starts it again from its config
  const bool resume = opt.resume && !start.from_start;
  RunOptions bopt = opt;
  bopt.resume = resume;
  const SimConfig cfg = resolve(start.tree);
  const std::string cfg_text = config::render(start.tree, resolved_extras(cfg));
  std::string changed_text;
  if (!changes.empty()) {
    changed_text = config_toml_header();
    for (const auto& c : changes) changed_text += "# changed by wetdem run --resume --set: " + c + "\n";
    changed_text += cfg_text;
  }
  std::unique_ptr<Simulation> sim =
      src ? build_from(cfg, *src, opt.threads) : build_simulation(cfg, bopt, start.checkpoint);
  const bool snapshots_on = cfg.snapshot_every > 0 || cfg.final_snapshot;
  if (!opt.resume) run::check_fresh_dir(out, opt.force);  // reads only: a refusal writes nothing
  run::make_out_dirs(out, snapshots_on);
  if (!lock) lock.emplace(out);
  RunnerState rs;
  bool extending = false;  // a finished run continued under extended end conditions
  if (resume) {
    rs = start.rs;
    run::check_resume_binding(out, rs);
    load_checkpoint(start.checkpoint, *sim, rs);
    run::check_stream_lengths(out, rs);  // before anything is changed
    run::remove_stale_files(out, snapshots_on);
    if (!changes.empty()) {
      // the provenance of a run started --from and its earlier changes stay in its header:
      // keep them, add these
      std::string kept;
      std::istringstream old_text(rs.config_text);
      for (std::string line; std::getline(old_text, line);) {
        if (!line.empty() && line[0] != '#') break;
        if (line.rfind("# changed by wetdem run --resume --set: ", 0) == 0 || line.rfind("# provenance", 0) == 0)
          kept += line + "\n";
      }
      changed_text.insert(config_toml_header().size(), kept);
      prepare_changed_resume(*sim, cfg, rs, out, changed_text, extending);
      if (!opt.quiet)
        for (const auto& c : changes)
          std::fprintf(stderr, "wetdem: %s %s\n", extending ? "extending the finished run:" : "continuing with",
                       c.c_str());
    }
    if (!io::file_exists(out + "/config.toml") || io::read_file(out + "/config.toml") != rs.config_text)
      io::write_atomic(out + "/config.toml", rs.config_text);
  } else {
    run::clear_previous_run(out);
    // started again from its config.toml: that file (whose hash the mark holds) stays the run's config
    rs.config_text = start.from_start ? start.config_file_text : config_toml_header() + cfg_text;
    if (src && !start.from_start) {
      // where it came from: comments, so the file still reads back as the config (summary.json repeats them)
      const double t_src = static_cast<double>(read_checkpoint_step(src->checkpoint)) * resolve(src->tree).dt;
      rs.config_text = fmt::format(
          "{}# provenance: a new run started (wetdem run --from) from the last state of another run\n"
          "# provenance.from = \"{}\"\n# provenance.run_id = \"{}\"\n# provenance.step = {}\n"
          "# provenance.t = {}\n# provenance.checkpoint = \"{}\"\n{}",
          config_toml_header(), src->dir, src->run_id, read_checkpoint_step(src->checkpoint), t_src, src->checkpoint,
          cfg_text);
    }
    rs.run_id = start.from_start ? start.run_id : run::new_run_id();
    run::write_run_mark(out, rs.run_id, rs.config_text);
  }

  run::RunContext run(*sim, cfg, out, opt.threads, opt.quiet || !cfg.progress, rs);
  run.callback = opt.callback;
  run.callback_every = opt.callback_every;
  run.files.open(resume, run.rs, *sim);
  run.progress.set_builtin_default(opt.builtin_default && !resume);
  if (resume && run.rs.end_rows_pending) {
    // an extension cut the streams before the rows of the old last step: its rows on the
    // output grid again, as the longer run writes them (the state is that of the step: its
    // sample is made from the step's totals, as the step made it)
    run.rs.end_rows_pending = false;
    const std::int64_t s = sim->step_count();
    if (s % cfg.output_every == 0) run.files.timeseries(*sim, sim->make_sample(sim->last_totals()));
    if (cfg.snapshot_every > 0 && s % cfg.snapshot_every == 0) run.files.snapshot(*sim);
  }
  if (resume) {
    // the measure rows so far, for the averages of summary.json: columns found by name
    const std::string part = out + "/" + run::cycles_schema().file() + ".partial";
    if (io::file_exists(part))
      for (const CycleRow& r : run::cycles_schema().read(io::read_file(part)))
        if (r.phase == Phase::measure) run.measure.push_back(r);
  } else {
    try {
      io::write_atomic(out + "/config.toml", run.rs.config_text);
      run.files.timeseries(*sim, sim->make_sample(sim->last_totals()));
      run.files.events(*sim);  // the bridges formed by the initial pass (step 0)
      if (cfg.snapshot_every > 0) run.files.snapshot(*sim);
    } catch (const RuntimeError& e) {
      // a file size limit or a full disk at the very start (found by Fault.*): the summary
      // still says why, as for a failure later on
      try {
        run.write_summary("failed", e.what(), "io");
      } catch (...) {
      }
      throw RuntimeError(
          fmt::format("{} (run stopped at step 0, before its first checkpoint; free space or fix the output "
                      "directory, then start the run again)",
                      e.what()));
    }
  }
  run.progress.banner(*sim, cfg, out, resume);
  return execute(run);
}

}  // namespace wetdem

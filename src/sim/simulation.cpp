#include "sim/simulation.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>

#include "contact/contact_table.hpp"
#include "contact/laws/capillary.hpp"
#include "core/error.hpp"
#include "core/hash.hpp"
#include "core/units.hpp"
#include "diag/d2min.hpp"
#include "integrate/velocity_verlet.hpp"
#include "state/diameter_limits.hpp"

namespace wetdem {

namespace {
ScenarioContext context_of(const SimConfig& c) {
  return {c.dt,
          c.t_end,
          c.mass_scaling,
          c.g_sim,
          c.capillary ? capillary::force_at_contact(1.0, c.law.bridge) : 0.0,
          c.capillary,
          c.law.bridge};
}

/// The keys that give the system disks their diameters, for the messages about them.
std::string diameter_source(const SimConfig& c) {
  if (c.scenario == "particles") return "particles.file (column d)";
  if (c.scenario == "shear_cell") return "shear_cell.d_min / shear_cell.d_max (or shear_cell.packing's column d)";
  if (c.scenario == "lees_edwards") return "lees_edwards.d_min / lees_edwards.d_max";
  return fmt::format("the diameters of scenario.type = \"{}\"", c.scenario);
}

std::unique_ptr<Scenario> scenario_with(const SimConfig& c, const std::vector<ParticleSpec>& specs) {
  const ScenarioType& type = scenario_type(c.scenario);
  if (!type.with_particles)
    throw RuntimeError(
        fmt::format("scenario.type = \"{}\" makes its own particles: it cannot be given them", c.scenario));
  return type.with_particles(context_of(c), c.scenario_config, specs);
}
}  // namespace

Simulation::Simulation(const SimConfig& cfg)
    : cfg_(cfg), scen_(make_scenario(cfg.scenario, context_of(cfg), cfg.scenario_config)), rng_(cfg.seed) {
  setup();
}

Simulation::Simulation(const SimConfig& cfg, const std::vector<ParticleSpec>& specs)
    : cfg_(cfg), scen_(scenario_with(cfg, specs)), rng_(cfg.seed) {
  setup();
}

Simulation::Simulation(const SimConfig& cfg, std::unique_ptr<Scenario> scenario)
    : cfg_(cfg), scen_(std::move(scenario)), rng_(cfg.seed) {
  if (!scen_) throw RuntimeError("Simulation: no scenario given");
  setup();
}

void Simulation::setup() {
  p_ = make_particles(scen_->build(rng_), cfg_.mass_scaling);
  dom_ = scen_->domain();

  // forces
  fp_.law = cfg_.law;
  fp_.gravity = cfg_.g_sim;
  fp_.record_events = cfg_.events;

  // bridges: the list must reach the largest rupture distance of any pair
  bs_ = contact::make_bridge_setup(p_, cfg_.capillary, cfg_.wall_bridges, cfg_.law.bridge);

  // every system disk's mass and moment of inertia (∝ d⁴ or d⁵) must be a normal double:
  // an underflowed mass is zero, its inverse infinite, and the time-step check below would
  // compare time.dt against a collision time of 0
  for (std::size_t k = 0; k < p_.n_system; ++k) {
    const double inertia = p_.m[k] * p_.d[k] * p_.d[k] / 8.0;
    if (!(std::isnormal(p_.m[k]) && std::isnormal(inertia) && std::isnormal(p_.inv_m[k]) && std::isnormal(p_.inv_I[k])))
      throw InputError(fmt::format(
          "{}: particle id {} has d = {}, whose mass ({}, ∝ d{}) or moment of inertia ({}) is not representable as a "
          "double: "
          "diameters are in units of the mean diameter d̄ (about 1); allowed {:g} ≤ d ≤ {:g} — check the units",
          diameter_source(cfg_), p_.id[k], p_.d[k], p_.m[k], cfg_.mass_scaling == MassScaling::d2 ? "²" : "³", inertia,
          kMinDiameter, kMaxDiameter));
  }

  // the time step must resolve the stiffest pair
  double msys = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < p_.n_system; ++k) msys = std::min(msys, p_.m[k]);
  if (std::isfinite(msys)) {
    const double mred = std::min(0.5 * msys, msys / (msys + 1.0));
    const double tmin = std::numbers::pi / std::sqrt(cfg_.law.normal.kn / mred);
    if (cfg_.dt > 0.1 * tmin)
      throw InputError(
          fmt::format("time.dt = {} is too large for the stiffest pair (undamped collision time {:.4g}): "
                      "allowed time.dt ≤ {:.4g} (a tenth of it; the paper uses 1/50)",
                      cfg_.dt, tmin, 0.1 * tmin));
  }

  nb_ = NeighborBuilder(cfg_.skin, cfg_.sort);
  scen_->attach(p_);
  if (const CycleClock* clk = clock()) {
    // e_bb_count's E_c(S_max): two disks of the mean diameter (reduced diameter 1)
    const double ec_ref =
        cfg_.capillary ? capillary::energy(capillary::s_max(1.0, cfg_.law.bridge), 1.0, cfg_.law.bridge) : 0.0;
    stats_.configure(static_cast<int>(cfg_.alpha_bins), clk->amplitude(), ec_ref);
    d2_steps_ =
        std::max<std::int64_t>(1, std::llround(cfg_.d2min_interval * static_cast<double>(clk->steps_per_cycle())));
  }
  end_step_ = scen_->end_step();
  if (cfg_.profiles) setup_profiles();
  // system slots in id order (D²min, snapshots)
  std::int32_t maxid = 0;
  for (std::size_t k = 0; k < p_.size(); ++k) maxid = std::max(maxid, p_.id[k]);
  slot_of_id_.assign(static_cast<std::size_t>(maxid) + 1, -1);
  std::vector<std::int32_t> ids;
  for (std::size_t k = 0; k < p_.n_system; ++k) ids.push_back(p_.id[k]);
  std::sort(ids.begin(), ids.end());
  id_of_slot_ = ids;
  for (std::size_t s = 0; s < ids.size(); ++s)
    slot_of_id_[static_cast<std::size_t>(ids[s])] = static_cast<std::int32_t>(s);

  if (cfg_.dissipation) {  // each pair's losses kept by the pass, shared out after it (diag/dissipation.hpp)
    fp_.record_losses = true;
    shares_.enable(p_.size() ? static_cast<std::size_t>(maxid) + 1 : 0, pl_);
  }
  rebuild();
  initial_forces();
  stored0_ = stored();
}

void Simulation::setup_profiles() {
  const CycleClock* clk = clock();
  if (!clk && cfg_.profiles_every <= 0)
    throw InputError(
        fmt::format("output.profiles = true is not allowed for scenario.type = \"{}\" with profiles.every = 0: it "
                    "has no cycles (profiles.csv has a row per cycle and bin); give profiles.every = N (steps "
                    "per window, N ≥ 1) for windows of N steps, or allowed: output.profiles = false",
                    cfg_.scenario));
  if (clk && cfg_.profiles_every != 0)
    throw InputError(
        fmt::format("profiles.every = {} is not allowed for scenario.type = \"{}\": its profiles are per cycle "
                    "(windows are for scenarios without cycles); allowed: 0",
                    cfg_.profiles_every, cfg_.scenario));
  ProfileParams par = cfg_.profile;
  if (cfg_.profiles_alpha) {
    // α is the angle of the wall's parabola: a scenario whose cycles move no wall has none
    const ScenarioReport* rep = scen_->report();
    if (!clk || !rep || !(rep->wall(WallId::top) || rep->wall(WallId::bottom)) || !(clk->amplitude() > 0))
      throw InputError(
          fmt::format("profiles.alpha = true is not allowed for scenario.type = \"{}\": it has no wall moving on "
                      "a parabola of α (profiles_alpha.csv bins the wall's angle as alpha_bins.csv does); "
                      "allowed: false",
                      cfg_.scenario));
    par.alpha_bins = cfg_.alpha_bins;
    par.alpha_max = clk->amplitude();
  }
  prof_.emplace(par);
  fp_.record_losses = true;  // each pair's losses into its own sums, deposited where they happened
  pl_.own_losses = true;
  if (!clk) prof_->begin_cycle(p_, dom_);  // the first window
}

void Simulation::end_profiles(StepEvents& ev, std::int64_t n, Phase phase) {
  prof_->deposit(p_, pl_, dom_);  // the cycle's last summed losses
  prof_->spread();
  prof_->end_cycle(n, phase, ev.profile_rows);
  prof_->alpha_rows(n, phase, ev.profile_alpha_rows);
  if (cfg_.profile.map) {
    prof_->map(n, phase, ev.profile_map);
    ev.map_ready = true;
  }
}

bool Simulation::profile_counts() const {
  const CycleClock* clk = clock();
  return !clk || stats_.active();
}

int Simulation::profile_slot(std::int64_t step) const {
  const CycleClock* clk = clock();
  if (!cfg_.profiles_alpha || !clk) return -1;
  return (clk->rising_at(step) ? 0 : 1) * static_cast<int>(cfg_.alpha_bins) + stats_.bin_of(clk->alpha_at(step));
}

void Simulation::profile_window(StepEvents& ev) {
  if (step_ % cfg_.profiles_sample_every == 0) prof_->add_sample(p_, contact::contact_table(p_, pl_, dom_, fp_));
  if (step_ % cfg_.profiles_every != 0) return;
  end_profiles(ev, step_ / cfg_.profiles_every, scen_->phase());
  ev.window_ended = true;
  prof_->begin_cycle(p_, dom_);
}

void Simulation::rebuild() {
  if (prof_) prof_->deposit(p_, pl_, dom_);  // the pairs' summed losses, while the list is theirs
  nb_.build(p_, dom_, bs_.reach, pl_, perm_, threads_);
  contact::setup_bridges(p_, bs_, pl_, threads_);
  scratch_.resize(pl_);
  if (prof_) prof_->sync(pl_);  // the new list's own sums (carried) are deposited
}

void Simulation::initial_forces() {
  // F(0) for the first half kick; bridges of pairs touching at t = 0 form here. The ledger
  // books no loss of this pass: nor do the pairs' own sums.
  ForceParams fp = fp_;
  fp.record_losses = false;
  const StepTotals t = force_pass(p_, pl_, dom_, fp, scratch_, false, threads_);
  ledger_.formed += t.formed;
  collect_events(step_, false);  // the ledger books no e_bf here: the start's stored energy holds it
  (void)scen_->ledger(p_, dom_, t, true);
}

void Simulation::collect_events(std::int64_t step, bool booked) {
  if (!fp_.record_events) return;
  StageScope sc(timers_, Stage::diagnostics);
  events_.clear_fresh();
  const EventClock at{step, cfg_.dt, scen_->phase(), clock()};
  events_.collect(at, p_, pl_, dom_, scratch_, cfg_.law.bridge.formation == capillary::Formation::distance, booked);
}

void Simulation::state_changed() {
  rebuild();
  const std::vector<double> xi = pl_.xi;
  initial_forces();
  pl_.xi = xi;
  if (shares_.on) shares_.settle(p_, pl_);  // pairs the new state parted keep their losses
  if (prof_) prof_->sync(pl_);              // and the profiles had them at the rebuild
}

bool Simulation::want_sample(std::int64_t step) const {
  // a scenario with phase tests or cycle statistics samples regularly; otherwise a sample
  // is only needed for a timeseries row (or the last step)
  if (step % cfg_.output_every == 0 || step == end_step_) return true;
  return scen_->samples_regularly() && step % cfg_.sample_every == 0;
}

bool Simulation::finished() const {
  if (end_step_ >= 0 && step_ >= end_step_) return true;
  return scen_->finished();
}

bool Simulation::reopen() {
  ScenarioExtension* ext = scen_->extension();
  if (!scen_->finished() || !clock() || !ext || !ext->reopen()) return false;
  // what diagnostics() does at a cycle end that does not end the run
  StepEvents ev;
  begin_cycle(stats_.state().cycle + 1, stored());
  d2min_step(ev);
  return true;
}

std::string Simulation::start_as_new_run() {
  ScenarioExtension* ext = scen_->extension();
  const std::optional<std::string> why = ext ? ext->restart_as_new_run(p_) : std::nullopt;
  if (!why) return fmt::format("scenario \"{}\" cannot start a new run from another run's state", scen_->type());
  if (!why->empty()) return *why;
  dom_ = scen_->domain();
  step_ = 0;
  last_sample_step_ = 0;
  ledger_ = Ledger{};
  last_tot_ = StepTotals{};
  stats_.state() = CycleStats::State{};
  std::fill(stats_.bins().begin(), stats_.bins().end(), CycleStats::Acc{});
  if (prof_) prof_->state() = Profiles::State{};
  d2_ = D2State{};
  d2_last_.clear();
  rng_ = Rng(cfg_.seed);
  nb_.stats() = NeighborBuilder::Stats{};
  shares_.reset(pl_);
  // the bridge reach of the loaded particles (a scenario that builds its own pack, as the
  // Lees–Edwards box does, set it from the pack its seed made)
  bs_ = contact::make_bridge_setup(p_, cfg_.capillary, cfg_.wall_bridges, cfg_.law.bridge);
  // bridges the new config cannot hold: none when dry; none beyond the new reach (their
  // pairs would drop out of the list)
  for (std::size_t q = 0; q < pl_.size(); ++q) {
    if (!(pl_.flags[q] & pairflag::bridge)) continue;
    const auto i = static_cast<std::size_t>(pl_.i[q]), j = static_cast<std::size_t>(pl_.j[q]);
    double dx = p_.x[i] - p_.x[j], dy = p_.y[i] - p_.y[j];
    dom_.min_image(dx, dy);
    const double gap = std::sqrt(dx * dx + dy * dy) - pl_.dsum_half[q];
    if (!cfg_.capillary || gap > bs_.reach) pl_.flags[q] = static_cast<std::uint8_t>(pl_.flags[q] & ~pairflag::bridge);
  }
  rebuild();
  for (std::size_t q = 0; q < pl_.size(); ++q)  // e.g. a wall pair under capillary.wall_bridges = false
    if ((pl_.flags[q] & pairflag::bridge) && !(pl_.flags[q] & pairflag::bridge_allowed))
      pl_.flags[q] = static_cast<std::uint8_t>(pl_.flags[q] & ~pairflag::bridge);
  if (fp_.record_events) events_.adopt(0, p_, pl_);  // the bridges it starts with: their age counts from here
  initial_forces();
  stored0_ = stored();
  if (prof_ && !clock()) prof_->begin_cycle(p_, dom_);  // the first window
  return {};
}

Sample Simulation::make_sample(const StepTotals& t) const {
  Sample s;
  const double area = scen_->fill_sample(s, dom_);
  double kxx = 0, kxy = 0, kyy = 0;
  // the kinetic part with the velocities relative to the scenario's mean flow (0 but in a
  // sheared periodic box)
  for (std::size_t k = 0; k < p_.n_system; ++k) {
    const double vx = p_.vx[k] - scen_->streaming_vx(p_.y[k]);
    kxx += p_.m[k] * vx * vx;
    kxy += p_.m[k] * vx * p_.vy[k];
    kyy += p_.m[k] * p_.vy[k] * p_.vy[k];
  }
  s.sxx = (t.vxx + kxx) / area;
  s.syy = (t.vyy + kyy) / area;
  s.sxy = (0.5 * (t.vxy + t.vyx) + kxy) / area;
  s.p_stress = 0.5 * (s.sxx + s.syy);
  for (std::uint8_t f : pl_.flags) {
    s.n_contacts += (f & pairflag::contact) ? 1 : 0;
    s.n_bridges += (f & pairflag::bridge) ? 1 : 0;
  }
  return s;
}

StepEvents Simulation::step() {
  StepEvents ev;
  const std::int64_t n = step_;
  const double dt = cfg_.dt;
  {
    StageScope sc(timers_, Stage::protocol);
    scen_->protocol(p_, dom_, n);
  }
  bool far = false;
  {
    // with the rebuild check and the force pass's preparation of the same rows
    StageScope sc(timers_, Stage::kick_drift);
    const ForcePrep prep(p_, fp_, scratch_);
    far = kick_drift_prepare(p_, dt, threads_, nb_.drift_check(p_.size(), &dom_), row_work(prep));
  }
  {
    StageScope sc(timers_, Stage::neighbor);
    if (far) rebuild();
  }
  const bool sample = want_sample(n + 1);
  StepTotals tot;
  const bool counts = prof_ && profile_counts();
  const int slot = prof_ ? profile_slot(n + 1) : -1;
  if (prof_) {
    StageScope sc(timers_, Stage::diagnostics);
    prof_->before_pass(p_, pl_, dom_, counts, slot);
  }
  {
    StageScope sc(timers_, Stage::force);
    if (shares_.on) shares_.mark(pl_);
    // a rebuild reorders the particles: their records are packed again
    tot = force_pass(p_, pl_, dom_, fp_, scratch_, sample || scen_->needs_virial(n), threads_, !far);
  }
  collect_events(n + 1, true);  // at the positions of the pass, in the phase the step ran in
  {
    StageScope sc(timers_, Stage::kick);
    half_kick(p_, dt, threads_);
  }
  double ew = 0.0;
  {
    StageScope sc(timers_, Stage::ledger);
    ew = scen_->ledger(p_, dom_, tot, false);
    ledger_.add(tot, ew);
    if (shares_.on) shares_.find_ended(pl_);
    if (prof_) {
      // the pass's ruptures, and the pairs whose own sums the shares hand out, deposited
      // now; a skin wider than d̄ would place the others farther than that: then every step
      prof_->after_pass(p_, pl_, dom_, scratch_.rec, tot.ruptured, counts, shares_.on ? &shares_.ended() : nullptr);
      if (cfg_.skin > 1.0) prof_->deposit(p_, pl_, dom_);
    }
    if (shares_.on) shares_.hand_out(scratch_.rec, p_, pl_);
  }
  last_tot_ = tot;
  step_ = n + 1;
  {
    StageScope sc(timers_, Stage::diagnostics);
    diagnostics(ev, tot, ew, sample);
  }
  if (end_step_ >= 0 && step_ >= end_step_) ev.done = true;
  return ev;
}

void Simulation::diagnostics(StepEvents& ev, const StepTotals& tot, double ew, bool sample) {
  const CycleClock* clk = clock();
  const bool cycling = clk && stats_.active();
  if (cycling) {
    stats_.add_step(tot, ew, clk->alpha_at(step_), clk->rising_at(step_));
  }
  // the profiles' samples, at their own interval (a sample's kernel sums cost several steps)
  if (prof_ && cycling && step_ % cfg_.profiles_sample_every == 0)
    prof_->add_sample(p_, contact::contact_table(p_, pl_, dom_, fp_));
  if (prof_ && !clk) profile_window(ev);
  if (sample) {
    ev.sampled = true;
    ev.sample = make_sample(tot);
    if (cycling) stats_.add_sample(ev.sample, clk->alpha_at(step_), clk->rising_at(step_));
    if (scen_->on_sample(p_, step_, static_cast<double>(step_ - last_sample_step_) * cfg_.dt)) {
      // the scenario's clock started: cycle 1 begins
      ev.phase_changed = true;
      begin_cycle(1, stored());
      d2_.active = false;
    }
    last_sample_step_ = step_;
  }
  if (!clk || !stats_.active()) return;
  d2min_step(ev);
  if (!clk->is_cycle_end(step_)) return;
  const Stored st = stored();
  ev.cycle_row = stats_.end_cycle(step_, st, ev.bin_rows);
  if (prof_) end_profiles(ev, ev.cycle_row.cycle, ev.cycle_row.phase);
  ev.cycle_ended = true;
  const Phase before = scen_->phase();
  const bool done = scen_->cycles()->on_cycle_end(step_, ev.cycle_row);
  ev.phase_changed = ev.phase_changed || scen_->phase() != before;
  if (done) {
    ev.done = true;
  } else {
    begin_cycle(ev.cycle_row.cycle + 1, st);
    d2min_step(ev);  // start the first interval of the new cycle
  }
}

void Simulation::begin_cycle(std::int64_t cycle, const Stored& s) {
  stats_.begin_cycle(cycle, scen_->phase(), step_, s);
  if (prof_) prof_->begin_cycle(p_, dom_);
}

void Simulation::d2min_step(StepEvents& ev) {
  // D²min (diag/d2min.cpp) takes neighbourhoods in open coordinates: not in a periodic box
  // (its cycles report nan)
  if (dom_.periodic()) return;
  const CycleClock& clk = *clock();
  const std::int64_t spc = clk.steps_per_cycle();
  const std::int64_t off = clk.offset_in_cycle(step_);
  if (d2_.active && step_ - d2_.start_step == d2_steps_) {
    std::vector<double> x1(id_of_slot_.size()), y1(id_of_slot_.size());
    for (std::size_t k = 0; k < p_.n_system; ++k) {
      const auto s = static_cast<std::size_t>(slot_of_id_[static_cast<std::size_t>(p_.id[k])]);
      x1[s] = p_.x[k];
      y1[s] = p_.y[k];
    }
    d2_last_ = d2min(d2_.x0, d2_.y0, x1, y1, cfg_.d2min_radius);
    const std::int64_t mid = d2_.start_step + d2_steps_ / 2;
    stats_.add_d2min(finite_mean(d2_last_), clk.alpha_at(mid), clk.rising_at(mid));
    ev.d2min_ready = true;
    d2_.active = false;
  }
  if (!d2_.active && off % d2_steps_ == 0 && off + d2_steps_ <= spc) {
    d2_.active = true;
    d2_.start_step = step_;
    d2_.x0.assign(id_of_slot_.size(), 0.0);
    d2_.y0.assign(id_of_slot_.size(), 0.0);
    for (std::size_t k = 0; k < p_.n_system; ++k) {
      const auto s = static_cast<std::size_t>(slot_of_id_[static_cast<std::size_t>(p_.id[k])]);
      d2_.x0[s] = p_.x[k];
      d2_.y0[s] = p_.y[k];
    }
  }
}

void Simulation::check_health(bool dynamics) const {
  const double t = time();
  for (std::size_t k = 0; k < p_.n_system; ++k) {
    if (!std::isfinite(p_.x[k]) || !std::isfinite(p_.y[k]) || !std::isfinite(p_.vx[k]) || !std::isfinite(p_.vy[k]) ||
        !std::isfinite(p_.omega[k]))
      throw HealthError(
          fmt::format("step {} (t = {:.6g}): particle id {} has a non-finite state (x = {}, y = {}, vx = {}, "
                      "vy = {}, omega = {}): the integration blew up; reduce time.dt (now {})",
                      step_, t, p_.id[k], p_.x[k], p_.y[k], p_.vx[k], p_.vy[k], p_.omega[k], cfg_.dt));
  }
  if (dynamics) check_dynamics(t);
  for (std::size_t q = 0; q < pl_.size(); ++q) {
    if (!(pl_.flags[q] & pairflag::contact)) continue;
    const auto i = static_cast<std::size_t>(pl_.i[q]), j = static_cast<std::size_t>(pl_.j[q]);
    double dx = p_.x[i] - p_.x[j], dy = p_.y[i] - p_.y[j];
    dom_.min_image(dx, dy);
    const double ov = pl_.dsum_half[q] - std::sqrt(dx * dx + dy * dy);
    const double dmin = std::min(p_.d[i], p_.d[j]);
    if (ov > cfg_.max_overlap * dmin)
      throw HealthError(
          fmt::format("step {} (t = {:.6g}): particles id {} and id {} at ({:.4g}, {:.4g}) overlap by {:.4g}, "
                      "{:.3g} of the smaller diameter (limit health.max_overlap = {}): the forces are too "
                      "large for the spring; lower protocol.p_init or time.dt, or raise health.max_overlap",
                      step_, t, p_.id[i], p_.id[j], p_.x[i], p_.y[i], ov, ov / dmin, cfg_.max_overlap));
  }
  const std::string why = scen_->check_health(p_, step_, t);
  if (!why.empty()) throw HealthError(why);
}

void Simulation::check_dynamics(double t) const {
  // The displacement per step against the Verlet skin (LAMMPS's "dangerous builds"): a
  // particle that moves more than skin/2 in one step can pass through a neighbour between
  // two list builds, unseen by the contact law.
  {
    const double lim = 0.5 * cfg_.skin;
    double worst = 0;
    std::size_t kw = 0;
    for (std::size_t k = 0; k < p_.size(); ++k) {
      const double v = std::hypot(p_.vx[k], p_.vy[k]);  // (no overflow of v² for a huge v)
      if (!(v <= worst)) {
        worst = v;
        kw = k;
      }
    }
    const double step_len = worst * cfg_.dt;
    if (!(step_len <= lim))
      throw HealthError(
          fmt::format("step {} (t = {:.6g}): particle id {} moves {:.4g} per step (speed {:.4g} × time.dt {}), "
                      "more than half the Verlet skin (neighbor.skin / 2 = {}): it can pass through a neighbour "
                      "between two neighbour-list builds; lower time.dt or the speeds, or raise neighbor.skin",
                      step_, t, p_.id[kw], step_len, worst, cfg_.dt, lim));
  }
  // Energies: a diameter or velocity so large that a mass or an energy is no longer a finite
  // number makes every later number meaningless.
  {
    double ek = 0;
    std::size_t kbad = p_.n_system;
    for (std::size_t k = 0; k < p_.n_system; ++k) {
      const double e = 0.5 * p_.m[k] * (p_.vx[k] * p_.vx[k] + p_.vy[k] * p_.vy[k]) +
                       (p_.inv_I[k] > 0 ? 0.5 * p_.omega[k] * p_.omega[k] / p_.inv_I[k] : 0.0);
      if (!std::isfinite(e) || !std::isfinite(p_.m[k]) || !(p_.inv_m[k] > 0)) {
        kbad = k;
        break;
      }
      ek += e;
    }
    if (kbad < p_.n_system)
      throw HealthError(
          fmt::format("step {} (t = {:.6g}): particle id {} (d = {}, m = {}, vx = {}, vy = {}, omega = {}) has a "
                      "kinetic energy or mass that is not a finite number: the diameters or velocities are "
                      "beyond what double precision holds; check the input (particles.file, the shear cell's "
                      "diameters)",
                      step_, t, p_.id[kbad], p_.d[kbad], p_.m[kbad], p_.vx[kbad], p_.vy[kbad], p_.omega[kbad]));
    const std::pair<const char*, double> channels[] = {{"kinetic energy", ek},
                                                       {"wall work e_w", ledger_.e_w},
                                                       {"bridge rupture e_bb", ledger_.e_bb},
                                                       {"normal damping", ledger_.damp_n},
                                                       {"tangential damping", ledger_.damp_t},
                                                       {"Coulomb slip", ledger_.slip}};
    for (const auto& [name, v] : channels)
      if (!std::isfinite(v))
        throw HealthError(
            fmt::format("step {} (t = {:.6g}): the energy ledger's {} is {}: the integration blew up; reduce "
                        "time.dt (now {})",
                        step_, t, name, v, cfg_.dt));
  }
}

std::uint64_t Simulation::state_hash() const {
  std::vector<std::size_t> order(p_.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p_.id[a] < p_.id[b]; });
  Fnv1a h;
  for (std::size_t k : order) {
    const double v[5] = {p_.x[k], p_.y[k], p_.vx[k], p_.vy[k], p_.omega[k]};
    h.add(v, sizeof v);
  }
  return h.value();
}

}  // namespace wetdem

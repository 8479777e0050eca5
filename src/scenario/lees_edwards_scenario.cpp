#include "scenario/lees_edwards_scenario.hpp"

#include <fmt/format.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <tuple>

#include "core/error.hpp"
#include "scenario/periodic_box.hpp"

namespace wetdem {

namespace {
/// Areal mass density of the disks in m̄/d̄² (a disk of diameter 1 has mass 1): ρ = 4/π.
constexpr double kRho = 4.0 / std::numbers::pi;
}  // namespace

LeesEdwardsScenario::LeesEdwardsScenario(const ScenarioContext& ctx, const LeesEdwardsConfig& cfg)
    : ctx_(ctx), cfg_(cfg) {
  const std::int64_t spc = cfg_.oscillatory ? std::llround(cfg_.period / ctx_.dt)
                                            : std::llround(cfg_.window / (std::fabs(cfg_.shear_rate) * ctx_.dt));
  clock_ = CycleClock(cfg_.oscillatory ? cfg_.amplitude : cfg_.window, std::max<std::int64_t>(1, spc), ctx_.dt);
  box_.p_target = cfg_.p_target;
  box_.cohesion_force = ctx_.cohesion_force;
  history_.push_back({Phase::compress, 0, -1, 0, ""});
}

std::vector<ParticleSpec> LeesEdwardsScenario::build(Rng& rng) {
  const auto n = static_cast<std::size_t>(cfg_.n_particles);
  std::vector<ParticleSpec> s(n);
  double area = 0.0;
  for (auto& p : s) {
    p.d = rng.uniform(cfg_.d_min, cfg_.d_max);
    area += 0.25 * std::numbers::pi * p.d * p.d;
  }
  const double box = area / cfg_.phi_init;
  const double lx = std::sqrt(box * cfg_.aspect), ly = box / lx;
  dom_.periodic_x = dom_.periodic_y = dom_.lees_edwards = true;
  dom_.xlo = -0.5 * lx;
  dom_.xhi = 0.5 * lx;
  dom_.ylo = -0.5 * ly;
  dom_.yhi = 0.5 * ly;
  // random sequential addition, periodic (no shift yet): no overlaps at the start
  constexpr int kTries = 20000;
  for (std::size_t k = 0; k < n; ++k) {
    bool placed = false;
    for (int t = 0; t < kTries && !placed; ++t) {
      const double x = rng.uniform(dom_.xlo, dom_.xhi), y = rng.uniform(dom_.ylo, dom_.yhi);
      placed = true;
      for (std::size_t q = 0; q < k && placed; ++q) {
        double dx = x - s[q].x, dy = y - s[q].y;
        dom_.min_image(dx, dy);
        const double c = 0.5 * (s[k].d + s[q].d);
        placed = dx * dx + dy * dy >= c * c;
      }
      if (placed) {
        s[k].x = x;
        s[k].y = y;
      }
    }
    if (!placed)
      throw InputError(
          fmt::format("lees_edwards.phi_init = {}: could not place disk {} of {} without overlap by random "
                      "addition; allowed: a smaller phi_init (≤ 0.5 is safe)",
                      cfg_.phi_init, k + 1, n));
  }
  box_.lx = lx;
  box_.ly = ly;
  return s;
}

void LeesEdwardsScenario::attach(const Particles& p) {
  (void)p;
  box_.lx = dom_.lx();
  box_.ly = dom_.ly();
}

std::int64_t LeesEdwardsScenario::end_step() const {
  return ctx_.t_end > 0 ? std::llround(ctx_.t_end / ctx_.dt) : -1;
}

double LeesEdwardsScenario::strain_at(std::int64_t step) const {
  if (!clock_.started() || step <= clock_.shear_start()) return 0.0;
  if (cfg_.oscillatory) return clock_.alpha_at(step);
  return cfg_.shear_rate * ctx_.dt * static_cast<double>(step - clock_.shear_start());
}

void LeesEdwardsScenario::protocol(Particles& p, Domain& dom, std::int64_t step) {
  const double dt = ctx_.dt;
  // 1. a particle that left the box in y comes in from the other side with its image's
  //    position and x velocity (the image's velocity jump γ̇ ly); the change of its kinetic
  //    energy is boundary work, and the pair sum S of the last force pass is taken in the
  //    new images (every pair of the particle changes k by the same amount: S loses kw ×
  //    the pair force on it). The y velocity is kept: the images' vertical velocity (the
  //    servo's d ly/dt) would change the pack's momentum at every crossing and leave it
  //    drifting; pairs across the boundary still see it (the relative velocity of the
  //    images), so nothing but that slow rate is lost.
  const double ly = dom_.ly();
  for (std::size_t k = 0; k < p.n_system; ++k) {
    if (p.y[k] >= dom_.ylo && p.y[k] < dom_.yhi) continue;
    const double kw = std::floor((p.y[k] - dom_.ylo) / ly);
    const double e0 = 0.5 * p.m[k] * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k]);
    p.y[k] -= kw * ly;
    p.x[k] = dom_.wrap_x(p.x[k] - kw * dom_.le_shift);
    p.vx[k] -= kw * dom_.le_vx;
    wrap_work_ += 0.5 * p.m[k] * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k]) - e0;
    s_old_x_ -= kw * p.fx[k];
    s_old_y_ -= kw * p.fy[k];
  }
  // 2. the box height: servo to p_target while compressing and, at constant stress, while
  //    shearing (first order: d ly/dt = (p_yy − p_target) / servo_damping)
  const bool servo = phase_ == Phase::compress || (shearing() && cfg_.constant_stress);
  d_ly_ = servo ? dt * (p_yy_ - cfg_.p_target) / cfg_.servo_damping : 0.0;
  dom_.yhi += d_ly_;
  dom_.le_vy = d_ly_ / dt;
  // 3. the shear: the images move by Δγ ly during the step
  const double g1 = strain_at(step + 1), g0 = strain_at(step);
  d_shift_ = (g1 - g0) * dom_.ly();
  gamma_ += g1 - g0;
  double sh = dom_.le_shift + d_shift_;
  sh -= dom_.lx() * std::floor(sh / dom_.lx());
  dom_.le_shift = sh < dom_.lx() ? sh : 0.0;
  dom_.le_vx = d_shift_ / dt;
  dom_.le_travel += std::fabs(d_shift_) + std::fabs(d_ly_);
  box_.strain = gamma_;
  box_.shear_rate = (g1 - g0) / dt;
  box_.lx = dom_.lx();
  box_.ly = dom_.ly();
  dom = dom_;
}

bool LeesEdwardsScenario::needs_virial(std::int64_t step) const {
  (void)step;
  return phase_ == Phase::compress || (shearing() && cfg_.constant_stress);
}

double LeesEdwardsScenario::ledger(Particles& p, const Domain& dom, const StepTotals& t, bool initial) {
  (void)dom;
  double w = 0.0;
  if (!initial) w = 0.5 * (s_old_x_ + t.le_fx) * d_shift_ + 0.5 * (s_old_y_ + t.le_fy) * d_ly_ + wrap_work_;
  wrap_work_ = 0.0;
  s_old_x_ = t.le_fx;
  s_old_y_ = t.le_fy;
  if (initial || needs_virial(0)) {
    double kyy = 0.0;
    for (std::size_t k = 0; k < p.n_system; ++k) kyy += p.m[k] * p.vy[k] * p.vy[k];
    p_yy_ = (t.vyy + kyy) / (dom_.lx() * dom_.ly());
  }
  return w;
}

double LeesEdwardsScenario::fill_sample(Sample& s, const Domain& dom) const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  s.p1 = s.p2 = s.p_cf = s.gap = nan;
  return dom.lx() * dom.ly();
}

double LeesEdwardsScenario::streaming_vx(double y) const {
  return box_.shear_rate * (y - 0.5 * (dom_.ylo + dom_.yhi));
}

void LeesEdwardsScenario::start_phase(Phase ph, std::int64_t step, std::string reason) {
  PhaseRecord& last = history_.back();
  last.end_step = step;
  last.cycles = cycles_in_phase_;
  last.reason = std::move(reason);
  history_.push_back({ph, step, -1, 0, ""});
  phase_ = ph;
  cycles_in_phase_ = 0;
}

bool LeesEdwardsScenario::on_sample(const Particles& p, std::int64_t step, double dt_since_last) {
  if (phase_ != Phase::compress) return false;
  double ke = 0.0;
  for (std::size_t k = 0; k < p.n_system; ++k) ke += 0.5 * p.m[k] * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k]);
  ke_per_particle_ = p.n_system ? ke / static_cast<double>(p.n_system) : 0.0;
  const bool rest =
      ke_per_particle_ < cfg_.compress_ke_tol && std::fabs(p_yy_ - cfg_.p_target) < cfg_.compress_p_tol * cfg_.p_target;
  hold_time_ = rest ? hold_time_ + dt_since_last : 0.0;
  const double t = static_cast<double>(step) * ctx_.dt;
  std::string reason;
  if (hold_time_ >= cfg_.compress_hold_time)
    reason = "at rest";
  else if (t >= cfg_.compress_max_time)
    reason = fmt::format("compress_max_time = {} reached before rest", cfg_.compress_max_time);
  if (reason.empty()) return false;
  start_phase(cfg_.settle_cycles > 0 ? Phase::settle : Phase::measure, step, reason);
  clock_.start(step);
  return true;
}

bool LeesEdwardsScenario::on_cycle_end(std::int64_t step, const CycleRow& row) {
  (void)row;
  ++cycles_in_phase_;
  if (phase_ == Phase::settle && cycles_in_phase_ >= cfg_.settle_cycles) {
    start_phase(Phase::measure, step, fmt::format("settle_cycles = {} done", cfg_.settle_cycles));
  } else if (phase_ == Phase::measure && cycles_in_phase_ >= cfg_.measure_cycles) {
    start_phase(Phase::done, step, fmt::format("measure_cycles = {} done", cfg_.measure_cycles));
    return true;
  }
  return false;
}

bool LeesEdwardsScenario::reopen() {
  // the measure phase goes on (lees_edwards.measure_cycles extended): drop the done record
  if (phase_ != Phase::done || history_.size() < 2 || history_[history_.size() - 2].phase != Phase::measure)
    return false;
  history_.pop_back();
  PhaseRecord& m = history_.back();
  m.end_step = -1;
  m.reason.clear();
  phase_ = Phase::measure;
  cycles_in_phase_ = m.cycles;
  return true;
}

std::optional<std::string> LeesEdwardsScenario::restart_as_new_run(const Particles& p) {
  (void)p;
  // the protocol from its beginning (compression at the box as it is), the new config's
  // clock not started, no strain imposed yet; the box keeps its size and the images their
  // shift (the pairs across the boundary stay as they are), at rest until the protocol
  // moves them. The ledger terms come again from the first force pass (initial ledger()).
  const std::int64_t spc = cfg_.oscillatory ? std::llround(cfg_.period / ctx_.dt)
                                            : std::llround(cfg_.window / (std::fabs(cfg_.shear_rate) * ctx_.dt));
  clock_ = CycleClock(cfg_.oscillatory ? cfg_.amplitude : cfg_.window, std::max<std::int64_t>(1, spc), ctx_.dt);
  phase_ = Phase::compress;
  history_.assign(1, {Phase::compress, 0, -1, 0, ""});
  cycles_in_phase_ = 0;
  hold_time_ = gamma_ = d_shift_ = d_ly_ = s_old_x_ = s_old_y_ = wrap_work_ = p_yy_ = ke_per_particle_ = 0.0;
  dom_.le_vx = dom_.le_vy = 0.0;
  box_.strain = box_.shear_rate = 0.0;
  box_.p_target = cfg_.p_target;
  box_.cohesion_force = ctx_.cohesion_force;
  box_.lx = dom_.lx();
  box_.ly = dom_.ly();
  return std::string();
}

std::int64_t LeesEdwardsScenario::measure_cycles_done() const {
  return wetdem::measure_cycles_done(phase_, cycles_in_phase_, history_);
}

std::string LeesEdwardsScenario::check_health(const Particles& p, std::int64_t step, double t) const {
  // a particle more than a box height outside the box moved more than that in one step
  const double ly = dom_.ly();
  for (std::size_t k = 0; k < p.n_system; ++k)
    if (p.y[k] < dom_.ylo - ly || p.y[k] >= dom_.yhi + ly)
      return fmt::format(
          "step {} (t = {:.6g}): particle id {} at y = {:.4g} is more than a box height (ly = {:.4g}) "
          "outside the Lees–Edwards box: the integration blew up; lower time.dt or the shear rate",
          step, t, p.id[k], p.y[k], ly);
  // the box against the interaction range, at the start (a refusal, exit 2) and as the servo
  // shrinks it: the same check as any periodic box's (periodic_box.hpp)
  const InteractionRange range = interaction_range(p, ctx_.capillary, ctx_.bridge);
  for (const auto& [side, what, len] : {std::tuple{"ly", "high", ly}, std::tuple{"lx", "wide", dom_.lx()}}) {
    const std::string why = periodic_length_too_small(len, range);
    if (!why.empty())
      return fmt::format(
          "step {} (t = {:.6g}): the Lees–Edwards box is {} = {:.4g} {}, too small for this pack: {}. Its box holds "
          "lees_edwards.n_particles = {} disks at lees_edwards.aspect = {} (lx/ly{}): raise n_particles, or "
          "bring aspect closer to 1",
          step, t, side, len, what, why, cfg_.n_particles, cfg_.aspect,
          step > 0 ? ", then the servo to lees_edwards.p_target changed ly" : "");
  }
  return {};
}

template <class A, class S>
void LeesEdwardsScenario::state_fields(A& a, S& s) {
  constexpr bool reads = io::reads<A>;
  a.section("lees_edwards");
  a.field("xlo", s.dom_.xlo);
  a.field("xhi", s.dom_.xhi);
  a.field("ylo", s.dom_.ylo);
  a.field("yhi", s.dom_.yhi);
  a.field("le_shift", s.dom_.le_shift);
  a.field("le_vx", s.dom_.le_vx);
  a.field("le_vy", s.dom_.le_vy);
  a.field("le_travel", s.dom_.le_travel);
  phase_clock_fields(a, s.phase_, static_cast<Phase>(kLastPhase), s.clock_, s.cycles_in_phase_, s.hold_time_);
  a.field("gamma", s.gamma_);
  a.field("d_shift", s.d_shift_);
  a.field("d_ly", s.d_ly_);
  a.field("s_old_x", s.s_old_x_);
  a.field("s_old_y", s.s_old_y_);
  a.field("wrap_work", s.wrap_work_);
  a.field("p_yy", s.p_yy_);
  a.field("ke_per_particle", s.ke_per_particle_);
  a.field("strain", s.box_.strain);
  a.field("shear_rate", s.box_.shear_rate);
  phase_history_fields(a, s.history_);
  if constexpr (reads) {
    if (s.history_.empty()) a.bad("n_phases", "is not a phase count");
    s.dom_.periodic_x = s.dom_.periodic_y = s.dom_.lees_edwards = true;
    s.box_.lx = s.dom_.lx();
    s.box_.ly = s.dom_.ly();
  }
}

void LeesEdwardsScenario::save(io::FieldWriter& w) const {
  state_fields(w, *this);
}

void LeesEdwardsScenario::load(io::FieldReader& r) {
  LeesEdwardsScenario s = *this;  // parse into a copy: *this changes only if all of it is good
  state_fields(r, s);
  *this = std::move(s);
}

std::vector<std::pair<std::string, double>> LeesEdwardsScenario::summary_values() const {
  const double rate =
      cfg_.oscillatory ? 2.0 * std::numbers::pi * cfg_.amplitude / cfg_.period : std::fabs(cfg_.shear_rate);
  return {{"box_lx", dom_.lx()},
          {"box_ly", dom_.ly()},
          {"p_target", cfg_.p_target},
          {"shear_rate_nominal", rate},
          {"inertial_number_nominal", rate * std::sqrt(kRho / cfg_.p_target)},
          {"cohesion_number_nominal", ctx_.cohesion_force / cfg_.p_target}};
}

std::int64_t LeesEdwardsScenario::cycles_left() const {
  if (phase_ == Phase::compress) return -1;
  return cfg_.measure_cycles + (phase_ == Phase::settle ? cfg_.settle_cycles : 0);
}

namespace {

/// Contradictions between the Lees–Edwards keys (and with time.dt).
void check_lees_edwards(const config::Tree& t, const LeesEdwardsConfig& e) {
  auto where = [&](const char* key) { return fmt::format("{} ({})", key, t.origin(key)); };
  const double dt = t.get_real("time.dt"), d2min_interval = t.get_real("analysis.d2min_interval");
  const std::int64_t sample_every = t.get_int("analysis.sample_every");
  if (t.get_bool("domain.periodic_x") || t.get_bool("domain.periodic_y"))
    throw InputError(
        "domain.periodic_x/periodic_y are for the particles scenario; the Lees–Edwards box is periodic by "
        "construction");
  if (t.get_bool("physics.gravity"))
    throw InputError(
        fmt::format("{} = true is not allowed with scenario.type = \"lees_edwards\" (a box periodic in y has no "
                    "floor); allowed: false",
                    where("physics.gravity")));
  if (e.d_min > e.d_max)
    throw InputError(fmt::format("lees_edwards.d_min = {} is larger than lees_edwards.d_max = {}: need d_min ≤ d_max",
                                 e.d_min, e.d_max));
  if (!e.oscillatory && e.shear_rate == 0.0)
    throw InputError(fmt::format("{} = 0 with lees_edwards.mode = \"steady\": allowed a non-zero rate in [-10, 10]",
                                 where("lees_edwards.shear_rate")));
  const double spc = e.oscillatory ? e.period / dt : e.window / (std::fabs(e.shear_rate) * dt);
  if (spc < 100.0)
    throw InputError(
        fmt::format("a cycle of the Lees–Edwards shear is {:.3g} time steps ({}): allowed at least 100; "
                    "raise lees_edwards.{} or lower time.dt",
                    spc, e.oscillatory ? "period / time.dt" : "window / (|shear_rate| time.dt)",
                    e.oscillatory ? "period" : "window (or lower |shear_rate|)"));
  if (spc > kMaxRunSteps)
    throw InputError(fmt::format("a cycle of the Lees–Edwards shear is {:.3g} time steps: allowed at most {:.0e}", spc,
                                 kMaxRunSteps));
  if (static_cast<double>(sample_every) > spc)
    throw InputError(
        fmt::format("{} = {} steps is longer than a cycle of the shear ({:.0f} steps): allowed "
                    "analysis.sample_every ≤ {:.0f}",
                    where("analysis.sample_every"), sample_every, spc, spc));
  if (d2min_interval * spc < 1.0)
    throw InputError(
        fmt::format("analysis.d2min_interval = {} of a cycle is shorter than one time step", d2min_interval));
}

/// The [lees_edwards] keys.
LeesEdwardsConfig resolve_lees_edwards(const config::Tree& t) {
  LeesEdwardsConfig le;
  le.n_particles = t.get_int("lees_edwards.n_particles");
  le.d_min = t.get_real("lees_edwards.d_min");
  le.d_max = t.get_real("lees_edwards.d_max");
  le.phi_init = t.get_real("lees_edwards.phi_init");
  le.aspect = t.get_real("lees_edwards.aspect");
  le.oscillatory = t.get_string("lees_edwards.mode") == "oscillatory";
  le.shear_rate = t.get_real("lees_edwards.shear_rate");
  le.amplitude = t.get_real("lees_edwards.amplitude");
  le.period = t.get_real("lees_edwards.period");
  le.window = t.get_real("lees_edwards.window");
  le.constant_stress = t.get_string("lees_edwards.normal") == "stress";
  le.p_target = t.get_real("lees_edwards.p_target");
  le.servo_damping = t.get_real("lees_edwards.servo_damping");
  le.compress_max_time = t.get_real("lees_edwards.compress_max_time");
  le.compress_ke_tol = t.get_real("lees_edwards.compress_ke_tol");
  le.compress_p_tol = t.get_real("lees_edwards.compress_p_tol");
  le.compress_hold_time = t.get_real("lees_edwards.compress_hold_time");
  le.settle_cycles = t.get_int("lees_edwards.settle_cycles");
  le.measure_cycles = t.get_int("lees_edwards.measure_cycles");
  check_lees_edwards(t, le);
  return le;
}

/// The [lees_edwards] keys (docs/experiments/lees_edwards.md), between the shear cell's
/// [shear_cell] and [walls] where config files have had them.
std::vector<config::KeyBlock> lees_edwards_keys() {
  using namespace config::key;
  std::vector<config::KeyDef> r;
  r.push_back(integer("lees_edwards.n_particles", 400, 2, 1e8, "", "number of disks in the periodic box"));
  r.push_back(
      real("lees_edwards.d_min", 0.8, 0.0, 10.0, true, false, "d̄", "smallest diameter (uniform in [d_min, d_max])"));
  r.push_back(real("lees_edwards.d_max", 1.2, 0.0, 10.0, true, false, "d̄", "largest diameter"));
  r.push_back(real("lees_edwards.phi_init", 0.45, 0.0, 0.55, true, false, "",
                   "packing fraction of the random initial placement (the box is then compressed to p_target)"));
  r.push_back(real("lees_edwards.aspect", 0.6, 0.05, 20.0, false, false, "",
                   "lx/ly of the initial box (the compression shortens ly: 0.6 gives a box about square)"));
  r.push_back(string("lees_edwards.mode", "steady", {"steady", "oscillatory"},
                     "steady shear at shear_rate, or oscillatory: γ(t) = amplitude sin(2πt/period)"));
  r.push_back(real("lees_edwards.shear_rate", 1e-3, -10.0, 10.0, false, false, "1/τc", "γ̇ of the steady mode (≠ 0)"));
  r.push_back(
      real("lees_edwards.amplitude", 0.1, 0.0, 100.0, true, false, "", "strain amplitude γ0 of the oscillatory mode"));
  r.push_back(
      real("lees_edwards.period", 2000.0, 0.0, inf, true, false, "τc", "period of the oscillatory mode (one cycle)"));
  r.push_back(real("lees_edwards.window", 0.5, 0.0, 1e6, true, false, "",
                   "strain per cycle of the steady mode (the statistics of cycles.csv run over these windows)"));
  r.push_back(string(
      "lees_edwards.normal", "stress", {"stress", "volume"},
      "while shearing: constant normal stress (the box height servo-controlled to p_target) or constant volume"));
  r.push_back(real("lees_edwards.p_target", 0.1, 0.0, 10.0, true, false, "m̄/τc²",
                   "normal stress p_yy: the compression's target and, with normal = \"stress\", the shear's"));
  r.push_back(real("lees_edwards.servo_damping", 1.0, 0.0, 1e9, true, false, "m̄/(d̄ τc)",
                   "box-height servo: d ly/dt = (p_yy − p_target) / servo_damping"));
  r.push_back(real("lees_edwards.compress_max_time", 5000.0, 0.0, inf, true, false, "τc",
                   "the compression stops here even if not at rest"));
  r.push_back(real("lees_edwards.compress_ke_tol", 1e-7, 0.0, inf, true, false, "m̄d̄²/τc² per particle",
                   "at rest when the kinetic energy per particle is below this ..."));
  r.push_back(real("lees_edwards.compress_p_tol", 0.01, 0.0, 1.0, true, true, "",
                   "... and p_yy is within this fraction of p_target ..."));
  r.push_back(
      real("lees_edwards.compress_hold_time", 20.0, 0.0, inf, false, false, "τc", "... continuously for this long"));
  r.push_back(integer("lees_edwards.settle_cycles", 1, 0, 1e6, "cycles",
                      "cycles (steady: strain windows) sheared before measuring"));
  r.push_back(integer("lees_edwards.measure_cycles", 4, 1, 1e6, "cycles",
                      "measured cycles (steady: strain windows); then the run ends"));
  return {{"walls", std::move(r)}};
}

}  // namespace

ScenarioType lees_edwards_scenario_type() {
  ScenarioType st;
  st.name = "lees_edwards";
  st.doc = "a Lees–Edwards periodic box ([lees_edwards])";
  st.keys = lees_edwards_keys();
  st.resolve = [](const config::Tree& t) { return std::any(resolve_lees_edwards(t)); };
  st.make = [](const ScenarioContext& ctx, const std::any& c) -> std::unique_ptr<Scenario> {
    return std::make_unique<LeesEdwardsScenario>(ctx, scenario_config_as<LeesEdwardsConfig>(c, "lees_edwards"));
  };
  st.resume_keys = {"lees_edwards.measure_cycles"};
  // a run --from another takes the source's particles and box (restart_as_new_run); the
  // config must build a pack of the same disks for the checkpoint to fit it
  st.from_fixed_keys = {"lees_edwards.n_particles", "lees_edwards.d_min", "lees_edwards.d_max", "lees_edwards.phi_init",
                        "lees_edwards.aspect"};
  st.events_by_default = true;  // bridge events are rare: output.events on
  return st;
}

}  // namespace wetdem

#include "scenario/shear_protocol.hpp"

#include <fmt/format.h>

#include <cmath>
#include <numbers>

#include "core/units.hpp"

namespace wetdem {

void ShearProtocol::init(const ShearCellConfig& c, double dt, double gravity, const ShearCellGeometry& geo,
                         const Particles& p) {
  lx_ = geo.lx;
  weight_ = 0;
  for (std::size_t k = 0; k < p.n_system; ++k) weight_ += p.m[k] * gravity;
  wall_d_ = geo.wall_d;
  dt_ = dt;
  p_init_ = c.p_init;
  // a cycle starts at α = 0 shearing up (the paper), or down: α(t) = ±α_m sin(2πt/T);
  // the period is rounded to a whole number of steps
  clock_ = CycleClock(c.first_down ? -c.alpha_max : c.alpha_max, std::llround(c.period / dt), dt);
  damping_ = c.wall_damping;
  ke_tol_ = c.compress_ke_tol;
  v_tol_ = c.compress_v_tol;
  p_tol_ = c.compress_p_tol;
  hold_needed_ = c.compress_hold_time;
  compress_max_time_ = c.compress_max_time;
  servo_min_ = c.servo_min_cycles;
  servo_max_ = c.servo_max_cycles;
  fixed_min_ = c.fixed_min_cycles;
  fixed_max_ = c.fixed_max_cycles;
  measure_ = c.measure_cycles;
  servo_tol_ = c.servo_tol;
  fixed_tol_ = c.fixed_tol;

  n_system_ = p.n_system;
  const std::size_t nw = p.size() - p.n_system;
  shape_.assign(nw, 0.0);
  y_prev_.assign(nw, 0.0);
  fx_prev_.assign(nw, 0.0);
  fy_prev_.assign(nw, 0.0);
  walls_.fill(WallState{});
  for (WallState& ws : walls_) ws.begin = ws.end = -1;
  for (std::size_t k = p.n_system; k < p.size(); ++k) {
    const int w = p.wall[k];
    if (w < 0 || w >= kNumWalls) continue;
    WallState& ws = walls_[static_cast<std::size_t>(w)];
    if (ws.begin < 0) ws.begin = static_cast<std::int32_t>(k);
    ws.end = static_cast<std::int32_t>(k + 1);
    const double xr = 2.0 * p.x[k] / lx_;
    shape_[k - n_system_] = 1.0 - xr * xr;
  }
  for (const WallId id : {WallId::bottom, WallId::top, WallId::left, WallId::right}) {
    WallState& ws = wall(id);
    ws.moving = id == WallId::bottom || id == WallId::top;
    ws.outward = id == WallId::top ? 1.0 : (id == WallId::bottom ? -1.0 : 0.0);
    ws.base = id == WallId::bottom ? geo.c_bottom0 : (id == WallId::top ? geo.c_top0 : 0.0);
    ws.mass = c.wall_mass > 0 ? c.wall_mass : static_cast<double>(ws.end - ws.begin);
  }
  history_.clear();
  start_phase(Phase::compress, 0, "");
}

void ShearProtocol::set_previous_positions(const Particles& p) {
  for (std::size_t k = p.n_system; k < p.size(); ++k) y_prev_[k - p.n_system] = p.y[k];
}

void ShearProtocol::start_phase(Phase ph, std::int64_t step, const std::string& reason_prev) {
  if (!history_.empty()) {
    history_.back().end_step = step;
    history_.back().reason = reason_prev;
  }
  phase_ = ph;
  cycles_in_phase_ = 0;
  have_last_ = false;
  hold_time_ = 0;
  PhaseRecord r;
  r.phase = ph;
  r.start_step = step;
  history_.push_back(r);
  WallState& bot = wall(WallId::bottom);
  WallState& top = wall(WallId::top);
  switch (ph) {
    case Phase::compress:
      bot.servo = top.servo = true;
      bot.sheared = top.sheared = false;
      break;
    case Phase::shear_servo:
      clock_.start(step);
      bot.servo = false;
      bot.vel = bot.acc = 0;
      top.servo = true;
      bot.sheared = top.sheared = true;
      break;
    case Phase::shear_fixed:
    case Phase::measure:
      if (!clock_.started()) clock_.start(step);
      bot.servo = top.servo = false;
      bot.vel = bot.acc = top.vel = top.acc = 0;
      bot.sheared = top.sheared = true;
      break;
    case Phase::done:
    case Phase::free:
    case Phase::settle:
      break;
  }
}

double ShearProtocol::h_at_phase(double phi) const {
  return 0.5 * lx_ * std::tan(clock_.alpha_m() * std::sin(phi));
}

double ShearProtocol::hdot_at_phase(double phi) const {
  const double am = clock_.alpha_m();
  const double a = am * std::sin(phi);
  const double c = std::cos(a);
  const double omega = 2.0 * std::numbers::pi / clock_.period_effective();
  return 0.5 * lx_ * am * std::cos(phi) * omega / (c * c);
}

void ShearProtocol::move_walls(Particles& p, std::int64_t step) {
  // phase of the shear at step+1 and at the half step
  double h1 = 0.0, hdot = 0.0;
  const std::int64_t ss = clock_.shear_start(), spc = clock_.steps_per_cycle();
  const bool shearing = ss >= 0 && step >= ss && phase_ != Phase::compress;
  if (shearing) {
    const double k1 = static_cast<double>((step + 1 - ss) % spc);
    const double kh = static_cast<double>((step - ss) % spc) + 0.5;
    const double w = 2.0 * std::numbers::pi / static_cast<double>(spc);
    h1 = h_at_phase(w * k1);
    hdot = hdot_at_phase(w * kh);
  }
  h_now_ = h1;
  for (const WallId id : {WallId::bottom, WallId::top}) {
    WallState& ws = wall(id);
    if (ws.servo) {
      ws.vel += 0.5 * dt_ * ws.acc;  // half kick
      ws.base += dt_ * ws.vel;       // drift
    }
    const bool sh = ws.sheared && shearing;
    for (std::int32_t k = ws.begin; k < ws.end; ++k) {
      const std::size_t q = static_cast<std::size_t>(k) - n_system_;
      y_prev_[q] = p.y[k];
      const double s = sh ? shape_[q] : 0.0;
      p.y[k] = ws.base + h1 * s;
      p.vx[k] = 0.0;
      p.vy[k] = (ws.servo ? ws.vel : 0.0) + hdot * s;
    }
  }
}

double ShearProtocol::after_force(Particles& p, bool initial) {
  double ew = 0.0;
  // slope of the shape for the outward normals: y' = −8 h x / Lx²
  for (WallState& ws : walls_) {
    double fxs = 0.0, fys = 0.0, pn = 0.0, wk = 0.0;
    for (std::int32_t k = ws.begin; k < ws.end; ++k) {
      const std::size_t q = static_cast<std::size_t>(k) - n_system_;
      fxs += p.fx[k];
      fys += p.fy[k];
      if (ws.moving) {
        // work done on the system: force of the wall on the system is −f
        wk -= 0.5 * (fy_prev_[q] + p.fy[k]) * (p.y[k] - y_prev_[q]);
        // outward unit normal of the current shape at x_k
        const double h = ws.sheared ? h_now_ : 0.0;
        const double slope = -8.0 * h * p.x[k] / (lx_ * lx_);
        const double inv = 1.0 / std::sqrt(1.0 + slope * slope);
        pn += ws.outward * (-slope * p.fx[k] + p.fy[k]) * inv;
      }
      fx_prev_[q] = p.fx[k];
      fy_prev_[q] = p.fy[k];
    }
    ws.force_x = fxs;
    ws.force_y = fys;
    ws.pressure = pn / lx_;
    ws.work += wk;
    ew += wk;
    if (ws.servo) {
      const double fext = -ws.outward * target_pressure(ws.outward < 0 ? WallId::bottom : WallId::top) * lx_;
      ws.acc = (fext + fys - damping_ * ws.mass * ws.vel) / ws.mass;
      if (!initial) ws.vel += 0.5 * dt_ * ws.acc;
    }
  }
  return ew;
}

double ShearProtocol::gap() const {
  return wall(WallId::top).base - wall(WallId::bottom).base - wall_d_;
}

bool ShearProtocol::compress_sample(std::int64_t step, double ke_per_particle, double dt_since_last) {
  if (phase_ != Phase::compress) return false;
  const double t = static_cast<double>(step) * dt_;
  const WallState& bot = wall(WallId::bottom);
  const WallState& top = wall(WallId::top);
  const bool rest = ke_per_particle < ke_tol_ && std::fabs(bot.vel) < v_tol_ && std::fabs(top.vel) < v_tol_ &&
                    std::fabs(bot.pressure - target_pressure(WallId::bottom)) < p_tol_ * p_init_ &&
                    std::fabs(top.pressure - p_init_) < p_tol_ * p_init_;
  hold_time_ = rest ? hold_time_ + dt_since_last : 0.0;
  std::string reason;
  if (hold_time_ >= hold_needed_)
    reason = "at rest";
  else if (t >= compress_max_time_)
    reason = fmt::format("compress_max_time = {} reached before rest", compress_max_time_);
  if (reason.empty()) return false;
  Phase next = servo_max_ > 0 ? Phase::shear_servo : (fixed_max_ > 0 ? Phase::shear_fixed : Phase::measure);
  start_phase(next, step, reason);
  clock_.start(step);
  return true;
}

bool ShearProtocol::cycle_end(std::int64_t step, double gap_mean, double p_stress_mean) {
  ++cycles_in_phase_;
  history_.back().cycles = cycles_in_phase_;
  std::string reason;
  if (phase_ == Phase::shear_servo) {
    if (have_last_ && cycles_in_phase_ >= servo_min_ &&
        std::fabs(gap_mean - last_gap_mean_) < servo_tol_ * std::fabs(gap_mean))
      reason = fmt::format("stationary: cycle-mean gap changed by {:.3g} (< servo_tol = {})",
                           std::fabs(gap_mean - last_gap_mean_) / std::fabs(gap_mean), servo_tol_);
    else if (cycles_in_phase_ >= servo_max_)
      reason = fmt::format("servo_max_cycles = {} reached", servo_max_);
    last_gap_mean_ = gap_mean;
    have_last_ = true;
    if (!reason.empty()) start_phase(fixed_max_ > 0 ? Phase::shear_fixed : Phase::measure, step, reason);
  } else if (phase_ == Phase::shear_fixed) {
    if (have_last_ && cycles_in_phase_ >= fixed_min_ &&
        std::fabs(p_stress_mean - last_p_mean_) < fixed_tol_ * std::fabs(p_stress_mean))
      reason = fmt::format("constant pressure: cycle-mean stress pressure changed by {:.3g} (< fixed_tol = {})",
                           std::fabs(p_stress_mean - last_p_mean_) / std::fabs(p_stress_mean), fixed_tol_);
    else if (cycles_in_phase_ >= fixed_max_)
      reason = fmt::format("fixed_max_cycles = {} reached", fixed_max_);
    last_p_mean_ = p_stress_mean;
    have_last_ = true;
    if (!reason.empty()) start_phase(Phase::measure, step, reason);
  } else if (phase_ == Phase::measure) {
    if (cycles_in_phase_ >= measure_) {
      start_phase(Phase::done, step, fmt::format("measure_cycles = {} done", measure_));
      return true;
    }
  }
  return false;
}

bool ShearProtocol::reopen() {
  if (phase_ != Phase::done || history_.size() < 2 || history_[history_.size() - 2].phase != Phase::measure)
    return false;
  history_.pop_back();  // the done record
  PhaseRecord& m = history_.back();
  m.end_step = -1;
  m.reason.clear();
  phase_ = Phase::measure;
  cycles_in_phase_ = m.cycles;
  // what start_phase(measure) set and the measure phase never changes (start_phase(done) reset them alike)
  have_last_ = false;
  hold_time_ = 0;
  return true;
}

std::int64_t measure_cycles_done(Phase phase, std::int64_t cycles, const std::vector<PhaseRecord>& h) {
  if (phase == Phase::measure) return cycles;
  if (phase == Phase::done && h.size() >= 2 && h[h.size() - 2].phase == Phase::measure) return h[h.size() - 2].cycles;
  return 0;
}

std::int64_t ShearProtocol::measure_cycles_done() const {
  return wetdem::measure_cycles_done(phase_, cycles_in_phase_, history_);
}

template <class A, class S>
void ShearProtocol::state_fields(A& a, S& s, const ShearProtocol& built) {
  constexpr bool reads = io::reads<A>;
  a.section("shear_protocol");
  for (const WallId id : {WallId::bottom, WallId::top, WallId::left, WallId::right}) {
    auto& ws = s.wall(id);
    a.section(wall_name(id));
    a.field("begin", ws.begin);
    a.field("end", ws.end);
    a.field("moving", ws.moving);
    a.field("outward", ws.outward);
    a.field("servo", ws.servo);
    a.field("sheared", ws.sheared);
    a.field("base", ws.base);
    a.field("vel", ws.vel);
    a.field("acc", ws.acc);
    a.field("mass", ws.mass);
    a.field("force_x", ws.force_x);
    a.field("force_y", ws.force_y);
    a.field("pressure", ws.pressure);
    a.field("work", ws.work);
    if constexpr (reads)
      if (ws.begin != built.wall(id).begin || ws.end != built.wall(id).end)
        a.bad("begin", "of the wall differs from the run's config: the checkpoint belongs to another run");
  }
  a.field("shape", s.shape_);
  a.field("y_prev", s.y_prev_);
  a.field("fx_prev", s.fx_prev_);
  a.field("fy_prev", s.fy_prev_);
  if constexpr (reads) {
    const std::size_t nw = built.shape_.size();
    if (s.shape_.size() != nw || s.y_prev_.size() != nw || s.fx_prev_.size() != nw || s.fy_prev_.size() != nw)
      a.bad("shape", "has another number of wall particles than the run's config");
  }
  phase_clock_fields(a, s.phase_, Phase::free, s.clock_, s.cycles_in_phase_, s.hold_time_);
  a.field("last_gap_mean", s.last_gap_mean_);
  a.field("last_p_mean", s.last_p_mean_);
  a.field("have_last", s.have_last_);
  a.field("h_now", s.h_now_);
  phase_history_fields(a, s.history_);
}

void ShearProtocol::save(io::FieldWriter& w) const {
  state_fields(w, *this, *this);
}

void ShearProtocol::load(io::FieldReader& r) {
  ShearProtocol s = *this;  // parse into a copy: *this changes only if all of it is good
  state_fields(r, s, *this);
  *this = std::move(s);
}

}  // namespace wetdem

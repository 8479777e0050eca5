// Where the untruncated shear cell's ledger residual comes from (issue 29, item 6;
// docs/model.md §5.2). The ledger's residual over an interval is
//
//   residual = E_w + E_bf − Δ(E_k + E_el + E_c + E_grav) − E_bb − (e_damp_n + e_damp_t + e_slip)
//
// (diag/cycle_stats.cpp). Velocity Verlet changes E_k by the trapezoid work of every force,
// Σ ½(F(t) + F(t+dt))·Δx, plus Δ(F² dt²/8m), which telescopes (integrate/velocity_verlet.hpp);
// the walls' share of that work on the system is E_w (scenario/shear_protocol.cpp,
// after_force). So the residual of a step is Σ over pairs of
//
//   r = −W − ΔU − (damp_n + damp_t + slip + e_bb − e_bf)
//
// less the step's Δ(F² dt²/8m), where, for one pair,
//   W   the trapezoid work of its force on its relative motion over the step,
//       ½(F(t) + F(t+dt))·(Δx_i − Δx_j) − ½(F_t(t) + F_t(t+dt))(R_i Δθ_i + R_j Δθ_j),
//       Δx the particles' displacements (a wall's is its prescribed motion), Δθ = ω(t+dt/2) dt,
//       F_t the tangential force (both torques are −R F_t);
//   U   its stored energy, kn x²/2 + kt ξ²/2 while touching plus its bridge's E_c
//       (diag/energy.cpp, the same functions);
//   and its own losses of the step, exactly the terms the pass sums into the ledger: what the
//       step added to the pair's own sums (PairList::own_*, ForceParams::record_losses), its
//       rupture's ec_smax and its e_bf (Simulation::last_pair_record).
// The pair's force is rebuilt from its state after the pass: (kn x + f_dn − F_c) n +
// (−kt ξ + f_dt) t (under every slip rule the tangential force is −kt ξ plus the
// non-spring part the history keeps, contact/laws/tangential.hpp). The test checks first
// that these per-pair terms add up to the ledger's residual (less the Verlet term).
//
// For a pair that touches before and after the step the ledger is exact to O(dt³) a step
// (the turn terms of docs/model.md §5.2). A contact that closes or opens inside the step is
// not: the trapezoid takes the spring force as linear over the whole step, though it is zero
// until (after) the disks touch. With x_c the overlap on the touching side of the step and
// x_g the gap on the other, the trapezoid's work exceeds the spring's stored energy by
// ½ kn x_c |x_g| on closing (a residual > 0) and falls short of it by as much on opening
// (< 0): ½ kn Δx² u(1 − u) per event, Δx = v_n dt, u where in the step the disks touch —
// second order in dt per event; closing is faster than opening (e = 0.5), so the sum is > 0.
// A bridge that forms (on contact) or ruptures makes a force jump inside the step: its error,
// ½ F_c(0)(x_g + x_c) at formation (x_g < 0) and ½ F_c(S)ΔS − ∫_S^{S_max} F_c at rupture, is
// first order per event but of either sign (zero mean over where in the step it happens).
//
// Measured: one window of one cycle from a common state (a settled pack, sheared one cycle,
// checkpointed; then a new run from it at dt, dt/2, dt/4, whose shear starts at the same
// time, t = 0.2), `untruncated`, dry at P_init = 0.4 and wet at 0.1. The thresholds below
// hold with margin for scenario.seed 1–5 (the trajectories are chaotic: another pair loop's
// rounding is another realisation); the numbers are in docs/model.md §5.2.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "contact/laws/capillary.hpp"
#include "contact/laws/normal.hpp"
#include "contact/laws/tangential.hpp"
#include "sim/checkpoint.hpp"
#include "sim/sim_config.hpp"
#include "sim/simulation.hpp"
#include "support/test_support.hpp"

using namespace wetdem;

namespace {

enum Kind { kStick, kSlide, kContactEvent, kBridgeEvent, kDropped, kKinds };
constexpr const char* kKindNames[kKinds] = {"stick", "slide", "contact_event", "bridge_event", "dropped"};

/// One interacting pair after a force pass: its force on the particle of the smaller id,
/// its tangential force, its stored energy.
struct PairNow {
  double fx = 0, fy = 0, ft = 0, u = 0;
  bool touch = false, bridge = false, slide = false;
};

PairNow pair_now(const Simulation& sim, std::size_t q) {
  const Particles& p = sim.particles();
  const PairList& pl = sim.pairs();
  const contact::PairLaws& law = sim.force_params().law;
  PairNow c;
  c.touch = (pl.flags[q] & pairflag::contact) != 0;
  c.bridge = (pl.flags[q] & pairflag::bridge) != 0;
  if (!c.touch && !c.bridge) return c;
  const auto i = static_cast<std::size_t>(pl.i[q]), j = static_cast<std::size_t>(pl.j[q]);
  double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j];
  sim.domain().min_image(dx, dy);
  const double r = std::sqrt(dx * dx + dy * dy), nx = dx / r, ny = dy / r;
  const double ov = pl.dsum_half[q] - r;
  double fn = 0.0;
  if (c.touch) {
    const double fnc = laws::normal_spring(ov, law.normal) + pl.fdn[q];
    c.ft = -law.tangential.kt * pl.xi[q] + pl.fdt[q];
    fn += fnc;
    c.u += laws::normal_energy(ov, law.normal) + laws::tangential_energy(pl.xi[q], law.tangential);
    c.slide = c.ft != 0.0 && std::fabs(c.ft) >= law.tangential.mu * std::fabs(fnc) * (1.0 - 1e-12);
  }
  if (c.bridge) {
    fn -= capillary::willett_force(pl.cap_f0[q], ov < 0.0 ? -ov * pl.cap_k[q] : 0.0);
    c.u +=
        ov > 0.0 ? capillary::energy_overlapping(-ov, pl.cap_f0[q]) : capillary::energy(-ov, pl.cap_d[q], law.bridge);
  }
  const double sgn = p.id[i] < p.id[j] ? 1.0 : -1.0;
  c.fx = sgn * (fn * nx - c.ft * ny);
  c.fy = sgn * (fn * ny + c.ft * nx);
  return c;
}

/// The per-pair residuals of a window, by wall/system pair and kind of step.
struct Split {
  double r[2][kKinds] = {};    ///< [wall pair][kind]: Σ r
  double abs[2][kKinds] = {};  ///< Σ |r|
  std::int64_t n[2][kKinds] = {};
  double kink[2] = {};         ///< contact events: Σ ±½ kn x_c |x_g| (header)
  double kink_bound[2] = {};   ///< contact events: Σ ⅛ kn Δx², the bound of each one's kink (Δx = v_n dt)
  double bridge_jump[2] = {};  ///< bridge events: Σ of the bridge force's jump error, with the kink (header)
  /// bridge events: Σ ½ F|Δx| (+ ⅛ kn Δx² when the contact changes too), the bound of each
  /// event's error: F the force that jumps (F_c(0) at formation, F_c(S) at rupture), Δx the
  /// overlap's change in the step, O(dt)
  double bridge_bound[2] = {};
  double closing[2] = {}, opening[2] = {};  ///< Σ r of the contact events that close, open
  double sum(Kind k) const { return r[0][k] + r[1][k]; }
  double total() const {
    double s = 0;
    for (const auto& w : r)
      for (double v : w) s += v;
    return s;
  }
};

/// The pair's overlap before and after the step, from the particles' positions.
struct Overlaps {
  double x0, x1;
};

/// The per-pair energy balance of every step (header).
class PairBalance {
 public:
  explicit PairBalance(const Simulation& sim) { snapshot(sim); }
  /// Book the step just taken (call after every Simulation::step).
  void book(const Simulation& sim);
  Split split;

 private:
  static std::uint64_t key(std::int32_t a, std::int32_t b) {
    if (a > b) std::swap(a, b);
    return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
  }
  void snapshot(const Simulation& sim);
  void positions(const Particles& p);
  void predict(const Simulation& sim, std::size_t q, Kind kind, bool wall, bool closes, const Overlaps& ov);
  std::unordered_map<std::uint64_t, PairNow> prev_;
  // each listed pair's own sums (damp_n + damp_t + slip) before the step, and the list's builds
  std::unordered_map<std::uint64_t, double> own_prev_;
  std::int64_t builds_ = 0;
  std::vector<double> x_, y_;             // by id, before the step
  std::vector<double> ddx_, ddy_, rdth_;  // by id: the step's displacement, R Δθ
};

void PairBalance::positions(const Particles& p) {
  x_.resize(p.size());
  y_.resize(p.size());
  for (std::size_t k = 0; k < p.size(); ++k) {
    const auto id = static_cast<std::size_t>(p.id[k]);
    x_[id] = p.x[k];
    y_[id] = p.y[k];
  }
}

void PairBalance::snapshot(const Simulation& sim) {
  const Particles& p = sim.particles();
  const PairList& pl = sim.pairs();
  for (std::size_t k = 0; k < p.size(); ++k) ASSERT_LT(static_cast<std::size_t>(p.id[k]), p.size());
  positions(p);
  prev_.clear();
  own_prev_.clear();
  ASSERT_EQ(pl.own_damp_n.size(), pl.size())
      << "the pairs' own sums are kept with output.profiles = true (ForceParams::record_losses)";
  for (std::size_t q = 0; q < pl.size(); ++q) {
    const PairNow c = pair_now(sim, q);
    const auto i = static_cast<std::size_t>(pl.i[q]), j = static_cast<std::size_t>(pl.j[q]);
    if (c.touch || c.bridge) prev_[key(p.id[i], p.id[j])] = c;
    own_prev_[key(p.id[i], p.id[j])] = pl.own_damp_n[q] + pl.own_damp_t[q] + pl.own_slip[q];
  }
  builds_ = sim.neighbor().stats().builds;
}

void PairBalance::predict(const Simulation& sim, std::size_t q, Kind kind, bool wall, bool closes, const Overlaps& ov) {
  const PairList& pl = sim.pairs();
  const contact::PairLaws& law = sim.force_params().law;
  const double kn = law.normal.kn;
  const bool contact_changed = (ov.x0 > 0.0) != (ov.x1 > 0.0);
  // the normal spring switched on (closes) or off inside the step
  const double kink = contact_changed ? (closes ? -0.5 : 0.5) * kn * ov.x0 * ov.x1 : 0.0;
  const double dx = std::fabs(ov.x1 - ov.x0);
  if (kind == kContactEvent) {
    split.kink[wall] += kink;
    split.kink_bound[wall] += 0.125 * kn * dx * dx;
  }
  if (kind != kBridgeEvent) return;
  const double ev = sim.last_pair_record().event[q];
  double jump = 0.0, force = 0.0;   // the force that jumps: F_c(0) at formation, F_c(S0) at rupture
  if (ev == PairRecord::kFormed) {  // on contact: F_c(0) appears with the stored F_c(0) S < 0
    force = pl.cap_f0[q];
    jump = 0.5 * force * (ov.x0 + ov.x1);
  } else if (ev == PairRecord::kRuptured) {  // at S_max: the force F_c(S0) vanishes, E_c(S_max) booked
    const double s0 = -ov.x0, s1 = -ov.x1;
    const double f0 = capillary::willett_force(pl.cap_f0[q], s0 > 0.0 ? s0 * pl.cap_k[q] : 0.0);
    const double e0 =
        s0 > 0.0 ? capillary::energy(s0, pl.cap_d[q], law.bridge) : capillary::energy_overlapping(s0, pl.cap_f0[q]);
    force = f0;
    jump = 0.5 * f0 * (s1 - s0) + e0 - pl.ec_smax[q];
  }
  split.bridge_jump[wall] += jump + kink;
  split.bridge_bound[wall] += 0.5 * force * dx + (contact_changed ? 0.125 * kn * dx * dx : 0.0);
}

void PairBalance::book(const Simulation& sim) {
  const Particles& p = sim.particles();
  const PairList& pl = sim.pairs();
  const PairRecord& rec = sim.last_pair_record();
  const double dt = sim.config().dt;
  ASSERT_EQ(pl.own_damp_n.size(), pl.size())
      << "the pairs' own sums are kept with output.profiles = true (ForceParams::record_losses)";
  ASSERT_EQ(rec.size(), pl.size());
  // a rebuild before the pass kept the own sums of the pairs that interacted (the others start at zero)
  const bool rebuilt = sim.neighbor().stats().builds != builds_;
  builds_ = sim.neighbor().stats().builds;
  std::unordered_map<std::uint64_t, double> own_now;
  const std::size_t n = p.size();
  ddx_.assign(n, 0.0);
  ddy_.assign(n, 0.0);
  rdth_.assign(n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    const auto id = static_cast<std::size_t>(p.id[k]);
    ddx_[id] = p.x[k] - x_[id];
    ddy_[id] = p.y[k] - y_[id];
    // the spin of the half step: ω(t+dt) less the second half kick
    const double w = k < p.n_system ? p.omega[k] - 0.5 * dt * p.tq[k] * p.inv_I[k] : p.omega[k];
    rdth_[id] = 0.5 * p.d[k] * w * dt;
  }
  auto add = [&](bool wall, Kind kind, const PairNow& o, const PairNow& c, std::size_t a, std::size_t b, double loss) {
    const double w = 0.5 * (o.fx + c.fx) * (ddx_[a] - ddx_[b]) + 0.5 * (o.fy + c.fy) * (ddy_[a] - ddy_[b]) -
                     0.5 * (o.ft + c.ft) * (rdth_[a] + rdth_[b]);
    const double r = -w - (c.u - o.u) - loss;
    split.r[wall][kind] += r;
    split.abs[wall][kind] += std::fabs(r);
    ++split.n[wall][kind];
    return r;
  };
  std::unordered_map<std::uint64_t, PairNow> now;
  for (std::size_t q = 0; q < pl.size(); ++q) {
    const auto i = static_cast<std::size_t>(pl.i[q]), j = static_cast<std::size_t>(pl.j[q]);
    const auto a = static_cast<std::size_t>(std::min(p.id[i], p.id[j]));
    const auto b = static_cast<std::size_t>(std::max(p.id[i], p.id[j]));
    const std::uint64_t kq = key(p.id[i], p.id[j]);
    const PairNow c = pair_now(sim, q);
    PairNow o;
    const auto it = prev_.find(kq);
    const bool was = it != prev_.end();
    if (was) {
      o = it->second;
      prev_.erase(it);
    }
    const double own = pl.own_damp_n[q] + pl.own_damp_t[q] + pl.own_slip[q];
    own_now[kq] = own;
    const auto ot = own_prev_.find(kq);
    const double own0 = (rebuilt && !was) || ot == own_prev_.end() ? 0.0 : ot->second;
    const double loss = own - own0 + rec.e_bb(q, pl) - (rec.e_bf.empty() ? 0.0 : rec.e_bf[q]);
    if (!was && !c.touch && !c.bridge && loss == 0.0) continue;
    const bool wall = (pl.flags[q] & pairflag::wall) != 0;
    Kind kind = kStick;
    if (c.bridge != o.bridge || rec.event[q] != 0.0)
      kind = kBridgeEvent;
    else if (c.touch != o.touch)
      kind = kContactEvent;
    else if (c.slide || o.slide)
      kind = kSlide;
    const double r = add(wall, kind, o, c, a, b, loss);
    if (kind == kContactEvent || kind == kBridgeEvent) {
      double dx0 = x_[a] - x_[b], dy0 = y_[a] - y_[b];
      sim.domain().min_image(dx0, dy0);
      const double dx1 = dx0 + ddx_[a] - ddx_[b], dy1 = dy0 + ddy_[a] - ddy_[b];
      const Overlaps ov{pl.dsum_half[q] - std::sqrt(dx0 * dx0 + dy0 * dy0),
                        pl.dsum_half[q] - std::sqrt(dx1 * dx1 + dy1 * dy1)};
      predict(sim, q, kind, wall, c.touch, ov);
      if (kind == kContactEvent) (c.touch ? split.closing : split.opening)[wall] += r;
    }
    if (c.touch || c.bridge) now[kq] = c;
  }
  for (const auto& [kq, o] : prev_) {  // left the list while interacting (none should)
    add(false, kDropped, o, PairNow{}, static_cast<std::size_t>(kq >> 32), static_cast<std::size_t>(kq & 0xffffffffu),
        0.0);
  }
  prev_ = std::move(now);
  own_prev_ = std::move(own_now);
  positions(p);
}

/// Σ F² dt²/8m + τ² dt²/8I over the system particles: velocity Verlet's E_k is the trapezoid
/// work plus the change of this.
double verlet_term(const Simulation& sim) {
  const Particles& p = sim.particles();
  const double dt = sim.config().dt;
  double s = 0;
  for (std::size_t k = 0; k < p.n_system; ++k)
    s += dt * dt / 8.0 * ((p.fx[k] * p.fx[k] + p.fy[k] * p.fy[k]) * p.inv_m[k] + p.tq[k] * p.tq[k] * p.inv_I[k]);
  return s;
}

struct Window {
  double dt = 0, e_w = 0, residual = 0, verlet = 0;
  Split split;
};

constexpr double kPeriod = 200.0;

/// A small cell (≈ 130 disks), the `untruncated` rule, P_init = 0.4 (wet 0.1), T = 200, the top wall
/// under the servo until the window (then both baselines fixed); the per-pair losses kept.
std::vector<std::string> cell_sets(bool wet) {
  return {"scenario.type=shear_cell",
          "shear_cell.lx=16",
          "shear_cell.ly=10",
          "material.slip_rule=untruncated",
          fmt::format("capillary.enabled={}", wet),
          fmt::format("protocol.p_init={}", wet ? 0.1 : 0.4),  // wet: more bridges rupture
          fmt::format("protocol.period={}", kPeriod),
          "protocol.servo_min_cycles=1000",
          "protocol.servo_max_cycles=1000",
          "output.profiles=true"};
}

/// The common state: the pack compressed to rest at dt = 0.02 and sheared for one cycle
/// (the untruncated springs have grown: e_slip < 0), checkpointed at the cycle's end (flat
/// walls). Returns the checkpoint's path.
std::string common_state(bool wet) {
  std::vector<std::string> sets = cell_sets(wet);
  sets.push_back("protocol.compress_max_time=300");
  Simulation sim(resolve(test::tree(sets)));
  while (sim.phase() == Phase::compress && sim.step_count() < 100000) sim.step();
  EXPECT_NE(sim.phase(), Phase::compress);
  bool cycle_done = false;
  while (!cycle_done && sim.step_count() < 100000) cycle_done = sim.step().cycle_ended;
  EXPECT_TRUE(cycle_done);
  const Ledger& L = sim.ledger();
  std::printf("%s common state: t = %g, sheared one cycle: E_w %.4g, e_slip %.4g, e_damp_t %.4g\n", wet ? "wet" : "dry",
              sim.time(), L.e_w, L.slip, L.damp_t);
  EXPECT_LT(L.slip, 0.0) << "the untruncated springs must have grown";
  const std::string ck = test::temp_dir(wet ? "residual_wet" : "residual_dry") + "/common.ck";
  write_checkpoint(ck, sim, RunnerState{});
  return ck;
}

/// A new run from the common state at `dt` (samples every 0.2 τc, so that the compression,
/// at rest already, ends at t = 0.2 at every dt), then one cycle with both baselines fixed,
/// booked pair by pair.
Window run_window(const std::string& ck, bool wet, double dt) {
  std::vector<std::string> sets = cell_sets(wet);
  sets.insert(sets.end(),
              {fmt::format("time.dt={}", dt), fmt::format("analysis.sample_every={}", std::llround(0.2 / dt)),
               "protocol.compress_max_time=0.01", "protocol.compress_hold_time=0", "protocol.servo_min_cycles=0",
               "protocol.servo_max_cycles=0"});
  Simulation sim(resolve(test::tree(sets)));
  load_checkpoint_as_new_run(ck, sim);
  EXPECT_EQ(sim.start_as_new_run(), "");
  while (sim.phase() == Phase::compress && sim.step_count() < 1000) sim.step();
  EXPECT_NEAR(sim.time(), 0.2, 1e-9);
  EXPECT_EQ(sim.phase(), Phase::shear_fixed);
  const Ledger L0 = sim.ledger();
  const Stored s0 = sim.stored();
  const double v0 = verlet_term(sim);
  PairBalance pb(sim);
  const auto n = std::llround(kPeriod / dt);
  for (std::int64_t k = 0; k < n; ++k) {
    sim.step();
    pb.book(sim);
  }
  const Ledger& L = sim.ledger();
  Window w;
  w.dt = dt;
  w.e_w = L.e_w - L0.e_w;
  const double balance = w.e_w + (L.e_bf - L0.e_bf) - (sim.stored().total() - s0.total()) - (L.e_bb - L0.e_bb);
  w.residual = balance - (L.e_l_direct() - L0.e_l_direct());
  w.verlet = verlet_term(sim) - v0;
  w.split = pb.split;
  return w;
}

void print(const Window& w) {
  const Split& s = w.split;
  std::printf("dt %.4g: E_w %.5e, residual %+.5e (%.3e E_w); Σ r − Δverlet %+.5e\n", w.dt, w.e_w, w.residual,
              w.residual / w.e_w, s.total() - w.verlet);
  for (int wall = 0; wall < 2; ++wall) {
    for (int k = 0; k < kKinds; ++k)
      std::printf("   %s %-13s n %9lld  Σr %+.4e (%5.1f %%)  Σ|r| %.4e\n", wall ? "wall  " : "system", kKindNames[k],
                  static_cast<long long>(s.n[wall][k]), s.r[wall][k], 100.0 * s.r[wall][k] / w.residual,
                  s.abs[wall][k]);
    std::printf("   %s contact events: closing %+.4e, opening %+.4e; spring kink %+.4e; bridge jumps %+.4e\n",
                wall ? "wall  " : "system", s.closing[wall], s.opening[wall], s.kink[wall], s.bridge_jump[wall]);
  }
}

std::vector<Window> windows(bool wet) {
  const std::string ck = common_state(wet);
  std::vector<Window> out;
  for (double dt : {0.02, 0.01, 0.005}) {
    out.push_back(run_window(ck, wet, dt));
    print(out.back());
    const Window& w = out.back();
    // the pairs' terms are the ledger's residual (rounding: the channels turn over ~10 E_w)
    EXPECT_NEAR(w.split.total() - w.verlet, w.residual, 1e-3 * std::fabs(w.residual) + 1e-12 * w.e_w) << dt;
    EXPECT_EQ(w.split.n[0][kDropped] + w.split.n[1][kDropped], 0) << "a pair left the list while interacting";
    EXPECT_GT(w.split.n[0][kSlide], w.split.n[0][kStick] / 4) << "the contacts slide";
  }
  return out;
}

}  // namespace

// Dry: the residual is carried by contacts that close or open inside a step (the spring's
// kink, header, to 1 %), and it falls faster than first order.
TEST(LedgerResidual, UntruncatedDryResidualIsTheSpringKinkOfContactsThatOpenOrCloseInAStep) {
  const std::vector<Window> w = windows(false);
  std::vector<double> bounds;
  for (const Window& x : w) {
    const Split& s = x.split;
    // residual = Σ r over the pairs − Δ(F² dt²/8m), the latter O(dt²) by its form
    const double events = s.sum(kContactEvent), continuous = s.sum(kStick) + s.sum(kSlide), pairs = s.total();
    EXPECT_GT(x.residual, 0.0) << x.dt;
    EXPECT_GT(events, 0.85 * pairs) << x.dt << ": the contact events carry the pairs' residual";
    EXPECT_LT(std::fabs(continuous), 0.1 * pairs) << x.dt << ": the continuous contacts close";
    EXPECT_LT(std::fabs(x.verlet), 0.5 * x.residual) << x.dt;
    for (int wall = 0; wall < 2; ++wall)
      EXPECT_NEAR(s.r[wall][kContactEvent], s.kink[wall], 1e-2 * s.abs[wall][kContactEvent])
          << x.dt << ": each contact event's residual is the trapezoid's error at the spring's kink";
    EXPECT_GT(s.closing[0] + s.closing[1], 0.0);
    EXPECT_LT(s.opening[0] + s.opening[1], 0.0);
    const double abs = s.abs[0][kContactEvent] + s.abs[1][kContactEvent];
    const double bound = s.kink_bound[0] + s.kink_bound[1];
    EXPECT_LE(abs, bound * (1.0 + 1e-6)) << x.dt;
    std::printf("dt %.4g: contact events Σ|r| %.4e, Σ ⅛ kn Δx² %.4e (ratio %.3f)\n", x.dt, abs, bound, abs / bound);
    bounds.push_back(bound);
  }
  // each event's kink is O(dt²): their bound falls 4× per halving, 16× over two (9–20× over
  // seeds 1–5: a few fast events weigh much), a first-order term 4×
  EXPECT_GT(bounds[0] / bounds[2], 7.0);
  // the residual likewise (2.8–5.0 per halving, 8–23 over two over seeds 1–5); first order
  // would halve it at each halving
  EXPECT_GT(w[0].residual / w[1].residual, 2.4);
  EXPECT_GT(w[1].residual / w[2].residual, 2.4);
  EXPECT_GT(w[0].residual / w[2].residual, 6.0);
}

// Wet: the bridges that form or rupture add a term of first order per event and of either
// sign (the bridge force's jump inside the step, header), which carries the residual.
TEST(LedgerResidual, UntruncatedWetResidualIsCarriedByBridgeEventsFirstOrderAndOfEitherSign) {
  const std::vector<Window> w = windows(true);
  std::vector<double> bounds;
  for (const Window& x : w) {
    const Split& s = x.split;
    double abs = 0, bound = 0;
    for (int wall = 0; wall < 2; ++wall) {
      EXPECT_NEAR(s.r[wall][kBridgeEvent], s.bridge_jump[wall], 1e-2 * s.abs[wall][kBridgeEvent])
          << x.dt << ": each bridge event's residual is the trapezoid's error at the force's jump";
      abs += s.abs[wall][kBridgeEvent];
      bound += s.bridge_bound[wall];
    }
    const double sum = s.sum(kBridgeEvent);
    ASSERT_GT(s.n[0][kBridgeEvent] + s.n[1][kBridgeEvent], 10) << x.dt;
    // first order an event: a fixed fraction of ½ F |Δx| (½ on average over where in the step)
    EXPECT_LE(abs, bound) << x.dt;
    EXPECT_GT(abs, 0.2 * bound) << x.dt;
    // of either sign within the window
    EXPECT_GT(0.5 * (abs + sum), 0.05 * abs) << x.dt;
    EXPECT_GT(0.5 * (abs - sum), 0.05 * abs) << x.dt;
    // and they carry the residual: the rest is a small part of their turnover
    EXPECT_LT(std::fabs(x.residual - sum), 0.2 * abs) << x.dt;
    std::printf("dt %.4g: bridge events Σ|r| %.4e, Σ ½F|Δx| %.4e (ratio %.3f), Σ r %+.4e\n", x.dt, abs, bound,
                abs / bound, sum);
    bounds.push_back(bound);
  }
  // ... and that bound halves with dt (Δx = v_n dt; about as many events at every dt): 4× over
  // two halvings (2.4–5.0 over seeds 1–5), where a second-order term would fall 16×
  EXPECT_GT(bounds[0] / bounds[2], 2.0);
  EXPECT_LT(bounds[0] / bounds[2], 8.0);
}

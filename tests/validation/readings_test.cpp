// The model switches (docs/model.md §2.3, §2.4, §3.3): two-body results that each reading
// must give, and the ledger channel e_bf that keeps the direct budget closed when bridges
// form at a distance.
//  - capillary.formation = "distance": a bridge exists exactly while S ≤ S_max, so its force
//    is conservative: a pair that approaches from beyond S_max, bounces elastically and
//    leaves has its kinetic energy back, e_bf = e_bb to the accuracy of one step's travel,
//    and the paper's balance (no e_bf) books a rupture loss that nothing dissipated;
//  - material.friction_normal = "net": the Coulomb cap is μ|F_n − F_c|;
//  - material.slip_rule = "untruncated": the spring grows by v_t dt every step while the
//    force stays at the cap, and the losses of each step still close the work of the force.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "contact/pair_eval.hpp"
#include "support/test_support.hpp"

using namespace wetdem;

namespace {

struct Flyby {
  double ke0 = 0, ke1 = 0, e_bb = 0, e_bf = 0, ec_smax = 0, f_smax = 0, v = 0;
  double e_l_balance = 0, e_l_paper = 0, e_l_direct = 0;
  std::int64_t formed = 0, ruptured = 0, bridges_while_apart = 0;
};

// Two free unit disks, elastic (e = 1) and frictionless, start at S = 0.5 > S_max and
// approach head on at relative speed 2 v0; they bounce and separate past S_max.
Flyby flyby(const char* formation, double v0, double dt) {
  SimConfig c = test::particles_config({"capillary.enabled=true", fmt::format("time.dt={}", dt), "time.t_end=60",
                                        "material.restitution=1", "material.mu=0",
                                        fmt::format("capillary.formation={}", formation)});
  std::vector<ParticleSpec> s(2);
  s[0].x = -0.75;
  s[0].vx = v0;
  s[1].x = 0.75;
  s[1].vx = -v0;
  Simulation sim(c, s);
  Flyby r;
  r.ec_smax = capillary::energy(capillary::s_max(1.0, c.law.bridge), 1.0, c.law.bridge);
  r.f_smax = capillary::force(capillary::s_max(1.0, c.law.bridge), 1.0, c.law.bridge);
  r.v = 2 * v0;
  auto& p = sim.particles();
  r.ke0 = 0.5 * (p.vx[0] * p.vx[0] + p.vx[1] * p.vx[1]);
  const Stored s0 = sim.stored();
  bool touched = false;
  while (!sim.finished()) {
    sim.step();
    const double S = std::fabs(p.x[1] - p.x[0]) - 1.0;
    if (S <= 0) touched = true;
    if (!touched && sim.stored().n_bridges > 0) ++r.bridges_while_apart;
  }
  const Stored s1 = sim.stored();
  r.ke1 = s1.e_kin();
  const Ledger& L = sim.ledger();
  r.e_bb = L.e_bb;
  r.e_bf = L.e_bf;
  r.formed = L.formed;
  r.ruptured = L.ruptured;
  r.e_l_direct = L.e_l_direct();
  r.e_l_balance = L.e_w + L.e_bf - (s1.total() - s0.total()) - L.e_bb;
  r.e_l_paper = r.e_l_balance - L.e_bf;
  EXPECT_EQ(s1.n_bridges, 0);
  return r;
}

}  // namespace

TEST(Formation, ByDistanceTheBridgeIsConservativeAndEbfBalancesEbb) {
  for (double dt : {0.02, 0.005}) {
    // fast enough to escape: 2 v0 well above the escape speed of the reduced mass
    const Flyby r = flyby("distance", 0.15, dt);
    std::printf("distance, dt = %g: e_bf = %.7e, e_bb = %.7e, dKE = %.3e, e_l_paper = %.3e\n", dt, r.e_bf, r.e_bb,
                r.ke1 - r.ke0, r.e_l_paper);
    EXPECT_EQ(r.formed, 1);
    EXPECT_EQ(r.ruptured, 1);
    EXPECT_GT(r.bridges_while_apart, 0);  // it formed before the disks touched
    EXPECT_DOUBLE_EQ(r.e_bb, r.ec_smax);
    // e_bf is the stored energy it brought, E_c(S) at the first step inside S_max plus the
    // half step of work: E_c(S_max) to within one step of travel at the force F_c(S_max)
    EXPECT_NEAR(r.e_bf, r.ec_smax, 1.01 * r.f_smax * r.v * dt);
    // elastic, frictionless: the kinetic energy comes back to within the same error
    EXPECT_NEAR(r.ke1, r.ke0, 2.02 * r.f_smax * r.v * dt);
    // no loss channel acts, and the balance with e_bf finds none either: its residual is the
    // booking of the rupture at E_c(S_max) (the paper's eq. 12), exact to one step's travel
    EXPECT_NEAR(r.e_l_direct, 0.0, 1e-12);
    EXPECT_NEAR(r.e_l_balance, r.e_l_direct, 1.01 * r.f_smax * r.v * dt);
    // while the paper's balance, which has no e_bf, finds a loss of ≈ E_c(S_max) where
    // nothing dissipated
    EXPECT_NEAR(r.e_l_paper, -r.e_bf, 1.01 * r.f_smax * r.v * dt);
    EXPECT_LT(r.e_l_paper, -0.9 * r.ec_smax);
  }
}

TEST(Formation, OnContactTheRuptureDissipatesEcSmax) {
  const Flyby r = flyby("contact", 0.15, 0.005);
  EXPECT_EQ(r.formed, 1);
  EXPECT_EQ(r.ruptured, 1);
  EXPECT_EQ(r.bridges_while_apart, 0);
  EXPECT_EQ(r.e_bf, 0.0);
  EXPECT_DOUBLE_EQ(r.e_bb, r.ec_smax);
  // the hysteresis takes E_c(S_max) out of the kinetic energy, to one step's travel at the
  // force where the bridge forms (F_c(0), on contact) and where it ruptures (F_c(S_max))
  const SimConfig c = test::particles_config({"capillary.enabled=true"});
  const double f0 = capillary::force_at_contact(1.0, c.law.bridge);
  EXPECT_NEAR(r.ke0 - r.ke1, r.ec_smax, 1.01 * (f0 + r.f_smax) * r.v * 0.005);
  EXPECT_EQ(r.e_l_balance, r.e_l_paper);
}

TEST(Formation, PairsWithinSmaxThatNeverTouchedFeelTheBridgeByDistance) {
  // the pair of Hysteresis.SeparatedPairBeyondSmaxDoesNotReattach, S = 0.1 < S_max at rest
  SimConfig c = test::particles_config(
      {"capillary.enabled=true", "time.dt=0.02", "time.t_end=2", "capillary.formation=distance"});
  std::vector<ParticleSpec> s(2);
  s[1].x = 1.1;
  Simulation sim(c, s);
  // the bridge is part of the initial state (its energy is stored at t = 0, not brought in)
  EXPECT_EQ(sim.ledger().formed, 1);
  EXPECT_EQ(sim.ledger().e_bf, 0.0);
  EXPECT_NEAR(sim.stored().e_cap, capillary::energy(0.1, 1.0, c.law.bridge), 1e-15);
  while (!sim.finished()) sim.step();
  EXPECT_GT(sim.particles().vx[0], 0.0);  // pulled towards the other disk
  EXPECT_LT(sim.particles().vx[1], 0.0);
}

namespace {

// One pair, evaluated directly: unit disks (reduced mass 1/2) at overlap x sliding at v_t.
contact::PairOut<double> one_pair(double x, double vt, double xi, bool net, laws::SlipRule rule, double fdt = 0.0) {
  const SimConfig c = test::particles_config({"capillary.enabled=true", "material.mu=0.25"});
  contact::PairLaws law = c.law;
  law.tangential.rule = rule;
  law.friction_net = net;
  law.bridge.formation = capillary::Formation::contact;
  contact::PairIn<double> in{};
  in.dx = 1.0 - x;
  in.dy = 0.0;
  in.dvx = 0.0;
  in.dvy = vt;  // t = (−n_y, n_x) = (0, 1)
  in.wi = in.wj = 0.0;
  in.ri = in.rj = 0.5;
  in.dsum_half = 1.0;
  in.m_red = 0.5;
  in.xi = xi;
  in.fdn = 0.0;
  in.fdt = fdt;
  in.cap_f0 = capillary::force_at_contact(1.0, c.law.bridge);
  in.cap_k = capillary::separation_scale(1.0, c.law.bridge);
  in.s_max = capillary::s_max(1.0, c.law.bridge);
  in.ec_smax = capillary::energy(in.s_max, 1.0, c.law.bridge);
  in.bridged = true;
  in.allowed = true;
  in.wall = false;
  constexpr laws::Choice untruncated{laws::SlipRule::untruncated}, scaled{laws::SlipRule::scaled};
  const auto o = rule == laws::SlipRule::untruncated ? contact::evaluate_pair<true, false, untruncated>(in, law)
                                                     : contact::evaluate_pair<true, false, scaled>(in, law);
  return o;
}

}  // namespace

TEST(FrictionNormal, NetCapsOnContactMinusCapillaryForce) {
  const SimConfig c = test::particles_config({"capillary.enabled=true"});
  const double f0 = capillary::force_at_contact(1.0, c.law.bridge);
  for (double x : {0.005, 0.01, 0.05}) {    // contact force below, near and above F_c(0)
    const double fn = c.law.normal.kn * x;  // no normal motion: no dashpot
    const auto a = one_pair(x, 0.5, 0.0, false, laws::SlipRule::scaled);
    const auto b = one_pair(x, 0.5, 0.0, true, laws::SlipRule::scaled);
    // sliding fast: the tangential force is the cap; fy is −F_t·n_x... here the force on i
    // along t = (0, 1) is fy
    EXPECT_NEAR(std::fabs(a.fy), 0.25 * fn, 1e-14) << x;
    EXPECT_NEAR(std::fabs(b.fy), 0.25 * std::fabs(fn - f0), 1e-14) << x;
    // the normal force is the same in both: contact minus capillary
    EXPECT_NEAR(a.fx, fn - f0, 1e-15);
    EXPECT_NEAR(b.fx, fn - f0, 1e-15);
  }
}

TEST(SlipRule, UntruncatedSpringGrowsWhileTheForceStaysAtTheCap) {
  // a contact held at overlap 0.02 sliding at constant v_t: each step ξ grows by v_t dt,
  // |F_t| = μ kn x, and slip + dashpot losses + Δ(kt ξ²/2) equal the trapezoid work of F_t
  const SimConfig c = test::particles_config({"capillary.enabled=true", "material.mu=0.25"});
  const double x = 0.02, vt = 0.1, dt = c.dt;
  double xi = 0.0, fdt = 0.0, f_old = 0.0, worst = 0.0, slip_sum = 0.0;
  for (int k = 0; k < 200; ++k) {
    const auto o = one_pair(x, vt, xi, false, laws::SlipRule::untruncated, fdt);
    const double f_new = o.fy;
    if (k > 0) {
      EXPECT_NEAR(o.xi, xi + vt * dt, 1e-15);
    }
    if (k > 5) {
      EXPECT_NEAR(std::fabs(f_new), 0.25 * (c.law.normal.kn * x), 1e-14);
    }
    const double work_lost = -0.5 * (f_old + f_new) * vt * dt;  // by the pair, trapezoid
    const double dstore = 0.5 * c.law.tangential.kt * (o.xi * o.xi - xi * xi);
    worst = std::max(worst, std::fabs(o.damp_t + o.slip + dstore - work_lost));
    EXPECT_GE(o.damp_t, 0.0);
    slip_sum += o.slip;
    xi = o.xi;
    fdt = o.fdt;
    f_old = f_new;
  }
  EXPECT_LT(worst, 1e-15);
  EXPECT_GT(xi, 190 * vt * dt);  // never truncated
  // the spring stores more than the capped force does work: the slip channel is negative
  EXPECT_LT(slip_sum, 0.0);
}

namespace {

// Two unit disks held together by their bridge, touching, given a relative tangential
// velocity and opposite spins: the pair turns about its centre while its contact slides
// and sticks (the trajectory a sheared pack's contacts follow, one at a time). Returns the
// largest |e_l_balance − e_l_direct| over the run, relative to the energy the pair's
// contact turned over (the dashpot and slip losses, summed in absolute value over steps).
double turning_pair_residual(const char* rule, double dt) {
  SimConfig c = test::particles_config({"capillary.enabled=true", fmt::format("time.dt={}", dt), "time.t_end=40",
                                        "material.mu=0.3", fmt::format("material.slip_rule={}", rule)});
  std::vector<ParticleSpec> s(2);
  s[0].x = -0.495;
  s[1].x = 0.495;
  s[0].vy = 0.06;
  s[1].vy = -0.06;
  s[0].omega = 0.4;
  s[1].omega = 0.4;
  Simulation sim(c, s);
  const Stored s0 = sim.stored();
  double worst = 0.0, turnover = 0.0, last_direct = 0.0, turned = 0.0;
  const auto& p = sim.particles();
  const double a0 = std::atan2(p.y[1] - p.y[0], p.x[1] - p.x[0]);
  while (!sim.finished()) {
    sim.step();
    const Ledger& L = sim.ledger();
    const double direct = L.e_l_direct();
    turnover += std::fabs(direct - last_direct);
    last_direct = direct;
    const double balance = L.e_w + L.e_bf - (sim.stored().total() - s0.total()) - L.e_bb;
    worst = std::max(worst, std::fabs(balance - direct));
    turned = std::max(turned, std::fabs(std::remainder(std::atan2(p.y[1] - p.y[0], p.x[1] - p.x[0]) - a0, 2 * M_PI)));
  }
  EXPECT_EQ(sim.stored().n_bridges, 1) << "the pair must stay bridged";
  EXPECT_GT(turned, 1.0) << "the pair must turn";
  return worst / turnover;
}

}  // namespace

// The trapezoid work of the last step's forces is done along the last step's normal and
// tangent: a ledger that used the new ones for both halves missed ½ f_old·(dir_old − dir)·a
// every step, an O(dt) error that shows where contacts slide and turn (docs/model.md §5.2).
// With it booked the residual falls as dt², in every slip rule.
TEST(Ledger, TurningSlidingPairClosesToSecondOrderInDt) {
  for (const char* rule : {"scaled", "luding", "untruncated"}) {
    const double r1 = turning_pair_residual(rule, 0.02), r2 = turning_pair_residual(rule, 0.01);
    std::printf("%s: max |residual| / turnover: dt 0.02 -> %.3e, 0.01 -> %.3e (ratio %.2f)\n", rule, r1, r2, r1 / r2);
    EXPECT_LT(r1, 1e-3) << rule;
    EXPECT_GT(r1 / r2, 3.0) << rule << ": not second order";
  }
}

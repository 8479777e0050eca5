// Capillary bridge validation (docs/model.md §3.3, §10): a disk pulled off a fixed disk leaves
// with its kinetic energy reduced by E_c(S_max) and the rupture is counted once at
// S_max; below the escape speed the bridge holds; bridges form only on contact.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "contact/laws/capillary.hpp"
#include "support/test_support.hpp"

using namespace wetdem;

namespace {

struct PullOff {
  double ke0 = 0, ke1 = 0, e_bb = 0, ec_smax = 0, s_rupture = -1, s_max = 0, v_rupture = 0, f_smax = 0;
  std::int64_t ruptures = 0, formed = 0, contacts_after = 0;
  double s_max_reached = 0;
};

// A unit disk touching a fixed unit disk (S = 0, the bridge forms at t = 0) moves away
// along the line of centres at v0 (in units of the escape speed sqrt(2 E_c(S_max)/m)).
PullOff pull_off(double dt, double v_over_escape, double t_end, const char* rupture = "willett") {
  SimConfig c =
      test::particles_config({"capillary.enabled=true", fmt::format("time.dt={}", dt),
                              fmt::format("time.t_end={}", t_end), fmt::format("capillary.rupture={}", rupture)});
  const double ec = capillary::energy(capillary::s_max(1.0, c.law.bridge), 1.0, c.law.bridge);
  const double v_esc = std::sqrt(2.0 * ec / 1.0);
  std::vector<ParticleSpec> s(2);
  s[0].x = 1.0;  // r = (d_i + d_j)/2 exactly: touching, no spring force
  s[0].vx = v_over_escape * v_esc;
  s[1].group = Group::fixed;
  Simulation sim(c, s);
  PullOff r;
  r.ec_smax = ec;
  r.s_max = capillary::s_max(1.0, c.law.bridge);
  r.f_smax = capillary::force(r.s_max, 1.0, c.law.bridge);
  r.formed = sim.ledger().formed;
  auto& p = sim.particles();
  const std::size_t i = p.group[0] == Group::system ? 0 : 1, j = 1 - i;
  r.ke0 = 0.5 * p.vx[i] * p.vx[i];
  std::int64_t rup_prev = 0;
  while (!sim.finished()) {
    sim.step();
    const double S = std::fabs(p.x[i] - p.x[j]) - 1.0;
    r.s_max_reached = std::max(r.s_max_reached, S);
    if (sim.ledger().ruptured > rup_prev && r.s_rupture < 0) {
      r.s_rupture = S;
      r.v_rupture = std::fabs(p.vx[i]);
    }
    rup_prev = sim.ledger().ruptured;
    if (r.s_rupture >= 0 && sim.stored().n_contacts > 0) ++r.contacts_after;
  }
  r.ke1 = 0.5 * (p.vx[i] * p.vx[i] + p.vy[i] * p.vy[i]) + 0.5 * p.omega[i] * p.omega[i] / p.inv_I[i];
  r.e_bb = sim.ledger().e_bb;
  r.ruptures = sim.ledger().ruptured;
  r.formed = sim.ledger().formed;
  return r;
}

}  // namespace

TEST(PullOff, KineticEnergyDropsByTheRuptureEnergy) {
  const double dts[4] = {0.02, 0.01, 0.005, 0.002};
  double err[4];
  for (int k = 0; k < 4; ++k) {
    const PullOff r = pull_off(dts[k], 1.5, 20.0);
    ASSERT_EQ(r.formed, 1);
    ASSERT_EQ(r.ruptures, 1) << "dt " << dts[k];
    err[k] = std::fabs((r.ke0 - r.ke1) - r.ec_smax) / r.ec_smax;
    std::printf(
        "pull-off dt = %g: dKE = %.7e, E_c(S_max) = %.7e, rel. error %.3e; rupture at S = %.5f (S_max = %.5f)\n",
        dts[k], r.ke0 - r.ke1, r.ec_smax, err[k], r.s_rupture, r.s_max);
    // e_bb rises by E_c(S_max), once
    EXPECT_DOUBLE_EQ(r.e_bb, r.ec_smax);
    // the rupture happens at the first step past S_max
    EXPECT_GT(r.s_rupture, r.s_max);
    EXPECT_LE(r.s_rupture, r.s_max + r.v_rupture * dts[k] * 1.0001);
    EXPECT_EQ(r.contacts_after, 0);
    // the energy error of stepping past S_max is at most F_c(S_max) × one step of travel:
    // a linear envelope in dt
    EXPECT_LE(err[k] * r.ec_smax, r.f_smax * r.v_rupture * dts[k]);
  }
  EXPECT_LT(err[0], 0.01);  // dt = 0.02
  EXPECT_LT(err[3], 2e-3);  // dt = 0.002
  EXPECT_LT(err[3], err[0]);
}

TEST(PullOff, BelowTheEscapeSpeedTheBridgeHolds) {
  const PullOff r = pull_off(0.02, 0.9, 200.0);
  EXPECT_EQ(r.ruptures, 0);
  EXPECT_EQ(r.e_bb, 0.0);
  EXPECT_LT(r.s_max_reached, r.s_max);
  EXPECT_GT(r.s_max_reached, 0.3 * r.s_max);  // it did stretch the bridge before being pulled back
  EXPECT_LT(r.ke1, 0.5 * r.ke0);              // pulled back, colliding inelastically on the fixed disk
}

TEST(PullOff, EveryRuptureRuleRupturesAtItsSmax) {
  for (const char* rule : {"willett", "paper_printed", "paper_corrected", "lian"}) {
    const PullOff r = pull_off(0.005, 1.3, 40.0, rule);
    ASSERT_EQ(r.ruptures, 1) << rule;
    EXPECT_GT(r.s_rupture, r.s_max) << rule;
    EXPECT_LE(r.s_rupture, r.s_max + r.v_rupture * 0.005 * 1.0001) << rule;
    EXPECT_NEAR((r.ke0 - r.ke1) / r.ec_smax, 1.0, 3e-3) << rule;
  }
}

TEST(Hysteresis, NoCapillaryForceBeforeTouching) {
  // two free disks start at S = 0.5 > S_max and approach at relative speed 0.05: their
  // velocities stay exactly constant until the surfaces touch; then a bridge forms
  SimConfig c = test::particles_config({"capillary.enabled=true", "time.dt=0.02", "time.t_end=30"});
  std::vector<ParticleSpec> s(2);
  s[0].x = -0.75;
  s[0].vx = 0.025;
  s[1].x = 0.75;
  s[1].vx = -0.025;
  Simulation sim(c, s);
  auto& p = sim.particles();
  EXPECT_EQ(sim.ledger().formed, 0);
  bool touched = false;
  std::int64_t steps_free = 0;
  while (!sim.finished()) {
    sim.step();
    const double S = std::fabs(p.x[1] - p.x[0]) - 1.0;
    if (!touched && S > 0) {
      ++steps_free;
      EXPECT_EQ(std::fabs(p.vx[0]), 0.025) << "step " << sim.step_count() << ", S = " << S;
      EXPECT_EQ(std::fabs(p.vx[1]), 0.025);
      EXPECT_EQ(sim.stored().n_bridges, 0);
    }
    if (S <= 0) touched = true;
  }
  EXPECT_TRUE(touched);
  EXPECT_GE(steps_free, 499);  // S = 0.5 closed at 0.05 per τc: 10 τc = 500 steps
  EXPECT_EQ(sim.ledger().formed, 1);
  // the slow pair cannot escape its bridge after the inelastic bounce
  EXPECT_EQ(sim.ledger().ruptured, 0);
  EXPECT_EQ(sim.stored().n_bridges, 1);
}

TEST(Hysteresis, SeparatedPairBeyondSmaxDoesNotReattach) {
  // after a rupture the two disks fly apart: no force acts even while S < S_max... they
  // never come back; a pair placed at S_max/2 without a bridge feels nothing
  SimConfig c = test::particles_config({"capillary.enabled=true", "time.dt=0.02", "time.t_end=10"});
  std::vector<ParticleSpec> s(2);
  s[0].x = 0.0;
  s[1].x = 1.1;  // S = 0.1 < S_max, but they never touched
  Simulation sim(c, s);
  while (!sim.finished()) sim.step();
  EXPECT_EQ(sim.particles().vx[0], 0.0);
  EXPECT_EQ(sim.particles().vx[1], 0.0);
  EXPECT_EQ(sim.ledger().formed, 0);
}

// Contact kernels against hand-computed values (numbers computed independently from
// the formulas of docs/model.md §2 with e = 0.5, kt/kn = 6/7, μ = 0.25), and the rotation
// term of the tangential relative velocity through a real force pass.
#include <gtest/gtest.h>

#include <cmath>

#include "contact/force_pass.hpp"
#include "contact/laws/normal.hpp"
#include "contact/laws/tangential.hpp"
#include "core/units.hpp"
#include "support/test_support.hpp"

using namespace wetdem;

namespace {
constexpr double kKn = 4.934802200544679;
constexpr double kEta = 1.35373591156289;
constexpr double kKt = 4.229830457609725;
}  // namespace

TEST(Units, DerivedConstantsMatchSpec) {
  EXPECT_NEAR(units::kn_sim(), kKn, 1e-15);
  EXPECT_NEAR(units::eta_n_from_restitution(0.5), kEta, 1e-13);
  EXPECT_NEAR(units::eta_n_from_restitution(0.5), 1.3537, 1e-4);  // docs/model.md §2
  EXPECT_NEAR(units::collision_time(0.5), 1.0241, 1e-4);
  EXPECT_EQ(units::eta_n_from_restitution(1.0), 0.0);
  // σ_sim for d̄ = 0.5 mm and 1 mm (docs/model.md §1)
  EXPECT_NEAR(units::sigma_sim(0.072, 5e-4, 2500, 9.81, 4000), 2.767e-2, 1e-5);
  EXPECT_NEAR(units::sigma_sim(0.072, 1e-3, 2500, 9.81, 4000), 6.917e-3, 1e-6);
  EXPECT_NEAR(units::g_sim(4000), 1.2337e-3, 1e-7);
}

TEST(NormalKernel, HandValues) {
  const laws::NormalParams p{kKn, kEta};
  const auto f = laws::normal_force(0.01, -0.1, 0.5, p);
  EXPECT_NEAR(f.spring, 0.049348022005446794, 1e-16);
  EXPECT_NEAR(f.damp, 0.0676867955781445, 1e-16);
  EXPECT_NEAR(f.total(), 0.049348022005446794 + 0.0676867955781445, 1e-16);
  EXPECT_NEAR(laws::normal_energy(0.01, p), 0.5 * kKn * 1e-4, 1e-18);
}

TEST(TangentialKernel, SticksBelowTheCap) {
  const laws::TangentialParams p{kKt, kEta, 0.25};
  const auto r = laws::tangential_step(0.001, 0.005, 0.1, 0.5, 0.02, p);
  EXPECT_FALSE(r.sliding);
  EXPECT_NEAR(r.force, -0.008037153282277923, 1e-16);
  EXPECT_NEAR(r.xi, 0.0011, 1e-17);
  EXPECT_NEAR(r.damp, -0.003384339778907225, 1e-17);
  EXPECT_EQ(r.slip, 0.0);
}

TEST(TangentialKernel, SlidesAtTheCapAndShortensTheSpringLuding) {
  const laws::TangentialParams p{kKt, kEta, 0.25, laws::SlipRule::luding};
  const auto r = laws::tangential_step(0.01, 0.005, 0.1, 0.5, 0.02, p);
  EXPECT_TRUE(r.sliding);
  EXPECT_NEAR(r.force, -0.025, 1e-17);  // μ |F_n|
  EXPECT_NEAR(r.xi, 0.005110289983894006, 1e-16);
  // spring + dashpot equals the capped force
  EXPECT_NEAR(-kKt * r.xi + r.damp, r.force, 1e-16);
  EXPECT_NEAR(r.slip, 0.00015945607515879248, 1e-18);
  EXPECT_GT(r.slip, 0.0);
}

TEST(TangentialKernel, CapFollowsSignOfTrialForce) {
  const laws::TangentialParams p{kKt, kEta, 0.25, laws::SlipRule::luding};
  const auto r = laws::tangential_step(-0.01, -0.005, 0.1, 0.5, 0.02, p);
  EXPECT_TRUE(r.sliding);
  EXPECT_NEAR(r.force, 0.025, 1e-17);
  EXPECT_NEAR(r.xi, -0.005110289983894006, 1e-16);
}

TEST(TangentialKernel, ScaledRuleShortensSpringAndDashpotAlike) {
  // same step as above with the default rule: s = 0.025 / 0.046105... scales both parts
  const laws::TangentialParams p{kKt, kEta, 0.25, laws::SlipRule::scaled};
  const auto r = laws::tangential_step(0.01, 0.005, 0.1, 0.5, 0.02, p);
  const double xi_t = 0.0101, damp = -kEta * 0.5 * 0.005, f = -kKt * xi_t + damp, s = 0.025 / std::fabs(f);
  EXPECT_TRUE(r.sliding);
  EXPECT_NEAR(r.force, -0.025, 1e-17);
  EXPECT_NEAR(r.xi, s * xi_t, 1e-17);
  EXPECT_NEAR(r.damp, s * damp, 1e-17);
  EXPECT_NEAR(-kKt * r.xi + r.damp, r.force, 1e-16);
  EXPECT_NEAR(r.slip, 0.5 * kKt * (0.01 + s * xi_t) * (xi_t - s * xi_t), 1e-18);
  // fast sliding, where the dashpot alone exceeds the cap: the scaled rule keeps the
  // spring along its direction and the slip loss positive; Luding's rule does not
  const auto a = laws::tangential_step(0.001, 0.05, 0.1, 0.5, 0.02, p);
  EXPECT_GT(a.xi, 0.0);
  EXPECT_LE(a.xi, 0.002);
  EXPECT_GT(a.slip, 0.0);
  const auto b = laws::tangential_step(0.001, 0.05, 0.1, 0.5, 0.02, {kKt, kEta, 0.25, laws::SlipRule::luding});
  EXPECT_LT(b.xi, 0.0);
  EXPECT_LT(b.slip, 0.0);
  EXPECT_EQ(a.force, b.force);
}

// A force pass on two touching disks: i spins, j is at rest. The contact-point velocity
// is −R_i ω_i along t, so the tangential force must act on i along −(−R_i ω_i)·t and
// the torques on both disks must oppose i's spin (τ = −R F_t).
TEST(ForcePass, RotationEntersTangentialVelocity) {
  SimConfig c = test::particles_config({"capillary.enabled=false", "material.mu=10"});
  std::vector<ParticleSpec> s(2);
  s[0].x = 0.0;
  s[0].y = 0.0;
  s[0].omega = 0.3;  // ω_i
  s[1].x = 0.99;     // overlap 0.01
  s[1].y = 0.0;
  Simulation sim(c, s);
  Particles& p = sim.particles();
  // index 0/1 are the two system particles in input order (no sort for 2 particles in one cell)
  const std::size_t i = p.id[0] == 0 ? 0 : 1, j = 1 - i;
  // initial_forces() ran one pass with the initial velocities: ξ = v_t dt
  const double R = 0.5, w = 0.3, dt = c.dt;
  const double vt = -(R * w);  // (v_i − v_j)·t = 0
  const double m = 0.5;        // reduced mass of two unit disks
  const double ft = -c.law.tangential.kt * (vt * dt) -
                    c.law.tangential.eta_t * m * vt;  // along t = (−n_y, n_x), n = (−1, 0) -> t = (0, −1)
  const double fn = c.law.normal.kn * 0.01;
  EXPECT_NEAR(p.fx[i], -fn, 1e-15);  // repulsion pushes i towards −x
  EXPECT_NEAR(p.fy[i], -ft, 1e-15);  // F = ft t, t = (0, −1)
  EXPECT_NEAR(p.tq[i], -R * ft, 1e-15);
  EXPECT_NEAR(p.tq[j], -R * ft, 1e-15);
  EXPECT_NEAR(p.fx[j], fn, 1e-15);
  EXPECT_NEAR(p.fy[j], ft, 1e-15);
  EXPECT_LT(p.tq[i] * w, 0.0);  // friction opposes the spin
  EXPECT_NEAR(sim.pairs().xi[0], vt * dt, 1e-18);
}

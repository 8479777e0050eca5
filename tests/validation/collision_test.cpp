// Two-body validation against closed forms (docs/model.md §10): head-on restitution and
// contact duration, oblique impact in gross sliding (Coulomb limit), and a disk at rest
// on two fixed disks under gravity.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "core/units.hpp"
#include "support/test_support.hpp"

using namespace wetdem;

namespace {

struct Collision {
  double e = 0, duration = 0;
};

// Head-on collision of two d = 1 disks approaching at relative speed 1. The contact
// start/end are located by linear interpolation of the overlap between steps.
Collision head_on(double dt, double restitution) {
  SimConfig c = test::particles_config({"capillary.enabled=false", fmt::format("time.dt={}", dt),
                                        fmt::format("material.restitution={}", restitution), "time.t_end=3"});
  std::vector<ParticleSpec> s(2);
  s[0].x = -0.55;
  s[0].vx = 0.5;
  s[1].x = 0.55;
  s[1].vx = -0.5;
  Simulation sim(c, s);
  auto& p = sim.particles();
  auto overlap = [&] { return 1.0 - std::fabs(p.x[1] - p.x[0]); };
  double t_in = -1, t_out = -1, prev = overlap();
  while (!sim.finished()) {
    sim.step();
    const double ov = overlap();
    const double t = sim.time();
    if (prev <= 0 && ov > 0 && t_in < 0) t_in = t - dt * ov / (ov - prev);
    if (prev > 0 && ov <= 0 && t_out < 0) t_out = t - dt * ov / (ov - prev);
    prev = ov;
  }
  const double vrel =
      p.vx[0] < p.vx[1] ? (p.x[0] < p.x[1] ? p.vx[1] - p.vx[0] : p.vx[0] - p.vx[1]) : std::fabs(p.vx[0] - p.vx[1]);
  return {vrel / 1.0, t_out - t_in};
}

}  // namespace

TEST(HeadOnCollision, RestitutionAndDurationMatchTheory) {
  // docs/model.md §2: e = 0.5 for an average pair, duration π / sqrt(π² − (ηn/2)²) = 1.0241
  const Collision c = head_on(0.002, 0.5);
  EXPECT_NEAR(c.e / 0.5, 1.0, 0.005);
  EXPECT_NEAR(c.duration / 1.0241, 1.0, 0.01);
  EXPECT_NEAR(units::collision_time(0.5), 1.0241, 1e-4);
  // at the paper's dt = 0.02 the error is a few per cent (it depends on where in a step
  // the contact starts), and it falls with dt
  const Collision coarse = head_on(0.02, 0.5);
  std::printf("head-on, e = 0.5: dt 0.002 -> e %.5f, duration %.5f; dt 0.02 -> e %.5f, duration %.5f\n", c.e,
              c.duration, coarse.e, coarse.duration);
  EXPECT_NEAR(coarse.e / 0.5, 1.0, 0.03);
  EXPECT_NEAR(coarse.duration / 1.0241, 1.0, 0.01);
  EXPECT_LT(std::fabs(c.e - 0.5), std::fabs(coarse.e - 0.5));
  // e = 1: elastic, duration exactly 1 (docs/model.md §1: τc is the undamped collision time)
  const Collision el = head_on(0.002, 1.0);
  EXPECT_NEAR(el.e, 1.0, 1e-4);
  EXPECT_NEAR(el.duration, 1.0, 0.002);
}

namespace {

struct Oblique {
  double dvt = 0, dw = 0, e = 0, vn = 0;
};

// A unit disk hits a fixed disk from above with normal speed vn and tangential speed vt
// (gross sliding throughout: vt > 3 μ (1+e) vn). The fixed disk is large (d = 2000) so
// the contact normal stays vertical during the contact (a unit fixed disk would turn it
// by a few degrees and its normal force would then push along x). The reduced mass is
// the same as for a unit fixed disk: non-system particles count with m = 1.
Oblique oblique(double restitution, double mu) {
  const double vn = 0.01, vt = 0.04, D = 2000.0;
  SimConfig c = test::particles_config({"capillary.enabled=false", "time.dt=0.002",
                                        fmt::format("material.restitution={}", restitution),
                                        fmt::format("material.mu={}", mu), "time.t_end=4"});
  std::vector<ParticleSpec> s(2);
  s[0].x = 0.0;
  s[0].y = 0.5 * (1.0 + D) + 0.005;
  s[0].vx = vt;
  s[0].vy = -vn;
  s[1].group = Group::fixed;
  s[1].d = D;
  Simulation sim(c, s);
  while (!sim.finished()) sim.step();
  const auto& p = sim.particles();
  const std::size_t i = p.group[0] == Group::system ? 0 : 1;
  Oblique o;
  o.vn = vn;
  o.e = p.vy[i] / vn;
  o.dvt = vt - p.vx[i];
  o.dw = p.omega[i];
  return o;
}

// ∫|F_n| dt / ∫F_n dt of the damped linear collision (the cap μ|F_n| of the paper also
// acts during the short tensile dashpot lobe at the end of a contact)
double abs_impulse_ratio(double restitution) {
  const double kn = units::kn_sim(), eta = units::eta_n_from_restitution(restitution);
  const double m = 1.0, mred = 0.5, c = eta * mred, g = c / (2 * m);
  const double wd = std::sqrt(kn / m - g * g), T = std::numbers::pi / wd;
  double J = 0, Ja = 0;
  const int n = 200000;
  for (int k = 0; k < n; ++k) {
    const double t = (k + 0.5) * T / n;
    const double x = std::exp(-g * t) * std::sin(wd * t) / wd;
    const double xd = std::exp(-g * t) * (std::cos(wd * t) - g / wd * std::sin(wd * t));
    const double F = kn * x + c * xd;
    J += F;
    Ja += std::fabs(F);
  }
  return Ja / J;
}

}  // namespace

TEST(ObliqueImpact, GrossSlidingChangesVelocityByMuOnePlusE) {
  // e = 0.9 for the average pair: the tensile lobe is 0.1 % of the impulse, so the
  // classical rigid-body result Δv_t = μ (1 + e) v_n holds within 1 %
  const double mu = 0.25;
  const Oblique o = oblique(0.9, mu);
  ASSERT_GT(o.e, 0.85);
  const double expect = mu * (1.0 + o.e) * o.vn;
  EXPECT_NEAR(o.dvt / expect, 1.0, 0.01);
  // the spin changes by the matching torque impulse: I Δω = R J_t, I = m R²/2
  const double R = 0.5, m = 1.0, I = m * R * R / 2;
  EXPECT_NEAR(std::fabs(o.dw) / (R * m * o.dvt / I), 1.0, 0.01);
  // direction: the contact point is the bottom of the upper disk, v_c = v_x + R ω
  // (ω ẑ × (−R ŷ) = R ω x̂); friction lowers it, so the disk spins clockwise
  EXPECT_LT(o.dw, 0.0);
  // the contact-point velocity changes by 3 μ (1+e) v_n for a disk (1 + m R²/I = 3)
  EXPECT_NEAR((o.dvt - R * o.dw) / (3.0 * expect), 1.0, 0.01);
}

TEST(ObliqueImpact, PaperRestitutionIncludesTheTensileLobe) {
  // e = 0.5 (the paper): the cap μ|F_n| acts on |F_n|, whose impulse is larger than the
  // normal impulse (1+e) m v_n by the tensile dashpot lobe (3.7 % for this pair)
  const double mu = 0.25;
  const Oblique o = oblique(0.5, mu);
  const double ratio = abs_impulse_ratio(0.5);
  EXPECT_NEAR(ratio, 1.0368, 2e-4);
  EXPECT_NEAR(o.dvt / (mu * (1.0 + o.e) * o.vn * ratio), 1.0, 0.01);
}

TEST(RestingDisk, StaticOverlapFromWeight) {
  // a unit disk on two fixed unit disks at x = ±0.6 under gravity, frictionless:
  // 2 kn x cos φ = m g, cos φ = h / (1 − x) with h the height of the free disk
  SimConfig c = test::particles_config(
      {"capillary.enabled=false", "physics.gravity=true", "material.mu=0", "time.dt=0.02", "time.t_end=400"});
  const double a = 0.6;
  std::vector<ParticleSpec> s(3);
  s[0].x = 0.0;
  s[0].y = std::sqrt(1.0 - a * a) + 0.001;
  s[1].x = -a;
  s[1].group = Group::fixed;
  s[2].x = a;
  s[2].group = Group::fixed;
  Simulation sim(c, s);
  while (!sim.finished()) sim.step();
  const auto& p = sim.particles();
  const std::size_t i = p.group[0] == Group::system ? 0 : (p.group[1] == Group::system ? 1 : 2);
  const double r = std::hypot(p.x[i] - a, p.y[i]);
  const double x = 1.0 - r, cosphi = p.y[i] / r;
  const double g = units::g_sim(4000.0);
  const double expect = 1.0 * g / (2.0 * units::kn_sim() * cosphi);
  EXPECT_NEAR(x / expect, 1.0, 1e-6);
  EXPECT_NEAR(p.x[i], 0.0, 1e-12);
  EXPECT_LT(std::fabs(p.vy[i]), 1e-9);
}

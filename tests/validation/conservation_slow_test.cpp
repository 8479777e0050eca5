// Conservation: with e = 1 and μ = 0 a dense random gas conserves energy, with an error
// that falls as dt²; total linear momentum is conserved to round-off; a dense wet pack
// (e = 1, μ = 0) conserves E_kin + E_el + e_cap + e_cap_overlap + e_bb, with an error
// that falls at least linearly with dt (bridges form and rupture at steps).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "support/test_support.hpp"

using namespace wetdem;

namespace {

constexpr double kLx = 30.0, kLy = 30.0;

SimConfig gas_config(double dt, double t_end, bool wet) {
  return test::particles_config({wet ? "capillary.enabled=true" : "capillary.enabled=false", "material.restitution=1",
                                 "material.mu=0", fmt::format("time.dt={}", dt), fmt::format("time.t_end={}", t_end),
                                 "domain.periodic_x=true", "domain.periodic_y=true", "domain.xlo=0",
                                 fmt::format("domain.xhi={}", kLx), "domain.ylo=0", fmt::format("domain.yhi={}", kLy)});
}

struct Drift {
  double max_rel = 0, end_rel = 0;
  std::int64_t ruptures = 0, formed = 0;
};

// Run for t_end; return the largest and the final relative deviation of the energy
// (kinetic + elastic [+ capillary + rupture loss]) from its initial value.
Drift energy_drift(double dt, double t_end, bool wet, std::uint64_t seed, double speed = 0.2) {
  // φ ≈ 0.57: 640 polydisperse disks in a 30 x 30 box
  const auto specs = test::random_gas(seed, 640, kLx, kLy, 0.8, 1.2, speed);
  Simulation sim(gas_config(dt, t_end, wet), specs);
  auto energy = [&] {
    const Stored s = sim.stored();
    return s.e_kin() + s.e_el() + s.e_capillary() + sim.ledger().e_bb;
  };
  const double e0 = energy();
  Drift d;
  const std::int64_t every = std::max<std::int64_t>(1, std::llround(1.0 / dt));
  while (!sim.finished()) {
    sim.step();
    if (sim.step_count() % every == 0) d.max_rel = std::max(d.max_rel, std::fabs(energy() - e0) / e0);
  }
  d.end_rel = std::fabs(energy() - e0) / e0;
  d.ruptures = sim.ledger().ruptured;
  d.formed = sim.ledger().formed;
  return d;
}

}  // namespace

TEST(DryGas, EnergyDriftOver1e5StepsIsBelow1e3) {
  // 1e5 steps at the paper's dt = 0.02 of a dense elastic frictionless gas, three seeds
  for (std::uint64_t seed : {42u, 43u, 44u}) {
    const Drift d = energy_drift(0.02, 2000.0, false, seed, 0.1);
    std::printf("dry gas seed %llu, 1e5 steps at dt = 0.02: max |dE|/E = %.3e (end %.3e)\n",
                static_cast<unsigned long long>(seed), d.max_rel, d.end_rel);
    EXPECT_LT(d.max_rel, 1e-3);
  }
}

TEST(DryGas, EnergyErrorFallsAsDtSquared) {
  // Each collision carries an energy error of random sign (the force has a kink where a
  // contact opens and closes: the trapezoid of a step across it misses kn x_in x_out / 2),
  // so the drift of one run is a random walk of many ~dt² steps: its root mean square
  // over seeds falls as dt². Single ratios are noisy; the slope over dt = 0.02 … 0.0025
  // (a factor 8) is the test.
  const double T = 1000.0;
  const double dts[4] = {0.02, 0.01, 0.005, 0.0025};
  double rms[4] = {0, 0, 0, 0};
  const int seeds = 6;
  for (int s = 0; s < seeds; ++s)
    for (int k = 0; k < 4; ++k) {
      const Drift d = energy_drift(dts[k], T, false, 100 + static_cast<std::uint64_t>(s), 0.1);
      rms[k] += d.max_rel * d.max_rel / seeds;
    }
  for (double& r : rms) r = std::sqrt(r);
  // least-squares slope of log(rms) against log(dt)
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  for (int k = 0; k < 4; ++k) {
    const double lx = std::log(dts[k]), ly = std::log(rms[k]);
    sx += lx;
    sy += ly;
    sxx += lx * lx;
    sxy += lx * ly;
  }
  const double slope = (4 * sxy - sx * sy) / (4 * sxx - sx * sx);
  std::printf(
      "dry gas, e = 1, mu = 0, over %g (rms over %d seeds of max |dE|/E): dt 0.02 -> %.3e, 0.01 -> %.3e, "
      "0.005 -> %.3e, 0.0025 -> %.3e; log-log slope %.2f (second order: 2)\n",
      T, seeds, rms[0], rms[1], rms[2], rms[3], slope);
  EXPECT_GT(slope, 1.6);
  EXPECT_LT(slope, 2.6);
  EXPECT_GT(rms[0] / rms[3], 30.0);  // 8x smaller dt, 64x smaller error ideally
}

TEST(DryGas, MomentumIsConservedToRoundOff) {
  const auto specs = test::random_gas(7, 640, kLx, kLy, 0.8, 1.2, 0.2);
  SimConfig c = test::particles_config({"capillary.enabled=false", "time.t_end=200", "domain.periodic_x=true",
                                        "domain.periodic_y=true", "domain.xlo=0", "domain.xhi=30", "domain.ylo=0",
                                        "domain.yhi=30"});  // e = 0.5, μ = 0.25: dissipative, momentum still conserved
  Simulation sim(c, specs);
  auto momentum = [&](double& px, double& py, double& scale) {
    const auto& p = sim.particles();
    px = py = scale = 0;
    for (std::size_t k = 0; k < p.n_system; ++k) {
      px += p.m[k] * p.vx[k];
      py += p.m[k] * p.vy[k];
      scale += p.m[k] * std::hypot(p.vx[k], p.vy[k]);
    }
  };
  double px0, py0, s0;
  momentum(px0, py0, s0);
  while (!sim.finished()) sim.step();
  double px1, py1, s1;
  momentum(px1, py1, s1);
  std::printf("momentum: initial (%.3e, %.3e), final (%.3e, %.3e), scale %.3e, contacts %lld\n", px0, py0, px1, py1, s0,
              static_cast<long long>(sim.stored().n_contacts));
  EXPECT_LT(std::fabs(px1 - px0) / s0, 1e-13);
  EXPECT_LT(std::fabs(py1 - py0) / s0, 1e-13);
  EXPECT_LT(sim.stored().e_kin(), 0.5 * (s0 * s0));  // it did dissipate (the test is not trivial)
}

namespace {

// Dense wet pack: 30 × 26 triangular lattice of spacing 1.1, d ∈ [0.8, 1.0] (φ ≈ 0.67),
// periodic, speeds up to 0.3, e = 1, μ = 0, capillary on (d̄ = 0.5 mm).
Drift wet_pack_drift(double dt, double t_end, std::uint64_t seed, double* end_signed = nullptr) {
  const int nx = 30, ny = 26;
  const double a = 1.1, lx = nx * a, ly = ny * a * std::sqrt(3.0) / 2.0;
  const auto specs = test::lattice_pack(seed, nx, ny, a, 0.8, 1.0, 0.3);
  SimConfig c = test::particles_config(
      {"capillary.enabled=true", "material.restitution=1", "material.mu=0", fmt::format("time.dt={}", dt),
       fmt::format("time.t_end={}", t_end), "domain.periodic_x=true", "domain.periodic_y=true", "domain.xlo=0",
       fmt::format("domain.xhi={}", lx), "domain.ylo=0", fmt::format("domain.yhi={}", ly)});
  Simulation sim(c, specs);
  auto energy = [&] {
    const Stored s = sim.stored();
    return s.e_kin() + s.e_el() + s.e_capillary() + sim.ledger().e_bb;
  };
  const double e0 = energy();
  Drift d;
  while (!sim.finished()) {
    sim.step();
    if (sim.step_count() % 50 == 0) d.max_rel = std::max(d.max_rel, std::fabs(energy() - e0) / e0);
  }
  d.end_rel = std::fabs(energy() - e0) / e0;
  if (end_signed) *end_signed = (energy() - e0) / e0;
  d.ruptures = sim.ledger().ruptured;
  d.formed = sim.ledger().formed;
  return d;
}

}  // namespace

TEST(WetPack, EnergyWithBridgesIsConservedOver1e5Steps) {
  // 1e5 steps at dt = 0.02, several seeds: E_kin + E_el + e_cap + e_cap_overlap + e_bb
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    const Drift a = wet_pack_drift(0.02, 2000.0, seed);
    std::printf(
        "wet pack seed %llu, 1e5 steps at dt = 0.02: max |dE|/E = %.3e (end %.3e), %lld formed, %lld ruptured\n",
        static_cast<unsigned long long>(seed), a.max_rel, a.end_rel, static_cast<long long>(a.formed),
        static_cast<long long>(a.ruptures));
    ASSERT_GT(a.ruptures, 500);  // many formations and ruptures are exercised
    EXPECT_LT(a.max_rel, 1e-3);
  }
}

TEST(WetPack, EnergyErrorFallsAtLeastLinearlyWithDt) {
  // A bridge forms at the first step the surfaces touch, with the full force F_c(0), and
  // ruptures at the first step past S_max. Each event therefore carries an energy error
  // of order F_c v dt of random sign (the trapezoid of a force that jumps inside a step):
  // the total is a random walk whose size ∝ dt. Its root mean square over seeds is
  // compared across dt (different dt give different chaotic trajectories).
  const double T = 500.0;
  const double dts[3] = {0.02, 0.01, 0.005};
  double rms[3] = {0, 0, 0};
  const int seeds = 6;
  for (int s = 0; s < seeds; ++s)
    for (int k = 0; k < 3; ++k) {
      const Drift d = wet_pack_drift(dts[k], T, 200 + static_cast<std::uint64_t>(s));
      rms[k] += d.max_rel * d.max_rel / seeds;
    }
  for (double& r : rms) r = std::sqrt(r);
  std::printf(
      "wet pack over %g (rms over %d seeds of max |dE|/E): dt 0.02 -> %.3e, 0.01 -> %.3e, 0.005 -> %.3e; "
      "ratios %.2f, %.2f (first order: 2, 2)\n",
      T, seeds, rms[0], rms[1], rms[2], rms[0] / rms[1], rms[1] / rms[2]);
  EXPECT_LT(rms[0], 1e-3);
  EXPECT_GT(rms[0] / rms[1], 1.4);
  EXPECT_GT(rms[1] / rms[2], 1.4);
  EXPECT_GT(rms[0] / rms[2], 3.0);
}

// The shear cell and its protocol (paper §II B; docs/model.md §6): the built cell, the walls'
// shape and velocity against the formulas, the cycle/α bookkeeping, and compression to
// equilibrium at P_init.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "contact/contact_table.hpp"
#include "scenario/shear_cell_scenario.hpp"
#include "support/test_support.hpp"

using namespace wetdem;

namespace {

SimConfig cell_config(const std::vector<std::string>& extra = {}) {
  return resolve(test::tree(extra));
}

}  // namespace

TEST(ShearCell, BuiltCellHasNoOverlaps) {
  for (std::uint64_t seed : {1u, 2u, 3u}) {
    Simulation sim(cell_config({fmt::format("scenario.seed={}", seed)}));
    const auto& p = sim.particles();
    EXPECT_EQ(p.n_system, 39u * 14u);  // grid of spacing d_max = 1.2 in 47 x 17
    for (std::size_t a = 0; a < p.size(); ++a)
      for (std::size_t b = a + 1; b < p.size(); ++b) {
        if (p.group[a] != Group::system && p.group[b] != Group::system) continue;
        const double r = std::hypot(p.x[a] - p.x[b], p.y[a] - p.y[b]);
        EXPECT_GE(r, 0.5 * (p.d[a] + p.d[b])) << "ids " << p.id[a] << " " << p.id[b];
      }
    for (std::size_t k = 0; k < p.n_system; ++k) {
      EXPECT_GE(p.d[k], 0.8);
      EXPECT_LE(p.d[k], 1.2);
    }
    // zero total momentum, non-zero random velocities
    double px = 0, py = 0, ke = 0;
    for (std::size_t k = 0; k < p.n_system; ++k) {
      px += p.m[k] * p.vx[k];
      py += p.m[k] * p.vy[k];
      ke += p.m[k] * (p.vx[k] * p.vx[k] + p.vy[k] * p.vy[k]);
    }
    EXPECT_NEAR(px, 0.0, 1e-12);
    EXPECT_NEAR(py, 0.0, 1e-12);
    EXPECT_GT(ke, 0.1);
  }
}

TEST(ShearCell, WallsLeaveNoGapAtAnyShape) {
  // neighbouring wall particles must be closer than wall_d + d_min (no passage) for the
  // flat and the most bent shape; the row ends meet the side columns
  SimConfig c =
      cell_config({"protocol.servo_max_cycles=0", "protocol.servo_min_cycles=0", "protocol.compress_hold_time=0"});
  Simulation sim(c);
  auto& pr = as_shear_cell(sim.scenario()).protocol_state();
  auto& p = sim.particles();
  pr.wall(WallId::bottom).pressure = pr.wall(WallId::top).pressure = c.scenario_as<ShearCellConfig>().p_init;
  ASSERT_TRUE(pr.compress_sample(0, 0.0, 1.0));  // straight to shearing, baselines fixed
  const std::int64_t spc = pr.clock().steps_per_cycle();
  for (std::int64_t n : {std::int64_t{0}, spc / 4 - 1, spc / 2, 3 * spc / 4 - 1}) {
    pr.move_walls(p, n);
    const double dmin_gap = c.scenario_as<ShearCellConfig>().wall_d + c.scenario_as<ShearCellConfig>().d_min;
    for (int w = 0; w < 4; ++w) {
      const auto& ws = pr.wall(static_cast<WallId>(w));
      for (std::int32_t k = ws.begin + 1; k < ws.end; ++k)
        EXPECT_LT(std::hypot(p.x[k] - p.x[k - 1], p.y[k] - p.y[k - 1]), dmin_gap)
            << wall_name(static_cast<WallId>(w)) << " step " << n;
    }
    // corners: the end particles of the top/bottom rows are within reach of a side column particle
    for (int w = 0; w < 2; ++w) {
      const auto& ws = pr.wall(static_cast<WallId>(w));
      for (std::int32_t end : {ws.begin, ws.end - 1}) {
        double best = 1e9;
        for (int s = 2; s < 4; ++s)
          for (std::int32_t k = pr.wall(static_cast<WallId>(s)).begin; k < pr.wall(static_cast<WallId>(s)).end; ++k)
            best = std::min(best, std::hypot(p.x[k] - p.x[end], p.y[k] - p.y[end]));
        EXPECT_LT(best, dmin_gap);
      }
    }
  }
}

TEST(ShearCell, WallShapeAndVelocityMatchTheFormulas) {
  SimConfig c =
      cell_config({"protocol.servo_max_cycles=0", "protocol.servo_min_cycles=0", "protocol.compress_hold_time=0"});
  Simulation sim(c);
  auto& pr = as_shear_cell(sim.scenario()).protocol_state();
  auto& p = sim.particles();
  pr.wall(WallId::bottom).pressure = pr.wall(WallId::top).pressure = c.scenario_as<ShearCellConfig>().p_init;
  const std::int64_t n0 = 1000;
  ASSERT_TRUE(pr.compress_sample(n0, 0.0, 1.0));
  EXPECT_EQ(pr.phase(), Phase::shear_fixed);
  const double T = pr.clock().period_effective(), Lx = c.scenario_as<ShearCellConfig>().lx,
               am = c.scenario_as<ShearCellConfig>().alpha_max, dt = c.dt;
  EXPECT_NEAR(T, c.scenario_as<ShearCellConfig>().period, dt);
  const double cb = pr.wall(WallId::bottom).base, ct = pr.wall(WallId::top).base;
  for (std::int64_t k :
       {std::int64_t{0}, std::int64_t{1}, std::int64_t{777}, pr.clock().steps_per_cycle() / 4,
        pr.clock().steps_per_cycle() / 3, pr.clock().steps_per_cycle() - 1, 5 * pr.clock().steps_per_cycle() + 123}) {
    const std::int64_t n = n0 + k;
    pr.move_walls(p, n);  // positions at n+1, velocities of the step n -> n+1
    const double t1 = static_cast<double>(k + 1) * dt, th = (static_cast<double>(k) + 0.5) * dt;
    const double a1 = am * std::sin(2 * std::numbers::pi * t1 / T);
    const double h1 = 0.5 * Lx * std::tan(a1);
    const double ah = am * std::sin(2 * std::numbers::pi * th / T);
    const double hdot = 0.5 * Lx / (std::cos(ah) * std::cos(ah)) * am * std::cos(2 * std::numbers::pi * th / T) * 2 *
                        std::numbers::pi / T;
    EXPECT_NEAR(pr.clock().alpha_at(n + 1), a1, 1e-12);
    for (int w = 0; w < 2; ++w) {
      const auto& ws = pr.wall(static_cast<WallId>(w));
      const double C = w == 0 ? cb : ct;
      for (std::int32_t q = ws.begin; q < ws.end; ++q) {
        const double s = 1.0 - std::pow(2.0 * p.x[q] / Lx, 2);
        EXPECT_NEAR(p.y[q], C + h1 * s, 1e-12);
        EXPECT_NEAR(p.vy[q], hdot * s, 1e-12);
        EXPECT_EQ(p.vx[q], 0.0);
      }
      // endpoints fixed at the baseline
      EXPECT_NEAR(p.y[ws.begin], C, 1e-12);
      EXPECT_NEAR(p.y[ws.end - 1], C, 1e-12);
      EXPECT_NEAR(std::fabs(p.x[ws.begin]), 0.5 * Lx, 1e-12);
      // the angle between the endpoint line and the centre of the wall (h above the
      // endpoints: y − C = h s for every particle) is α
      const std::int32_t mid = (ws.begin + ws.end - 1) / 2;
      const double smid = 1.0 - std::pow(2.0 * p.x[mid] / Lx, 2);
      EXPECT_NEAR(std::atan((p.y[mid] - C) / (smid * 0.5 * Lx)), a1, 1e-12);
    }
  }
  // the velocity is the time derivative of the motion: central difference of positions
  const auto& top = pr.wall(WallId::top);
  const std::int32_t mid = (top.begin + top.end - 1) / 2;
  pr.move_walls(p, n0 + 4000);
  const double y1 = p.y[mid], v = p.vy[mid];
  pr.move_walls(p, n0 + 4001);
  const double y2 = p.y[mid];
  EXPECT_NEAR((y2 - y1) / dt / v, 1.0, 1e-4);  // midpoint derivative vs difference: O(dt²)
}

TEST(ShearCell, CycleAndAlphaBookkeepingFollowTheTime) {
  SimConfig c = cell_config({"protocol.servo_max_cycles=0", "protocol.servo_min_cycles=0",
                             "protocol.compress_hold_time=0", "protocol.period=100"});
  Simulation sim(c);
  auto& pr = as_shear_cell(sim.scenario()).protocol_state();
  pr.wall(WallId::bottom).pressure = pr.wall(WallId::top).pressure = c.scenario_as<ShearCellConfig>().p_init;
  const std::int64_t n0 = 333;
  ASSERT_TRUE(pr.compress_sample(n0, 0.0, 1.0));
  const std::int64_t spc = pr.clock().steps_per_cycle();
  EXPECT_EQ(spc, 5000);
  EXPECT_EQ(pr.clock().cycle_of(n0), 0);
  EXPECT_EQ(pr.clock().cycle_of(n0 + 1), 1);
  EXPECT_EQ(pr.clock().cycle_of(n0 + spc), 1);
  EXPECT_EQ(pr.clock().cycle_of(n0 + spc + 1), 2);
  EXPECT_TRUE(pr.clock().is_cycle_end(n0 + spc));
  EXPECT_TRUE(pr.clock().is_cycle_end(n0 + 7 * spc));
  EXPECT_FALSE(pr.clock().is_cycle_end(n0 + spc - 1));
  EXPECT_FALSE(pr.clock().is_cycle_end(n0));
  // a cycle: 0 rising to α_m at T/4, falling to −α_m at 3T/4, rising back to 0
  EXPECT_NEAR(pr.clock().alpha_at(n0 + spc / 4), c.scenario_as<ShearCellConfig>().alpha_max, 1e-12);
  EXPECT_NEAR(pr.clock().alpha_at(n0 + 3 * spc / 4), -c.scenario_as<ShearCellConfig>().alpha_max, 1e-12);
  EXPECT_NEAR(pr.clock().alpha_at(n0 + spc), 0.0, 1e-15);
  EXPECT_TRUE(pr.clock().rising_at(n0 + 10));
  EXPECT_FALSE(pr.clock().rising_at(n0 + spc / 2));
  EXPECT_TRUE(pr.clock().rising_at(n0 + 3 * spc / 4 + 10));
}

namespace {

struct Rest {
  Sample s;
  double boundary_yy = 0;  ///< (Σ_wall contacts y_c F_y − Σ_i y_i F_i,y + Σ m v_y²) / A
  double side_yy = 0;      ///< the side walls' part of it
  double t = 0;
  std::string reason;
};

// Compress a default cell to rest and measure the pressures, plus the boundary form of
// the stress: for the system, Σ_i Σ_c (x_c − x_i) ⊗ f_c = Σ_wall contacts x_c ⊗ f_c −
// Σ_i x_i ⊗ F_i (internal pairs cancel), so Π_yy A = Σ_wall y_c f_y − Σ y_i F_y,i + Σ m v_y².
Rest compress(bool wet, double P) {
  SimConfig c = resolve(
      test::tree({wet ? "capillary.enabled=true" : "capillary.enabled=false", fmt::format("protocol.p_init={}", P)}));
  Simulation sim(c);
  Rest r;
  while (sim.phase() == Phase::compress && sim.time() < c.scenario_as<ShearCellConfig>().compress_max_time + 1) {
    const StepEvents ev = sim.step();
    if (ev.sampled) r.s = ev.sample;
  }
  r.t = sim.time();
  r.reason = as_shear_cell(sim.scenario()).protocol_state().history()[0].reason;
  // the last step was a sample (compression ends on a sample): forces are those of the virial
  const auto& p = sim.particles();
  double b = 0, side = 0;
  for (const auto& e : contact::contact_table(p, sim.pairs(), sim.domain(), sim.force_params())) {
    const auto i = static_cast<std::size_t>(e.i), j = static_cast<std::size_t>(e.j);
    if (p.group[j] == Group::system) continue;
    const double dx = p.x[i] - p.x[j], dy = p.y[i] - p.y[j], rr = std::hypot(dx, dy);
    const double nx = dx / rr, ny = dy / rr, ov = 0.5 * (p.d[i] + p.d[j]) - rr;
    const double fn = (e.contact ? e.fn : 0.0) - (e.bridge ? e.fcap : 0.0);
    const double Fy = fn * ny + e.ft * nx;  // on the system particle (t = (−n_y, n_x))
    const double yc = p.y[i] - (0.5 * p.d[i] - 0.5 * ov) * ny;
    b += yc * Fy;
    if (p.wall[j] == index(WallId::left) || p.wall[j] == index(WallId::right)) side += yc * Fy;
  }
  for (std::size_t k = 0; k < p.n_system; ++k) b += -p.y[k] * p.fy[k] + p.m[k] * p.vy[k] * p.vy[k];
  const double A = as_shear_cell(sim.scenario()).protocol_state().area();
  // b is the moment of the forces on the system: compression is the opposite sign
  r.boundary_yy = -b / A;
  r.side_yy = -side / A;
  return r;
}

}  // namespace

TEST(ShearCell, CompressionReachesEquilibriumAtPinit) {
  for (bool wet : {true, false}) {
    for (double P : {0.08, 0.2}) {
      const Rest r = compress(wet, P);
      std::printf(
          "compress wet=%d P=%.2f: at rest at t = %.0f; P1 = %.5f, P2 = %.5f, Pi_yy = %.5f (boundary form %.5f, "
          "of which side walls %.5f), Pi_xx = %.5f, p_stress = %.5f, Pi_xx/Pi_yy = %.3f, gap = %.3f\n",
          wet, P, r.t, r.s.p1, r.s.p2, r.s.syy, r.boundary_yy, r.side_yy, r.s.sxx, r.s.p_stress, r.s.sxx / r.s.syy,
          r.s.gap);
      EXPECT_EQ(r.reason, "at rest");
      EXPECT_NEAR(r.s.p1 / P, 1.0, 0.02);
      EXPECT_NEAR(r.s.p2 / P, 1.0, 0.02);
      // the stress tensor is the boundary tractions: exact identity up to the tiny net forces
      EXPECT_NEAR(r.s.syy / r.boundary_yy, 1.0, 1e-6);
      // normal stress vs wall pressure: they differ by the friction tractions on the side
      // walls and the bumpiness of the particle walls (contact points lie inside the face
      // line), ~1 % here; 2 % is the bound, 2.5 % for the weak cohesive pack at 0.08
      EXPECT_NEAR(r.s.syy / r.s.p_cf, 1.0, (wet && P < 0.1) ? 0.025 : 0.02);
    }
  }
}

TEST(ShearCell, WithGravityTheBottomServoCarriesTheWeight) {
  // Both servo walls under P_init cannot hold a pack with weight W: the net force W drove
  // pack and walls down at W/(γM) until particles left under the side walls (a dry run at
  // P_init = 0.06 stopped at t ≈ 1946). The bottom servo pushes with P_init + W/Lx instead.
  const double P = 0.06;
  SimConfig c =
      resolve(test::tree({"capillary.enabled=false", "physics.gravity=true", fmt::format("protocol.p_init={}", P)}));
  Simulation sim(c);
  Sample s;
  while (sim.phase() == Phase::compress && sim.time() < c.scenario_as<ShearCellConfig>().compress_max_time + 1) {
    const StepEvents ev = sim.step();
    if (ev.sampled) s = ev.sample;
  }
  const auto& proto = as_shear_cell(sim.scenario()).protocol_state();
  EXPECT_EQ(proto.history()[0].reason, "at rest");
  double w = 0;
  for (std::size_t k = 0; k < sim.particles().n_system; ++k) w += sim.particles().m[k] * c.g_sim;
  const double lx = c.scenario_as<ShearCellConfig>().lx;
  EXPECT_NEAR(proto.target_pressure(WallId::bottom), P + w / lx, 1e-15);
  EXPECT_NEAR(s.p1 / P, 1.0, 0.02);
  EXPECT_NEAR(s.p2 / (P + w / lx), 1.0, 0.02);
  EXPECT_GT(w / lx, 0.2 * P);  // the weight is a fifth of the confinement here: not a small effect
}

TEST(ShearCell, FirstDirectionDownMirrorsTheCycle) {
  for (const char* dir : {"up", "down"}) {
    SimConfig c =
        cell_config({"protocol.servo_max_cycles=0", "protocol.servo_min_cycles=0", "protocol.compress_hold_time=0",
                     "protocol.period=100", fmt::format("protocol.first_direction={}", dir)});
    Simulation sim(c);
    auto& pr = as_shear_cell(sim.scenario()).protocol_state();
    pr.wall(WallId::bottom).pressure = pr.wall(WallId::top).pressure = c.scenario_as<ShearCellConfig>().p_init;
    ASSERT_TRUE(pr.compress_sample(0, 0.0, 1.0));
    const std::int64_t spc = pr.clock().steps_per_cycle();
    const double sgn = std::string(dir) == "down" ? -1.0 : 1.0;
    EXPECT_NEAR(pr.clock().alpha_at(spc / 4), sgn * c.scenario_as<ShearCellConfig>().alpha_max, 1e-12);
    EXPECT_NEAR(pr.clock().alpha_at(3 * spc / 4), -sgn * c.scenario_as<ShearCellConfig>().alpha_max, 1e-12);
    EXPECT_EQ(pr.clock().rising_at(10), sgn > 0);  // "up" branch means dα/dt > 0 in both cases
    // the wall centre moves in the direction of α
    auto& p = sim.particles();
    pr.move_walls(p, spc / 8);
    const auto& top = pr.wall(WallId::top);
    const std::int32_t mid = (top.begin + top.end - 1) / 2;
    EXPECT_GT(sgn * (p.y[mid] - top.base), 0.0);
  }
}

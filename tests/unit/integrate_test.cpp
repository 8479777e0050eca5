// The fused kick_drift stage (integrate/velocity_verlet.hpp, kick_drift_prepare) against
// the passes it fuses, run one after the other: half kick, drift, the neighbour list's
// rebuild check, the force pass's preparation (zeroed forces, packed records). Every bit
// of every particle array and record, and the check's answer, must be the same.
#include <gtest/gtest.h>

#include <cstring>
#include <vector>

#include <fmt/format.h>

#include "contact/force_pass.hpp"
#include "core/parallel.hpp"
#include "integrate/velocity_verlet.hpp"
#include "neighbor/pair_list.hpp"
#include "sim/simulation.hpp"
#include "support/test_support.hpp"

using namespace wetdem;

namespace {

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

// Both ways on copies of sim's particles, with `check` (its rx, ry: the positions to
// compare with).
void compare_fused(const Simulation& sim, const DriftCheck& check, int threads, bool free_driven) {
  Particles a = sim.particles(), b = sim.particles();
  if (free_driven)  // a few wall particles made free driven ones: they drift in the tail loop
    for (Particles* p : {&a, &b})
      for (std::size_t k = p->n_system; k < p->size(); k += 7) {
        p->group[k] = Group::driven;
        p->wall[k] = -1;
        p->vx[k] = 0.01 * static_cast<double>(k % 5);
      }
  const ForceParams& fp = sim.force_params();
  const double dt = sim.config().dt;
  ForceScratch sa, sb;

  half_kick(a, dt, threads);
  drift(a, dt, threads);
  std::size_t far_a = 0;
  if (!check.always) far_a = count_far(a.x.data(), a.y.data(), check, 0, a.size());
  const ForcePrep prep_a(a, fp, sa);
  prep_a.rows(0, a.size());

  const ForcePrep prep_b(b, fp, sb);
  const bool far_b = kick_drift_prepare(b, dt, threads, check, row_work(prep_b));

  EXPECT_EQ(check.always || far_a != 0, far_b);
  for (auto m : {&Particles::x, &Particles::y, &Particles::vx, &Particles::vy, &Particles::omega, &Particles::fx,
                 &Particles::fy, &Particles::tq})
    EXPECT_TRUE(same_bits(a.*m, b.*m));
  ASSERT_EQ(sa.hot.size(), sb.hot.size());
  EXPECT_EQ(std::memcmp(sa.hot.data(), sb.hot.data(), sa.hot.size() * sizeof(HotParticle)), 0);
  if (fp.gravity != 0.0) {
    EXPECT_EQ(b.fy[0], -b.m[0] * fp.gravity);  // the prepared force of a system particle
  } else {
    EXPECT_EQ(b.fy[0], 0.0);
  }
}

}  // namespace

TEST(KickDriftPrepare, IsBitForBitThePassesItFuses) {
  // the wet shear cell under gravity (walls, a servo, gravity in the prepared forces) and a
  // Lees–Edwards box of several blocks on 1 and 2 threads; the check against the last
  // build's positions (nothing far) and against the positions of the step before with a
  // tiny room (many far)
  struct Case {
    std::vector<std::string> sets;
    int steps;
    bool walls;  ///< rows after the system's (the tail of the fused pass)
  };
  const std::vector<Case> cases = {
      {{"capillary.enabled=true", "physics.gravity=true"}, 3000, true},
      {{"scenario.type=lees_edwards", "lees_edwards.n_particles=6000", "lees_edwards.compress_max_time=5"},
       200,
       false}};
  for (const Case& c : cases) {
    Simulation sim(resolve(test::tree(c.sets)));
    for (int k = 0; k < c.steps; ++k) sim.step();
    const Particles& p = sim.particles();
    ASSERT_EQ(p.size() > p.n_system, c.walls);
    ASSERT_EQ(par::n_blocks(p.size()) > 1, !c.walls);  // the box: several blocks for 2 threads
    const DriftCheck built = sim.neighbor().drift_check(p.size(), &sim.domain());
    ASSERT_FALSE(built.always);
    DriftCheck tight;
    tight.rx = p.x.data();
    tight.ry = p.y.data();
    tight.lim = 1e-30;
    tight.always = false;
    const DriftCheck always;
    const DriftCheck* checks[] = {&built, &tight, &always};
    for (int threads : {1, 2})
      for (const DriftCheck* check : checks)
        for (bool driven : {false, c.walls}) {
          SCOPED_TRACE(fmt::format("{} threads {} check {} free driven {}", c.sets[0], threads,
                                   check == &built   ? "built"
                                   : check == &tight ? "tight"
                                                     : "always",
                                   driven));
          compare_fused(sim, *check, threads, driven);
        }
  }
}

TEST(KickDriftPrepare, SeesParticlesFarFromTheirBuildPositions) {
  // one particle moved past the room since the build: the fused pass reports it, whichever
  // row it is in (first, last system one, a wall)
  Simulation sim(resolve(test::tree({})));
  for (int k = 0; k < 100; ++k) sim.step();
  const Particles& p = sim.particles();
  std::vector<double> rx = p.x, ry = p.y;
  DriftCheck c;
  c.rx = rx.data();
  c.ry = ry.data();
  c.lim = 0.25;  // room 0.5: more than any particle moves in one step here
  c.always = false;
  for (std::size_t k : {std::size_t{0}, p.n_system - 1, p.size() - 1}) {
    SCOPED_TRACE(fmt::format("row {}", k));
    Particles q = p;
    ForceScratch sc;
    const ForcePrep prep(q, sim.force_params(), sc);
    EXPECT_FALSE(kick_drift_prepare(q, sim.config().dt, 1, c, row_work(prep)));
    rx[k] += 0.6;
    q = p;
    EXPECT_TRUE(kick_drift_prepare(q, sim.config().dt, 1, c, row_work(prep)));
    rx[k] -= 0.6;
  }
}

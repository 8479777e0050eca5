// output.dissipation (issue 29, item 2; diag/dissipation.hpp): each particle's share of
// every loss.
//   - Σ over all particles (walls included) of each share = the ledger's channel, to 1e-9
//     relative, in the shear cell, the Lees–Edwards box and the particles scenario, with
//     every slip rule (material.slip_rule) and both formation modes (capillary.formation);
//   - the output changes no bit of the trajectory;
//   - one pair alone: its own losses are the ledger's (exactly), each particle's share
//     half of them (exactly), and its own losses go back to zero when it stops interacting.
#include <gtest/gtest.h>

#include <fmt/format.h>

#include <cmath>
#include <string>
#include <vector>

#include "sim/sim_config.hpp"
#include "sim/simulation.hpp"
#include "support/test_support.hpp"

using namespace wetdem;

namespace {

/// The ledger's channels in the order of LossShares::share.
std::vector<double> ledger_channels(const Ledger& L) {
  return {L.damp_n, L.damp_t, L.slip, L.e_bb};
}

void expect_shares_close_the_ledger(const Simulation& sim) {
  ASSERT_TRUE(sim.loss_shares().on);
  const std::vector<double> now = sim.loss_shares_now();
  const std::vector<double> led = ledger_channels(sim.ledger());
  for (std::size_t c = 0; c < LossShares::kChannels; ++c) {
    const double tot = total_share(now, c);
    EXPECT_LE(std::fabs(tot - led[c]), 1e-9 * std::fabs(led[c]))
        << LossShares::kNames[c] << ": Σ shares " << tot << ", ledger " << led[c] << " (step " << sim.step_count()
        << ")";
  }
}

std::vector<std::string> shear_cell_sets() {
  return {"scenario.type=shear_cell",
          "shear_cell.lx=16",
          "shear_cell.ly=10",
          "protocol.period=40",
          "protocol.compress_max_time=30",
          "protocol.servo_max_cycles=1",
          "protocol.fixed_max_cycles=1",
          "protocol.measure_cycles=1"};
}
std::vector<std::string> lees_edwards_sets() {
  return {"scenario.type=lees_edwards",        "lees_edwards.n_particles=120", "lees_edwards.window=0.05",
          "lees_edwards.compress_max_time=60", "lees_edwards.settle_cycles=1", "lees_edwards.measure_cycles=1",
          "lees_edwards.shear_rate=2e-2"};
}

struct Case {
  std::string scenario;
  std::vector<std::string> sets;
};

/// Steps `n` steps, checking the closure every `every`; returns the simulation.
void step_and_check(Simulation& sim, int n, int every) {
  for (int k = 1; k <= n && !sim.finished(); ++k) {
    sim.step();
    if (k % every == 0) {
      expect_shares_close_the_ledger(sim);
      if (::testing::Test::HasFailure()) return;
    }
  }
  expect_shares_close_the_ledger(sim);
}

}  // namespace

TEST(Dissipation, SharesSumToEveryLedgerChannelInEveryScenarioSlipRuleAndFormationMode) {
  const auto gas = test::random_gas(11, 300, 24.0, 24.0, 0.8, 1.2, 0.5);
  const std::vector<std::string> periodic = {"domain.periodic_x=true", "domain.periodic_y=true", "domain.xhi=24",
                                             "domain.yhi=24"};
  int ruptures = 0, slipping = 0;
  for (const char* scenario : {"shear_cell", "lees_edwards", "particles"})
    for (const char* rule : {"scaled", "luding", "untruncated"})
      for (const char* formation : {"contact", "distance"}) {
        SCOPED_TRACE(fmt::format("{}, slip_rule {}, formation {}", scenario, rule, formation));
        std::vector<std::string> sets = std::string(scenario) == "shear_cell"     ? shear_cell_sets()
                                        : std::string(scenario) == "lees_edwards" ? lees_edwards_sets()
                                                                                  : periodic;
        sets.push_back(fmt::format("material.slip_rule={}", rule));
        sets.push_back(fmt::format("capillary.formation={}", formation));
        sets.push_back("output.dissipation=true");
        if (std::string(scenario) == "particles") {
          sets.push_back("time.t_end=60");
          Simulation sim(test::particles_config(sets), gas);
          step_and_check(sim, 3000, 500);
          ruptures += sim.ledger().ruptured > 0;
          slipping += sim.ledger().slip != 0;
        } else {
          Simulation sim(resolve(test::tree(sets)));
          step_and_check(sim, 3000, 500);
          ruptures += sim.ledger().ruptured > 0;
          slipping += sim.ledger().slip != 0;
        }
        if (HasFailure()) return;
      }
  // the channels were exercised: every run slid (the slip channel of the luding and untruncated
  // rules may be negative: docs/model.md), most ruptured bridges
  EXPECT_EQ(slipping, 18);
  EXPECT_GE(ruptures, 12);
}

TEST(Dissipation, TheOutputChangesNoBitOfTheTrajectory) {
  for (const auto& base : {shear_cell_sets(), lees_edwards_sets()}) {
    std::vector<std::string> on = base;
    on.push_back("output.dissipation=true");
    Simulation a(resolve(test::tree(base))), b(resolve(test::tree(on)));
    for (int k = 0; k < 2000; ++k) {
      a.step();
      b.step();
    }
    EXPECT_EQ(a.state_hash(), b.state_hash());
    EXPECT_EQ(a.ledger().damp_n, b.ledger().damp_n);
    EXPECT_EQ(a.ledger().slip, b.ledger().slip);
    EXPECT_FALSE(a.loss_shares().on);
    EXPECT_TRUE(a.pairs().own_damp_n.empty());
  }
}

TEST(Dissipation, OnePairOwnsTheWholeLedgerAndEachDiskHalfUntilItSeparates) {
  // two wet disks hit off-centre (dashpots and slip), rebound and pull their bridge to
  // rupture; nothing else interacts: the pair's own losses are the ledger's bit for bit
  // while it interacts, each disk's share is half the ledger (×½ is exact), and once the
  // bridge has ruptured the pair owns nothing and the contact table is empty
  std::vector<ParticleSpec> specs(2);
  specs[0].x = 0.0;
  specs[0].y = 0.0;
  specs[0].vx = 0.4;
  specs[0].d = 1.0;
  specs[1].x = 1.3;
  specs[1].y = 0.35;
  specs[1].vx = -0.4;
  specs[1].d = 1.1;
  Simulation sim(test::particles_config({"time.t_end=200", "output.dissipation=true", "capillary.formation=contact"}),
                 specs);
  bool touched = false, ruptured = false;
  for (int k = 0; k < 10000 && !ruptured; ++k) {
    sim.step();
    const PairList& pl = sim.pairs();
    ASSERT_EQ(pl.size(), 1u);
    const bool live = (pl.flags[0] & (pairflag::contact | pairflag::bridge)) != 0;
    touched = touched || (pl.flags[0] & pairflag::contact);
    const Ledger& L = sim.ledger();
    const std::vector<double> s = sim.loss_shares_now();
    for (std::size_t c = 0; c < LossShares::kChannels; ++c)
      for (std::size_t id = 0; id < 2; ++id) EXPECT_EQ(s[4 * id + c], 0.5 * ledger_channels(L)[c]) << c;
    if (live) {
      EXPECT_EQ(pl.own_damp_n[0], L.damp_n);
      EXPECT_EQ(pl.own_damp_t[0], L.damp_t);
      EXPECT_EQ(pl.own_slip[0], L.slip);
    } else {
      EXPECT_EQ(pl.own_damp_n[0], 0.0);
      EXPECT_EQ(pl.own_damp_t[0], 0.0);
      EXPECT_EQ(pl.own_slip[0], 0.0);
    }
    ruptured = L.ruptured > 0;
    if (HasFailure()) return;
  }
  ASSERT_TRUE(touched);
  ASSERT_TRUE(ruptured);
  EXPECT_GT(sim.ledger().damp_n, 0.0);
  EXPECT_GT(sim.ledger().damp_t, 0.0);
  EXPECT_GT(sim.ledger().e_bb, 0.0);
  EXPECT_EQ(sim.pairs().own_damp_n[0], 0.0);
}

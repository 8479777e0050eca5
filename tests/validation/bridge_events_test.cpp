// Bridge events (output.events, events.csv; issue 29 items 1 and 5) against the ledger:
//   - every formation and rupture of a run is one event, and the events add up to the
//     ledger — Σ energy over ruptures = e_bb, over formations apart = e_bf, the counts =
//     formed / ruptured — in the shear cell, the Lees–Edwards box and the particles
//     scenario, for every slip rule (material.slip_rule) and both formation modes
//     (capillary.formation);
//   - each event is what its kind says (a rupture beyond S_max of its pair, a formation at
//     contact or apart), its age the steps since the formation of that very bridge;
//   - the bridges' births survive a checkpoint, and a state loaded for a new run (--from)
//     starts their age there;
//   - cycles.csv e_bb_count is E_c(S_max) times the decreases of N_b between consecutive
//     samples: with a sample every step, in a monodisperse box, it is E_c(S_max) times
//     Σ max(0, ruptures − formations) of each step, and e_bb exactly when no step forms
//     and ruptures at once.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fmt/format.h>
#include <map>
#include <string>
#include <vector>

#include "contact/laws/capillary.hpp"
#include "diag/bridge_events.hpp"
#include "sim/checkpoint.hpp"
#include "sim/sim_config.hpp"
#include "sim/simulation.hpp"
#include "support/test_support.hpp"

namespace fs = std::filesystem;

namespace wetdem {
namespace {

const std::vector<std::string> kSlipRules = {"scaled", "luding", "untruncated"};
const std::vector<std::string> kFormations = {"contact", "distance"};

/// Every event a Simulation reports, from its construction on (the initial pass first).
struct Log {
  std::vector<BridgeEvent> rows;
  void take(const Simulation& s) {
    const auto& f = s.bridge_events().fresh();
    rows.insert(rows.end(), f.begin(), f.end());
  }
};

/// Step until `steps` steps are done or the run is finished, logging every pass.
void run(Simulation& s, Log& log, std::int64_t steps) {
  while (s.step_count() < steps && !s.finished()) {
    s.step();
    log.take(s);
  }
}

/// A pair's rupture distance S_max, for the checks of a rupture's gap (the pair list holds
/// it; the pair is still listed right after its rupture).
std::map<std::uint64_t, double> s_max_by_pair(const Simulation& s) {
  std::map<std::uint64_t, double> m;
  const Particles& p = s.particles();
  const PairList& pl = s.pairs();
  for (std::size_t q = 0; q < pl.size(); ++q)
    m[BridgeEventLog::key(p.id[static_cast<std::size_t>(pl.i[q])], p.id[static_cast<std::size_t>(pl.j[q])])] =
        pl.s_max[q];
  return m;
}

/// The events against the ledger, and each event by itself.
void expect_matches_ledger(const Simulation& s, const Log& log) {
  const Ledger& L = s.ledger();
  std::int64_t formed = 0, ruptured = 0;
  double e_bb = 0, e_bf = 0;
  std::map<std::uint64_t, std::int64_t> born;
  const bool distance = s.config().law.bridge.formation == capillary::Formation::distance;
  std::int64_t last_step = -1;
  std::pair<std::int64_t, std::int64_t> last_ids{-1, -1};
  for (const BridgeEvent& e : log.rows) {
    // ordered by step, then by ids
    ASSERT_GE(e.step, last_step);
    if (e.step == last_step) {
      ASSERT_LT(last_ids, std::make_pair(e.id_i, e.id_j));
    }
    last_step = e.step;
    last_ids = {e.id_i, e.id_j};
    ASSERT_LT(e.id_i, e.id_j);
    EXPECT_EQ(e.t, static_cast<double>(e.step) * s.config().dt);
    const std::uint64_t k = BridgeEventLog::key(static_cast<std::int32_t>(e.id_i), static_cast<std::int32_t>(e.id_j));
    switch (e.kind) {
      case BridgeEventKind::rupture: {
        ++ruptured;
        e_bb += e.energy;
        EXPECT_GT(e.energy, 0.0);
        EXPECT_GT(e.gap, 0.0);  // beyond S_max > 0
        const auto it = born.find(k);
        ASSERT_NE(it, born.end()) << "a rupture of a bridge that never formed: " << e.id_i << "-" << e.id_j;
        EXPECT_EQ(e.age, static_cast<double>(e.step - it->second) * s.config().dt);
        EXPECT_GT(e.age, 0.0);
        born.erase(it);
        break;
      }
      case BridgeEventKind::form_contact:
        ++formed;
        EXPECT_EQ(e.energy, 0.0);
        EXPECT_LE(e.gap, 0.0);
        EXPECT_EQ(e.age, 0.0);
        ASSERT_EQ(born.count(k), 0u) << "a bridge formed twice";
        born[k] = e.step;
        break;
      case BridgeEventKind::form_distance:
        ++formed;
        EXPECT_TRUE(distance);
        e_bf += e.energy;
        if (e.step == 0) {
          EXPECT_EQ(e.energy, 0.0);  // the initial pass: in the stored energy at the start
        }
        EXPECT_GT(e.gap, 0.0);
        ASSERT_EQ(born.count(k), 0u) << "a bridge formed twice";
        born[k] = e.step;
        break;
    }
  }
  EXPECT_EQ(formed, L.formed);
  EXPECT_EQ(ruptured, L.ruptured);
  EXPECT_GT(ruptured, 0) << "the test needs ruptures";
  // the same terms, summed in another order
  EXPECT_NEAR(e_bb, L.e_bb, 1e-12 * std::max(1.0, L.e_bb));
  EXPECT_NEAR(e_bf, L.e_bf, 1e-12 * std::max(1.0, std::fabs(L.e_bf)));
  if (distance) {
    EXPECT_NE(L.e_bf, 0.0);
  }
  // the live bridges are exactly those formed and not ruptured
  std::int64_t bridges = 0;
  for (std::uint8_t f : s.pairs().flags) bridges += (f & pairflag::bridge) ? 1 : 0;
  EXPECT_EQ(static_cast<std::int64_t>(born.size()), bridges);
  EXPECT_EQ(s.bridge_events().live(), born.size());
}

/// The gap of every rupture lies beyond its pair's S_max, within the last step's motion.
void expect_ruptures_beyond_s_max(const Simulation& s, const Log& log, std::int64_t step) {
  const auto smax = s_max_by_pair(s);
  for (const BridgeEvent& e : log.rows) {
    if (e.step != step || e.kind != BridgeEventKind::rupture) continue;
    const auto it =
        smax.find(BridgeEventLog::key(static_cast<std::int32_t>(e.id_i), static_cast<std::int32_t>(e.id_j)));
    ASSERT_NE(it, smax.end());
    EXPECT_GT(e.gap, it->second);
  }
}

std::vector<std::string> small_cell(const std::string& rule, const std::string& formation) {
  return {"shear_cell.lx=20",
          "shear_cell.ly=10",
          "protocol.period=100",
          "protocol.compress_max_time=40",
          "protocol.servo_max_cycles=1",
          "protocol.fixed_max_cycles=1",
          "protocol.measure_cycles=1",
          "material.slip_rule=" + rule,
          "capillary.formation=" + formation};
}

std::vector<std::string> small_box(const std::string& rule, const std::string& formation) {
  return {"scenario.type=lees_edwards",   "lees_edwards.n_particles=120",       "lees_edwards.window=0.05",
          "lees_edwards.shear_rate=2e-3", "lees_edwards.compress_max_time=100", "lees_edwards.measure_cycles=2",
          "material.slip_rule=" + rule,   "capillary.formation=" + formation};
}

/// A periodic wet gas with four fixed disks (walls of the particles scenario: bridges to
/// them are events with `wall` = 1).
std::vector<ParticleSpec> gas() {
  auto g = test::random_gas(11, 160, 16.0, 16.0, 0.8, 1.2, 0.3, 0.02);
  for (std::size_t k = 0; k < 4; ++k) {
    g[k].group = Group::fixed;
    g[k].vx = g[k].vy = g[k].omega = 0;
  }
  return g;
}

SimConfig gas_config(const std::string& rule, const std::string& formation) {
  return test::particles_config({"domain.periodic_x=true", "domain.periodic_y=true", "domain.xhi=16", "domain.yhi=16",
                                 "time.t_end=200", "material.slip_rule=" + rule, "capillary.formation=" + formation});
}

}  // namespace

TEST(BridgeEvents, OnByDefaultInTheShearCellAndLeesEdwardsOffForParticles) {
  EXPECT_TRUE(resolve(test::tree({})).events);
  EXPECT_TRUE(resolve(test::tree({"scenario.type=lees_edwards"})).events);
  EXPECT_FALSE(test::particles_config().events);
  EXPECT_TRUE(test::particles_config({"output.events=true"}).events);
  EXPECT_FALSE(resolve(test::tree({"output.events=false"})).events);
  // off: nothing is recorded
  SimConfig c = resolve(test::tree(small_cell("scaled", "contact")));
  c.events = false;
  Simulation s(c);
  Log log;
  log.take(s);
  run(s, log, 3000);
  EXPECT_TRUE(log.rows.empty());
  EXPECT_GT(s.ledger().formed, 0);
}

TEST(BridgeEvents, ShearCellEventsAddUpToTheLedgerForEverySlipRuleAndFormation) {
  for (const auto& rule : kSlipRules)
    for (const auto& formation : kFormations) {
      SCOPED_TRACE(rule + ", " + formation);
      Simulation s(resolve(test::tree(small_cell(rule, formation))));
      ASSERT_TRUE(s.config().events);
      Log log;
      log.take(s);
      run(s, log, 1000000);
      ASSERT_TRUE(s.finished());
      expect_matches_ledger(s, log);
      // walls take part in some (the cell's walls hold bridges), and the shear phases have some
      EXPECT_TRUE(std::any_of(log.rows.begin(), log.rows.end(), [](const BridgeEvent& e) { return e.wall == 1; }));
      EXPECT_TRUE(std::any_of(log.rows.begin(), log.rows.end(), [](const BridgeEvent& e) {
        return e.phase == Phase::measure && e.cycle > 0 && e.kind == BridgeEventKind::rupture;
      }));
    }
}

TEST(BridgeEvents, LeesEdwardsEventsAddUpToTheLedgerForEverySlipRuleAndFormation) {
  for (const auto& rule : kSlipRules)
    for (const auto& formation : kFormations) {
      SCOPED_TRACE(rule + ", " + formation);
      Simulation s(resolve(test::tree(small_box(rule, formation))));
      Log log;
      log.take(s);
      run(s, log, 1000000);
      ASSERT_TRUE(s.finished());
      expect_matches_ledger(s, log);
      // every point lies in the box across x (the sliding images folded in; its height
      // changes with the servo)
      const Domain& d = s.domain();
      for (const BridgeEvent& e : log.rows) EXPECT_TRUE(e.x >= d.xlo && e.x < d.xhi) << e.x;
    }
}

TEST(BridgeEvents, ParticlesScenarioEventsAddUpToTheLedgerForEverySlipRuleAndFormation) {
  for (const auto& rule : kSlipRules)
    for (const auto& formation : kFormations) {
      SCOPED_TRACE(rule + ", " + formation);
      SimConfig c = gas_config(rule, formation);
      c.events = true;
      Simulation s(c, gas());
      Log log;
      log.take(s);
      // the ruptures of each step against the pair's S_max, while its pair is still listed
      while (!s.finished()) {
        s.step();
        log.take(s);
        expect_ruptures_beyond_s_max(s, log, s.step_count());
      }
      expect_matches_ledger(s, log);
      EXPECT_TRUE(std::any_of(log.rows.begin(), log.rows.end(), [](const BridgeEvent& e) { return e.wall == 1; }));
      for (const BridgeEvent& e : log.rows) {
        EXPECT_TRUE(e.x >= 0.0 && e.x < 16.0 && e.y >= 0.0 && e.y < 16.0) << e.x << ", " << e.y;
        EXPECT_EQ(e.phase, Phase::free);
      }
    }
}

TEST(BridgeEvents, InitialPassFormationsAreEventsOfStepZero) {
  // two disks touching at the start: their bridge forms in the initial pass (ledger formed 1)
  SimConfig c = test::particles_config({"time.t_end=5", "output.events=true", "physics.gravity=false"});
  std::vector<ParticleSpec> two(2);
  two[0].x = 0;
  two[1].x = 0.999;
  two[0].vx = -0.5;
  two[1].vx = 0.5;
  Simulation s(c, two);
  Log log;
  log.take(s);
  ASSERT_EQ(log.rows.size(), 1u);
  EXPECT_EQ(log.rows[0].step, 0);
  EXPECT_EQ(log.rows[0].kind, BridgeEventKind::form_contact);
  EXPECT_NEAR(log.rows[0].gap, -0.001, 1e-12);
  EXPECT_NEAR(log.rows[0].x, 0.4995, 1e-12);  // the contact point
  EXPECT_EQ(s.ledger().formed, 1);
  run(s, log, 1000000);
  // they fly apart: the bridge ruptures once, at S > S_max, after its whole life
  expect_matches_ledger(s, log);
  ASSERT_EQ(log.rows.size(), 2u);
  const BridgeEvent& r = log.rows[1];
  EXPECT_EQ(r.kind, BridgeEventKind::rupture);
  const double smax = capillary::s_max(1.0, c.law.bridge);
  EXPECT_GT(r.gap, smax);
  EXPECT_LT(r.gap, smax + 1.0 * c.dt);  // it moves apart at less than 1 d̄/τc
  EXPECT_EQ(r.energy, capillary::energy(smax, 1.0, c.law.bridge));
  EXPECT_EQ(r.age, r.t);
}

TEST(BridgeEvents, BirthsSurviveACheckpointAndANewRunStartsTheirAge) {
  const SimConfig c = resolve(test::tree(small_cell("scaled", "contact")));
  const std::string base = test::temp_dir("bridge_events_ck");
  // the reference, uninterrupted
  Simulation ref(c);
  Log ref_log;
  ref_log.take(ref);
  run(ref, ref_log, 9000);
  // stopped at 4500 (bridges alive), written, loaded into a fresh Simulation, continued
  Log log;
  {
    Simulation first(c);
    log.take(first);
    run(first, log, 4500);
    ASSERT_GT(first.bridge_events().live(), 0u);
    write_checkpoint(base + "/ck.bin", first, RunnerState{});
  }
  Simulation resumed(c);
  RunnerState rs;
  load_checkpoint(base + "/ck.bin", resumed, rs);
  EXPECT_TRUE(resumed.bridge_events().fresh().empty());  // the built pack's initial events are not the run's
  run(resumed, log, 9000);
  ASSERT_EQ(log.rows.size(), ref_log.rows.size());
  for (std::size_t k = 0; k < log.rows.size(); ++k) {
    EXPECT_EQ(log.rows[k].step, ref_log.rows[k].step);
    EXPECT_EQ(log.rows[k].id_i, ref_log.rows[k].id_i);
    EXPECT_EQ(log.rows[k].age, ref_log.rows[k].age);
    EXPECT_EQ(log.rows[k].energy, ref_log.rows[k].energy);
  }
  expect_matches_ledger(resumed, log);
  // a new run from that state (--from): its bridges' ages count from its step 0
  Simulation from(c);
  load_checkpoint_as_new_run(base + "/ck.bin", from);
  ASSERT_EQ(from.start_as_new_run(), "");
  const std::size_t alive = from.bridge_events().live();
  EXPECT_GT(alive, 0u);
  Log flog;
  flog.take(from);
  run(from, flog, 3000);
  for (const BridgeEvent& e : flog.rows)
    if (e.kind == BridgeEventKind::rupture) {
      EXPECT_LE(e.age, e.t);
    }
  if (!::testing::Test::HasFailure()) fs::remove_all(base);
}

TEST(BridgeEvents, CountEstimateIsOneEcPerNetDecreaseOfTheBridgeCount) {
  // monodisperse box (every pair's E_c(S_max) the reference one), a sample every step
  const SimConfig c = resolve(
      test::tree({"scenario.type=lees_edwards", "lees_edwards.n_particles=120", "lees_edwards.d_min=1",
                  "lees_edwards.d_max=1", "lees_edwards.window=0.05", "lees_edwards.shear_rate=4e-3",
                  "lees_edwards.compress_max_time=100", "lees_edwards.measure_cycles=3", "analysis.sample_every=1"}));
  const double ec = capillary::energy(capillary::s_max(1.0, c.law.bridge), 1.0, c.law.bridge);
  Simulation s(c);
  double drops = 0, e_bb = 0;
  bool both = false;
  int cycles = 0;
  double sum_count = 0, sum_bb = 0;
  while (!s.finished()) {
    const StepEvents ev = s.step();
    const StepTotals& t = s.last_totals();
    if (s.cycle() == 0) continue;  // before the first cycle
    drops += static_cast<double>(std::max<std::int64_t>(0, t.ruptured - t.formed));
    e_bb += t.e_bb;
    both = both || (t.ruptured > 0 && t.formed > 0);
    if (ev.cycle_ended) {
      ++cycles;
      EXPECT_NEAR(ev.cycle_row.e_bb_count, ec * drops, 1e-12);
      EXPECT_NEAR(ev.cycle_row.e_bb, e_bb, 1e-12);
      EXPECT_LE(ev.cycle_row.e_bb_count, ev.cycle_row.e_bb + 1e-12);
      sum_count += ev.cycle_row.e_bb_count;
      sum_bb += ev.cycle_row.e_bb;
      drops = e_bb = 0;
    }
  }
  ASSERT_GE(cycles, 3);
  EXPECT_GT(sum_bb, 0.0);
  if (!both) {
    EXPECT_NEAR(sum_count, sum_bb, 1e-12);
  }
  // dry: no bridges, no estimate
  SimConfig dry =
      resolve(test::tree({"scenario.type=lees_edwards", "lees_edwards.n_particles=60", "lees_edwards.window=0.05",
                          "lees_edwards.shear_rate=4e-3", "lees_edwards.compress_max_time=50",
                          "lees_edwards.measure_cycles=1", "capillary.enabled=false"}));
  Simulation d(dry);
  while (!d.finished()) {
    const StepEvents ev = d.step();
    if (ev.cycle_ended) {
      EXPECT_EQ(ev.cycle_row.e_bb_count, 0.0);
    }
  }
}

}  // namespace wetdem

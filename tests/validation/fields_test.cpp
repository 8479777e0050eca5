// Fields beyond the height profiles (docs/dissipation.md "Fields"): the loss profiles per α
// bin (profiles.alpha, profiles_alpha.csv), the x × y maps (profiles.map, maps/*.vti) and the
// windows of a scenario without cycles (profiles.every).
//
// Why: a field is only worth reading if it is the ledger redistributed: each map summed over
// its cells, each α bin's profile over its height bins, and each window's profile over its
// bins must be the total the ledger booked for that cycle, α bin or window (cycles.csv,
// alpha_bins.csv, the ledger's increments) to 1e-9 relative — under every slip rule and both
// formation modes (whose losses are booked by different terms of the pass), in the shear
// cell, the Lees–Edwards box (periodic in x and y: the kernel wraps) and the particles
// scenario.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "diag/coarse_kernel.hpp"
#include "support/test_support.hpp"

using namespace wetdem;

namespace {

const char* const kSlipRules[] = {"scaled", "luding", "untruncated"};
const char* const kFormations[] = {"contact", "distance"};

/// |got − want| ≤ 1e-9 |want| (a zero total has only zero deposits: exactly 0).
void expect_close(double got, double want, const std::string& what) {
  EXPECT_LE(std::fabs(got - want), 1e-9 * std::fabs(want)) << what << ": Σ " << got << ", total " << want;
}

double sum(const std::vector<double>& v) {
  double s = 0;
  for (double x : v) s += x;
  return s;
}

struct Totals {
  double damp_n = 0, damp_t = 0, slip = 0, e_bb = 0, ruptured = 0;
};

/// The map of `ev` against the totals, channel by channel; returns Σ |loss| of the map (the
/// tangential terms of luding and untruncated can be negative).
double expect_map_sums(const StepEvents& ev, const Totals& t, const std::string& tag) {
  EXPECT_TRUE(ev.map_ready) << tag;
  const ProfileMap& m = ev.profile_map;
  EXPECT_GE(m.nx, 1);
  EXPECT_EQ(m.e_damp_n.size(), static_cast<std::size_t>(m.nx * m.ny));
  expect_close(sum(m.e_damp_n), t.damp_n, tag + " map e_damp_n");
  expect_close(sum(m.e_damp_t), t.damp_t, tag + " map e_damp_t");
  expect_close(sum(m.e_slip), t.slip, tag + " map e_slip");
  expect_close(sum(m.e_bb), t.e_bb, tag + " map e_bb");
  expect_close(sum(m.n_ruptured), t.ruptured, tag + " map n_ruptured");
  return std::fabs(sum(m.e_damp_n)) + std::fabs(sum(m.e_damp_t)) + std::fabs(sum(m.e_slip));
}

/// profile_rows of `ev` against the totals.
void expect_profile_sums(const StepEvents& ev, const Totals& t, const std::string& tag) {
  Totals s;
  for (const ProfileRow& r : ev.profile_rows) {
    s.damp_n += r.e_damp_n;
    s.damp_t += r.e_damp_t;
    s.slip += r.e_slip;
    s.e_bb += r.e_bb;
    s.ruptured += r.n_ruptured;
  }
  expect_close(s.damp_n, t.damp_n, tag + " profile e_damp_n");
  expect_close(s.damp_t, t.damp_t, tag + " profile e_damp_t");
  expect_close(s.slip, t.slip, tag + " profile e_slip");
  expect_close(s.e_bb, t.e_bb, tag + " profile e_bb");
  expect_close(s.ruptured, t.ruptured, tag + " profile n_ruptured");
}

/// Σ of the cell array `name` of a .vti text (NaN: not there).
double vti_sum(const std::string& vti, const std::string& name) {
  const std::size_t at = vti.find("Name=\"" + name + "\"");
  if (at == std::string::npos) return std::nan("");
  const std::size_t a = vti.find('>', at) + 1, b = vti.find('<', a);
  std::istringstream in(vti.substr(a, b - a));
  double s = 0, v = 0;
  while (in >> v) s += v;
  return s;
}

Totals totals_of(const CycleRow& r) {
  return {r.e_damp_n, r.e_damp_t, r.e_slip, r.e_bb, static_cast<double>(r.n_ruptured)};
}

/// Step to the end of the first cycle; its events.
StepEvents first_cycle(Simulation& sim) {
  for (std::int64_t k = 0; k < 10000000 && !sim.finished(); ++k) {
    StepEvents ev = sim.step();
    if (ev.cycle_ended) return ev;
  }
  ADD_FAILURE() << "no cycle ended";
  return {};
}

/// The α-bin rows of `ev` summed over the height bins against alpha_bins' rows, and all
/// of them against the cycle.
void expect_alpha_sums(const StepEvents& ev, const std::string& tag) {
  std::map<std::pair<std::string, std::int64_t>, Totals> by;  // (branch, α bin) -> Σ over height bins
  Totals all;
  for (const ProfileAlphaRow& r : ev.profile_alpha_rows) {
    Totals& t = by[{r.branch, r.alpha_bin}];
    for (Totals* x : {&t, &all}) {
      x->damp_n += r.e_damp_n;
      x->damp_t += r.e_damp_t;
      x->slip += r.e_slip;
      x->e_bb += r.e_bb;
      x->ruptured += r.n_ruptured;
    }
  }
  int compared = 0;
  for (const BinRow& b : ev.bin_rows) {
    if (b.branch == "all") continue;
    const auto it = by.find({b.branch, b.bin});
    ASSERT_NE(it, by.end()) << tag << " " << b.branch << " " << b.bin;
    const Totals& t = it->second;
    const std::string where = tag + " " + b.branch + " α bin " + std::to_string(b.bin);
    expect_close(t.e_bb, b.e_bb, where + " e_bb");
    expect_close(t.ruptured, static_cast<double>(b.n_ruptured), where + " n_ruptured");
    expect_close(t.damp_n + t.damp_t + t.slip, b.e_l_direct, where + " e_l_direct");
    ++compared;
  }
  EXPECT_EQ(compared, static_cast<int>(by.size())) << tag;
  const Totals c = totals_of(ev.cycle_row);
  expect_close(all.damp_n, c.damp_n, tag + " α e_damp_n");
  expect_close(all.damp_t, c.damp_t, tag + " α e_damp_t");
  expect_close(all.slip, c.slip, tag + " α e_slip");
  expect_close(all.e_bb, c.e_bb, tag + " α e_bb");
  expect_close(all.ruptured, c.ruptured, tag + " α n_ruptured");
}

}  // namespace

TEST(Fields, PeriodicKernelWrapsAndTheMapWeightsSumToOne) {
  // a deposit near the edge of a periodic axis reaches the bins at the other end; the
  // product of the x and y weights (a map cell's) sums to one
  for (const auto kernel : {ProfileKernel::gaussian, ProfileKernel::box}) {
    const CoarseKernel k(kernel, 0.6);
    const KernelAxis x{-5.0, 12.0, 24, true}, y{0.0, 8.0, 16, false};
    std::vector<BinWeight> wx, wy;
    k.weights(x, -4.9, wx);  // 0.1 from the lower edge
    bool first = false, last = false;
    for (const auto& [b, w] : wx) {
      first = first || b == 0;
      last = last || b == 23;
    }
    EXPECT_TRUE(first && last) << "the kernel did not wrap";
    k.weights(x, 7.05, wx);  // beyond the upper edge: its image 0.05 above the lower edge
    for (const auto& [b, w] : wx) EXPECT_TRUE(b <= 4 || b >= 19) << b;  // within 1.8 + a bin
    for (double v : {-4.9, 0.33, 6.99}) {
      k.weights(x, v, wx);
      k.weights(y, 7.9, wy);  // the open axis gives back what its edge cuts off
      double s = 0;
      for (const auto& [bx, a] : wx)
        for (const auto& [by, b] : wy) s += a * b;
      EXPECT_NEAR(s, 1.0, 1e-14);
    }
  }
}

TEST(Fields, ShearCellAlphaProfilesAndMapsSumToTheLedgerForEverySlipRuleAndFormation) {
  double ruptures = 0;
  for (const char* slip : kSlipRules)
    for (const char* form : kFormations) {
      const std::string tag = std::string(slip) + "/" + form;
      SCOPED_TRACE(tag);
      Simulation sim(
          resolve(test::tree({"output.profiles=true", "profiles.alpha=true", "profiles.map=true", "protocol.period=60",
                              "protocol.compress_max_time=60", std::string("material.slip_rule=") + slip,
                              std::string("capillary.formation=") + form})));
      const StepEvents ev = first_cycle(sim);
      ASSERT_TRUE(ev.cycle_ended);
      const Totals c = totals_of(ev.cycle_row);
      EXPECT_GT(expect_map_sums(ev, c, tag), 0.0);  // the check compared losses, not zeros
      expect_profile_sums(ev, c, tag);
      expect_alpha_sums(ev, tag);
      EXPECT_EQ(ev.profile_alpha_rows.size(), static_cast<std::size_t>(2 * 9 * 24));
      ruptures += c.ruptured;
    }
  EXPECT_GT(ruptures, 0.0);  // the rupture fields were tested on ruptures
}

TEST(Fields, LeesEdwardsMapsSumToTheCycleForEverySlipRuleAndFormation) {
  for (const char* slip : kSlipRules)
    for (const char* form : kFormations) {
      const std::string tag = std::string(slip) + "/" + form;
      SCOPED_TRACE(tag);
      Simulation sim(resolve(test::tree(
          {"scenario.type=lees_edwards", "lees_edwards.n_particles=100", "lees_edwards.window=0.05",
           "lees_edwards.compress_max_time=100", "lees_edwards.settle_cycles=1", "lees_edwards.shear_rate=2e-3",
           "output.profiles=true", "profiles.map=true", "profiles.map_bins_x=7",
           std::string("material.slip_rule=") + slip, std::string("capillary.formation=") + form})));
      const StepEvents ev = first_cycle(sim);
      ASSERT_TRUE(ev.cycle_ended);
      EXPECT_EQ(ev.profile_map.nx, 7);
      EXPECT_EQ(ev.profile_map.x0, sim.domain().xlo);  // the periodic box
      const Totals c = totals_of(ev.cycle_row);
      EXPECT_GT(expect_map_sums(ev, c, tag), 0.0);
      expect_profile_sums(ev, c, tag);
      EXPECT_TRUE(ev.profile_alpha_rows.empty());
    }
}

TEST(Fields, ParticlesWindowsSumToTheLedgerIncrementsForEverySlipRuleAndFormation) {
  // a wet periodic gas: bridges form (at contact or within the formation distance) and
  // rupture; each window of 40 steps against the ledger's increments over it
  const auto specs = test::random_gas(5, 120, 14.0, 14.0, 0.8, 1.2, 0.3, 0.02);
  double ruptures = 0;
  for (const char* slip : kSlipRules)
    for (const char* form : kFormations) {
      const std::string tag = std::string(slip) + "/" + form;
      SCOPED_TRACE(tag);
      Simulation sim(test::particles_config(
                         {"domain.periodic_x=true", "domain.periodic_y=true", "domain.xhi=14", "domain.yhi=14",
                          "time.t_end=100", "capillary.enabled=true", "output.every=20", "output.profiles=true",
                          "profiles.every=40", "profiles.sample_every=20", "profiles.map=true",
                          std::string("material.slip_rule=") + slip, std::string("capillary.formation=") + form}),
                     specs);
      Ledger before = sim.ledger();
      int windows = 0;
      double loss = 0;
      while (windows < 6 && !sim.finished()) {
        const StepEvents ev = sim.step();
        if (!ev.window_ended) continue;
        ++windows;
        EXPECT_EQ(sim.step_count() % 40, 0);
        ASSERT_FALSE(ev.profile_rows.empty());
        EXPECT_EQ(ev.profile_rows.front().cycle, sim.step_count() / 40);
        const Ledger& now = sim.ledger();
        const Totals t{now.damp_n - before.damp_n, now.damp_t - before.damp_t, now.slip - before.slip,
                       now.e_bb - before.e_bb, static_cast<double>(now.ruptured - before.ruptured)};
        expect_profile_sums(ev, t, tag + " window " + std::to_string(windows));
        loss += expect_map_sums(ev, t, tag + " window " + std::to_string(windows));
        EXPECT_GT(ev.profile_rows.front().n_samples, 0);
        ruptures += t.ruptured;
        before = now;
      }
      EXPECT_EQ(windows, 6);
      EXPECT_GT(loss, 0.0);
    }
  EXPECT_GT(ruptures, 0.0);
}

TEST(Fields, ParticlesWindowFilesMatchTheTimeseriesAndMapsSumToThem) {
  // the files: profiles.csv's windows against timeseries.csv's increments, each map
  // (maps/window_NNNNNN.vti, listed by maps.pvd) summed against the same
  const std::string dir = test::temp_dir("fields_windows");
  std::string csv = "x,y,vx,vy,omega,d,group\n";
  for (int k = 0; k < 10; ++k) csv += std::to_string(k + 0.5) + ",0,0,0,0,1,fixed\n";
  for (int row = 1; row <= 4; ++row)
    for (int k = 0; k < 10; ++k)
      csv += std::to_string(k + 0.5 + (row % 2 ? 0.25 : -0.25)) + "," + std::to_string(row * 0.97) + "," +
             std::to_string(0.01 * std::sin(k + row)) + ",0,0," + std::to_string(0.94 + 0.005 * ((k * 7 + row) % 10)) +
             ",system\n";
  for (int k = 0; k < 10; ++k) csv += std::to_string(k + 0.5) + ",4.9,0.05,-0.004,0,1,driven\n";
  {
    std::FILE* f = std::fopen((dir + "/cell.csv").c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs(csv.c_str(), f);
    std::fclose(f);
  }
  std::string log;
  ASSERT_EQ(test::run_cli("run -q --out " + dir + "/o --set scenario.type=particles --set particles.file=" + dir +
                              "/cell.csv --set domain.periodic_x=true --set domain.xhi=10 --set time.t_end=24 "
                              "--set output.every=100 --set output.profiles=true --set profiles.every=200 "
                              "--set profiles.map=true",
                          &log),
            0)
      << log;
  const std::string o = dir + "/o";
  const test::Csv ts = test::read_csv(o + "/timeseries.csv"), prof = test::read_csv(o + "/profiles.csv");
  std::map<std::string, std::size_t> row_of_step;
  for (std::size_t r = 0; r < ts.rows.size(); ++r) row_of_step[ts.str(r, "step")] = r;
  const char* const ch[] = {"e_damp_n", "e_damp_t", "e_slip", "e_bb", "n_ruptured"};
  std::map<long, std::map<std::string, double>> by;
  for (std::size_t r = 0; r < prof.rows.size(); ++r)
    for (const char* c : ch) by[std::stol(prof.str(r, "cycle"))][c] += prof.num(r, c);
  ASSERT_EQ(by.size(), 6u);  // 1200 steps of t_end = 24 at dt 0.02: six windows of 200
  const std::string pvd = test::read_text(o + "/maps.pvd");
  for (const auto& [w, sums] : by) {
    SCOPED_TRACE("window " + std::to_string(w));
    const std::size_t a = row_of_step.at(std::to_string((w - 1) * 200)), b = row_of_step.at(std::to_string(w * 200));
    char name[32];
    std::snprintf(name, sizeof name, "maps/window_%06ld.vti", w);
    EXPECT_NE(pvd.find(name), std::string::npos) << name;
    const std::string vti = test::read_text(o + "/" + name);
    for (const char* c : ch) {
      const double inc = ts.num(b, c) - ts.num(a, c);
      // the timeseries' cumulative columns lose digits to the earlier windows: 1e-9 of the total so far
      EXPECT_LE(std::fabs(sums.at(c) - inc), 1e-9 * std::fabs(ts.num(b, c))) << c;
      const double s = vti_sum(vti, c);
      EXPECT_LE(std::fabs(s - sums.at(c)), 1e-9 * std::fabs(sums.at(c))) << c << " map";
    }
  }
  EXPECT_GT(by.at(6).at("e_damp_n"), 0.0);
  if (!::testing::Test::HasFailure()) std::filesystem::remove_all(dir);
}

TEST(Fields, KeysWithoutAMeaningInTheScenarioExit2NamingThem) {
  const std::string dir = test::temp_dir("fields_refuse");
  struct Case {
    std::string sets, key;
  };
  const std::string le = "--set scenario.type=lees_edwards --set lees_edwards.n_particles=60 ";
  const std::string gas = dir + "/gas.csv";
  {
    std::FILE* f = std::fopen(gas.c_str(), "w");
    ASSERT_NE(f, nullptr);
    std::fputs("x,y,vx,vy,omega,d,group\n1,1,0,0,0,1,system\n3,1,0,0,0,1,system\n", f);
    std::fclose(f);
  }
  const std::string part = "--set scenario.type=particles --set particles.file=" + gas + " --set time.t_end=1 ";
  const Case cases[] = {
      {le + "--set output.profiles=true --set profiles.alpha=true", "profiles.alpha = true"},
      {part + "--set output.profiles=true --set profiles.every=10 --set profiles.alpha=true", "profiles.alpha = true"},
      {part + "--set output.profiles=true", "profiles.every = 0"},
      {"--set output.profiles=true --set profiles.every=100", "profiles.every = 100"},
      {"--set profiles.map=true", "profiles.map = true"},
      {"--set profiles.alpha=true", "needs output.profiles = true"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.sets);
    std::string log;
    EXPECT_EQ(test::run_cli("run -q --out " + dir + "/o " + c.sets, &log), 2) << log;
    EXPECT_NE(log.find(c.key), std::string::npos) << log;
    EXPECT_FALSE(std::filesystem::exists(dir + "/o/profiles_alpha.csv.partial"));
  }
  if (!::testing::Test::HasFailure()) std::filesystem::remove_all(dir);
}

// The energy budget of shear runs (paper §II C, docs/model.md §5): closure of the discrete
// budget per cycle and over a run, its improvement with dt, dry runs without bridges,
// formations and ruptures that balance, and α bins that add up to the cycle totals.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>

#include "support/test_support.hpp"

using namespace wetdem;

namespace {

struct RunOut {
  std::string dir;
  test::Csv cycles, bins, ts;
};

RunOut run(const std::string& tag, const std::string& args) {
  RunOut r;
  r.dir = test::temp_dir(tag);
  std::string log;
  const int rc = test::run_cli("run --out " + r.dir + " -q " + args, &log);
  EXPECT_EQ(rc, 0) << log;
  r.cycles = test::read_csv(r.dir + "/cycles.csv");
  r.bins = test::read_csv(r.dir + "/alpha_bins.csv");
  r.ts = test::read_csv(r.dir + "/timeseries.csv");
  return r;
}

double rel_residual_max(const test::Csv& c) {
  double m = 0;
  for (std::size_t k = 0; k < c.rows.size(); ++k) m = std::max(m, std::fabs(c.num(k, "residual")) / c.num(k, "e_w"));
  return m;
}

// the last timeseries row is the end of the run: cumulative budget of the whole run
double rel_residual_run(const test::Csv& ts) {
  const std::size_t k = ts.rows.size() - 1;
  return std::fabs(ts.num(k, "residual")) / ts.num(k, "e_w");
}

class DefaultRuns : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    wet_ = new RunOut(run("budget_wet", ""));
    dry_ = new RunOut(run("budget_dry", "--set capillary.enabled=false"));
  }
  static void TearDownTestSuite() {
    delete wet_;
    delete dry_;
  }
  static RunOut* wet_;
  static RunOut* dry_;
};
RunOut* DefaultRuns::wet_ = nullptr;
RunOut* DefaultRuns::dry_ = nullptr;

}  // namespace

TEST_F(DefaultRuns, BudgetClosesEveryCycleAndOverTheRun) {
  for (const RunOut* r : {wet_, dry_}) {
    const auto& c = r->cycles;
    ASSERT_GE(c.rows.size(), 5u);
    for (std::size_t k = 0; k < c.rows.size(); ++k) {
      const double ew = c.num(k, "e_w");
      EXPECT_GT(ew, 0.0);
      EXPECT_LE(std::fabs(c.num(k, "residual")), 1e-3 * ew) << r->dir << " cycle " << c.str(k, "cycle");
      // the paper's E_l from the balance, exactly as written in the file
      const double bal = ew - c.num(k, "de_kin") - c.num(k, "de_el") - c.num(k, "de_cap") - c.num(k, "e_bb");
      EXPECT_NEAR(c.num(k, "e_l_balance"), bal, 1e-12 * ew);
      EXPECT_NEAR(c.num(k, "e_l_direct"), c.num(k, "e_damp_n") + c.num(k, "e_damp_t") + c.num(k, "e_slip"), 1e-12 * ew);
      EXPECT_NEAR(c.num(k, "e_diss"), c.num(k, "e_l_balance") + c.num(k, "e_bb"), 1e-12 * ew);
      EXPECT_NEAR(c.num(k, "de_el"), c.num(k, "de_el_n") + c.num(k, "de_el_t"), 1e-12 * ew);
      EXPECT_GE(c.num(k, "e_damp_n"), 0.0);
      EXPECT_GE(c.num(k, "e_damp_t"), 0.0);
      EXPECT_GE(c.num(k, "e_slip"), 0.0);
      EXPECT_TRUE(std::isfinite(c.num(k, "d2min_mean")));
    }
    std::printf("%s: max |residual|/e_w over cycles %.3e, over the run %.3e\n", r->dir.c_str(), rel_residual_max(c),
                rel_residual_run(r->ts));
    EXPECT_LE(rel_residual_run(r->ts), 1e-3);
  }
}

TEST_F(DefaultRuns, DryRunHasNoBridgesAndWetBridgesBalance) {
  const auto& d = dry_->ts;
  for (std::size_t k = 0; k < d.rows.size(); ++k) {
    EXPECT_EQ(d.num(k, "e_bb"), 0.0);
    EXPECT_EQ(d.num(k, "e_cap"), 0.0);
    EXPECT_EQ(d.num(k, "e_cap_overlap"), 0.0);
    EXPECT_EQ(d.num(k, "n_bridges"), 0.0);
    EXPECT_EQ(d.num(k, "n_formed"), 0.0);
  }
  for (std::size_t k = 0; k < dry_->cycles.rows.size(); ++k) {
    EXPECT_EQ(dry_->cycles.num(k, "e_bb"), 0.0);
    EXPECT_EQ(dry_->cycles.num(k, "de_cap"), 0.0);
    EXPECT_EQ(dry_->cycles.num(k, "mean_bridges"), 0.0);
  }
  const auto& w = wet_->ts;
  double ruptures = 0;
  for (std::size_t k = 0; k < w.rows.size(); ++k) {
    EXPECT_EQ(w.num(k, "n_formed") - w.num(k, "n_ruptured"), w.num(k, "n_bridges")) << "row " << k;
    ruptures = w.num(k, "n_ruptured");
  }
  EXPECT_GT(ruptures, 50.0);
  // e_bb of the run is the sum of E_c(S_max) over ruptures: between the smallest and the
  // largest pair's rupture energy times the count
  const std::size_t last = w.rows.size() - 1;
  EXPECT_GT(w.num(last, "e_bb"), 0.0);
}

TEST_F(DefaultRuns, AlphaBinsAddUpToCycleTotals) {
  for (const RunOut* r : {wet_, dry_}) {
    const auto& b = r->bins;
    std::map<std::string, std::map<std::string, double>> ebb, nrup, ew;
    for (std::size_t k = 0; k < b.rows.size(); ++k) {
      const std::string cyc = b.str(k, "cycle"), br = b.str(k, "branch");
      ebb[cyc][br] += b.num(k, "e_bb");
      nrup[cyc][br] += b.num(k, "n_ruptured");
      ew[cyc][br] += b.num(k, "e_w");
    }
    const auto& c = r->cycles;
    ASSERT_EQ(ebb.size(), c.rows.size());
    for (std::size_t k = 0; k < c.rows.size(); ++k) {
      const std::string cyc = c.str(k, "cycle");
      const double scale = std::max(1e-300, c.num(k, "e_bb"));
      EXPECT_NEAR(ebb[cyc]["up"] + ebb[cyc]["down"], c.num(k, "e_bb"), 1e-12 * scale);
      EXPECT_NEAR(ebb[cyc]["all"], c.num(k, "e_bb"), 1e-12 * scale);
      EXPECT_EQ(nrup[cyc]["up"] + nrup[cyc]["down"], c.num(k, "n_ruptured"));
      EXPECT_EQ(nrup[cyc]["all"], c.num(k, "n_ruptured"));
      EXPECT_NEAR(ew[cyc]["up"] + ew[cyc]["down"], c.num(k, "e_w"), 1e-10 * c.num(k, "e_w"));
    }
  }
  // 9 bins × 3 branches per cycle, covering [−4°, 4°]
  const auto& b = wet_->bins;
  EXPECT_EQ(b.rows.size(), 27u * wet_->cycles.rows.size());
  EXPECT_DOUBLE_EQ(b.num(0, "alpha_lo"), -4.0);
  EXPECT_NEAR(b.num(26, "alpha_hi"), 4.0, 1e-12);
}

TEST(BudgetConvergence, ClosureImprovesAsDtIsReduced) {
  // a short protocol (compression, one servo cycle, one measured cycle of T = 400)
  for (bool wet : {true, false}) {
    double cyc[3], whole[3];
    const double dts[3] = {0.02, 0.01, 0.005};
    for (int k = 0; k < 3; ++k) {
      const RunOut r = run(fmt::format("budget_dt{}_{}", k, wet),
                           fmt::format("--set time.dt={} --set protocol.period=400 --set protocol.servo_max_cycles=1 "
                                       "--set protocol.fixed_max_cycles=0 --set protocol.fixed_min_cycles=0 "
                                       "--set protocol.measure_cycles=1 --set capillary.enabled={}",
                                       dts[k], wet));
      cyc[k] = rel_residual_max(r.cycles);
      whole[k] = rel_residual_run(r.ts);
    }
    std::printf(
        "%s: max |residual|/e_w per cycle: dt 0.02 -> %.3e, 0.01 -> %.3e, 0.005 -> %.3e; "
        "whole run (incl. compression): %.3e, %.3e, %.3e\n",
        wet ? "wet" : "dry", cyc[0], cyc[1], cyc[2], whole[0], whole[1], whole[2]);
    EXPECT_LT(cyc[0], 1e-3);
    EXPECT_LT(cyc[2], cyc[0]);
    EXPECT_LT(whole[1], whole[0]);
    EXPECT_LT(whole[2], whole[1]);
  }
}

// Every reading of the model (docs/model.md §2.3, §2.4, §3.3) keeps the direct ledger
// closed: with bridges formed at a distance the energy they bring is the channel e_bf, and
// the paper's balance without it (e_l_paper) differs from e_l_balance by exactly e_bf.
TEST(BudgetReadings, EveryReadingClosesTheDirectLedger) {
  const std::string shortp =
      "--set protocol.period=1000 --set protocol.servo_min_cycles=1 --set protocol.servo_max_cycles=1 "
      "--set protocol.fixed_min_cycles=1 --set protocol.fixed_max_cycles=1 --set protocol.measure_cycles=2 ";
  struct Reading {
    const char* tag;
    const char* sets;
    bool distance;
  };
  for (const Reading& rd :
       {Reading{"distance", "--set capillary.formation=distance", true},
        Reading{"distance_net", "--set capillary.formation=distance --set material.friction_normal=net", true},
        Reading{"untruncated", "--set material.slip_rule=untruncated", false},
        Reading{"untruncated_dry", "--set material.slip_rule=untruncated --set capillary.enabled=false", false}}) {
    const RunOut r = run(std::string("budget_") + rd.tag, shortp + rd.sets);
    const auto& c = r.cycles;
    ASSERT_GE(c.rows.size(), 4u) << rd.tag;
    double ebf = 0;
    for (std::size_t k = 0; k < c.rows.size(); ++k) {
      const double ew = c.num(k, "e_w");
      EXPECT_GT(ew, 0.0);
      EXPECT_LE(std::fabs(c.num(k, "residual")), 1e-3 * ew) << rd.tag << " cycle " << c.str(k, "cycle");
      EXPECT_NEAR(c.num(k, "e_l_paper"), c.num(k, "e_l_balance") - c.num(k, "e_bf"), 1e-12 * ew);
      EXPECT_GE(c.num(k, "e_damp_n"), 0.0);
      EXPECT_GE(c.num(k, "e_damp_t"), 0.0);
      ebf += c.num(k, "e_bf");
    }
    if (rd.distance) {
      EXPECT_GT(ebf, 0.0) << rd.tag;
    } else {
      EXPECT_EQ(ebf, 0.0) << rd.tag;
    }
    std::printf("%s: max |residual|/e_w over cycles %.3e, over the run %.3e\n", rd.tag, rel_residual_max(c),
                rel_residual_run(r.ts));
    EXPECT_LE(rel_residual_run(r.ts), 1e-3);
  }
}

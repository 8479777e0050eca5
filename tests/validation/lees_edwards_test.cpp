// Lees–Edwards simple shear (scenario.type = "lees_edwards", docs/experiments/lees_edwards.md):
// the shifted minimum image, the pair list across the sliding boundary, and short runs whose
// ledger closes per strain window with the boundary work equal to the stress power.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numeric>

#include "neighbor/pair_list.hpp"
#include "support/test_support.hpp"

using namespace wetdem;

namespace {

Domain le_box(double shift, double vx) {
  Domain d;
  d.periodic_x = d.periodic_y = d.lees_edwards = true;
  d.xlo = 0;
  d.xhi = 10;
  d.ylo = 0;
  d.yhi = 8;
  d.le_shift = shift;
  d.le_vx = vx;
  return d;
}

struct LeRun {
  std::string dir;
  test::Csv cycles, ts;
  double box_lx = 0;
};

LeRun le_run(const std::string& tag, const std::string& sets) {
  LeRun r;
  r.dir = test::temp_dir(tag);
  std::string log;
  const int rc = test::run_cli("run -q --out " + r.dir +
                                   " --set scenario.type=lees_edwards --set lees_edwards.n_particles=200 "
                                   "--set lees_edwards.compress_max_time=1000 --set output.every=100 " +
                                   sets,
                               &log);
  EXPECT_EQ(rc, 0) << log;
  r.cycles = test::read_csv(r.dir + "/cycles.csv");
  r.ts = test::read_csv(r.dir + "/timeseries.csv");
  const std::string js = test::read_text(r.dir + "/summary.json");
  const auto at = js.find("\"box_lx\"");
  if (at != std::string::npos) r.box_lx = std::stod(js.substr(js.find(':', at) + 1));
  return r;
}

}  // namespace

TEST(LeesEdwards, MinimumImageAcrossTheShiftedBoundary) {
  // j near the bottom, i near the top: the image of j one box up is at x + 3
  const Domain d = le_box(3.0, 0.05);
  double dx = 7.0 - 4.1, dy = 7.8 - 0.1;
  d.min_image(dx, dy);
  EXPECT_NEAR(dx, -0.1, 1e-12);
  EXPECT_NEAR(dy, -0.3, 1e-12);
  // the relative velocity of i and that image: j's image moves at +le_vx
  double ex = 7.0 - 4.1, ey = 7.8 - 0.1, dvx = 0.0, dvy = 0.0, k = 0.0;
  lees_edwards_image(ex, ey, dvx, dvy, k, d.lx(), d.ly(), d.le_shift, d.le_vx, d.le_vy);
  EXPECT_EQ(k, 1.0);
  EXPECT_NEAR(dvx, -0.05, 1e-15);
  // the other way round (i below, j above): k = −1, the shift enters with the other sign
  double fx = 4.1 - 7.0, fy = 0.1 - 7.8;
  d.min_image(fx, fy);
  EXPECT_NEAR(fx, 0.1, 1e-12);
  EXPECT_NEAR(fy, 0.3, 1e-12);
  // without the shift the two are far apart in x
  Domain plain = d;
  plain.lees_edwards = false;
  double gx = 7.0 - 4.1, gy = 7.8 - 0.1;
  plain.min_image(gx, gy);
  EXPECT_NEAR(std::fabs(gx), 2.9, 1e-12);
}

TEST(LeesEdwards, ThePairListFindsPairsAcrossTheSlidingBoundary) {
  // a 20 × 16 box of cells; two disks touching only through the shifted image
  std::vector<ParticleSpec> s(3);
  s[0].x = 17.0, s[0].y = 15.6;
  s[1].x = 3.5, s[1].y = 0.2;   // its image one box up: (3.5 + 13.2, 16.2), 0.72 from disk 0
  s[2].x = 10.0, s[2].y = 8.0;  // alone in the middle
  Particles p = make_particles(s, MassScaling::d2);
  Domain d = le_box(13.2, 0.0);
  d.xhi = 20;
  d.yhi = 16;
  NeighborBuilder nb(0.3, false);
  PairList pl;
  std::vector<std::int32_t> perm;
  nb.build(p, d, 0.0, pl, perm);
  ASSERT_EQ(pl.size(), 1u);
  EXPECT_EQ(p.id[pl.i[0]] + p.id[pl.j[0]], 1);
  // with another shift they are not neighbours
  Domain far = d;
  far.le_shift = 5.0;
  PairList pl2;
  nb.build(p, far, 0.0, pl2, perm);
  EXPECT_EQ(pl2.size(), 0u);
}

TEST(LeesEdwards, SteadyShearClosesTheBudgetPerWindowAndItsWorkIsTheStressPower) {
  const LeRun r = le_run("le_steady",
                         "--set capillary.enabled=false --set lees_edwards.shear_rate=2e-3 "
                         "--set lees_edwards.window=0.2 --set lees_edwards.measure_cycles=3");
  ASSERT_GE(r.cycles.rows.size(), 4u);
  ASSERT_GT(r.box_lx, 0.0);
  double mu = 0.0, n = 0.0;
  for (std::size_t k = 0; k < r.cycles.rows.size(); ++k) {
    const double ew = r.cycles.num(k, "e_w");
    EXPECT_GT(ew, 0.0);
    EXPECT_LE(std::fabs(r.cycles.num(k, "residual")), 1e-3 * ew) << "window " << k;
    // constant normal stress: p_yy at the target (0.1) to a few %
    EXPECT_NEAR(r.cycles.num(k, "syy") / 0.1, 1.0, 0.05);
    if (r.cycles.str(k, "phase") == "measure") {
      mu += -r.cycles.num(k, "sxy") / r.cycles.num(k, "syy");
      n += 1.0;
    }
  }
  // the work of the boundaries is the stress power −A σ_xy γ̇ on average (it differs by the
  // change of a bounded quantity, γ̇ Σ m v_x y, and the stress is sampled): compare the
  // measured windows' work with their mean stress and box height, to 15 %
  double ly = 0.0, nl = 0.0;
  for (std::size_t k = 0; k < r.ts.rows.size(); ++k)
    if (r.ts.str(k, "phase") == "measure") ly += r.ts.num(k, "box_ly"), nl += 1.0;
  ly /= nl;
  double work = 0.0, power = 0.0;
  for (std::size_t k = 0; k < r.cycles.rows.size(); ++k) {
    if (r.cycles.str(k, "phase") != "measure") continue;
    work += r.cycles.num(k, "e_w");
    power += -r.cycles.num(k, "sxy") * r.box_lx * ly * 0.2;
  }
  std::printf("steady shear: mu_eff = %.3f over %g windows; their e_w = %.4f, -A sxy dgamma = %.4f\n", mu / n, n, work,
              power);
  EXPECT_NEAR(work / power, 1.0, 0.15);
  // frictional disks (μ = 0.29) in slow shear: μ_eff ≈ 0.25 (docs/experiments/lees_edwards.md)
  EXPECT_GT(mu / n, 0.15);
  EXPECT_LT(mu / n, 0.4);
}

TEST(LeesEdwards, OscillatoryShearAtConstantVolumeWetClosesTheBudget) {
  const LeRun r = le_run("le_osc",
                         "--set lees_edwards.mode=oscillatory --set lees_edwards.amplitude=0.05 "
                         "--set lees_edwards.period=400 --set lees_edwards.normal=volume "
                         "--set lees_edwards.measure_cycles=2");
  ASSERT_GE(r.cycles.rows.size(), 3u);
  double ebb = 0.0;
  for (std::size_t k = 0; k < r.cycles.rows.size(); ++k) {
    const double ew = r.cycles.num(k, "e_w");
    EXPECT_GT(ew, 0.0);
    EXPECT_LE(std::fabs(r.cycles.num(k, "residual")), 1e-3 * ew) << "cycle " << k;
    ebb += r.cycles.num(k, "e_bb");
  }
  EXPECT_GT(ebb, 0.0);  // bridges rupture, across the boundaries too
  // constant volume: the box height does not move while shearing; the strain returns to 0
  double lo = 1e300, hi = -1e300;
  for (std::size_t k = 0; k < r.ts.rows.size(); ++k) {
    if (r.ts.str(k, "phase") == "compress") continue;
    lo = std::min(lo, r.ts.num(k, "box_ly"));
    hi = std::max(hi, r.ts.num(k, "box_ly"));
    EXPECT_LE(std::fabs(r.ts.num(k, "strain")), 0.05 * (1 + 1e-12));
  }
  EXPECT_EQ(lo, hi);
  EXPECT_NEAR(r.ts.num(r.ts.rows.size() - 1, "strain"), 0.0, 1e-9);
}

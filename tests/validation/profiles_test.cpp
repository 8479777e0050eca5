// Profiles across the height (output.profiles, profiles.csv; docs/dissipation.md "Fields").
//
// Why: a loss profile is only worth reading if it is the cycle's ledger redistributed, not
// another estimate: every loss density summed over the cell must be its channel's total of
// the cycle in cycles.csv (e_damp_n, e_damp_t, e_slip, e_bb; n_ruptured for the rupture
// density) to 1e-9 relative, in the shear cell and in the Lees–Edwards box. And a deposit
// must land where the loss happened: the kernel's weights sum to one and lie within its
// support of the contact point.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "diag/profiles.hpp"
#include "support/test_support.hpp"

using namespace wetdem;

namespace {

/// Run the CLI with `sets`, then compare, cycle by cycle, each channel of profiles.csv
/// summed over the bins with cycles.csv. Returns the number of cycles with ruptures.
int expect_profiles_sum_to_cycles(const std::string& tag, const std::vector<std::string>& sets) {
  const std::string dir = test::temp_dir(tag);
  std::string args = "run -q --out " + dir + " --set output.profiles=true";
  for (const auto& s : sets) args += " --set " + s;
  std::string log;
  EXPECT_EQ(test::run_cli(args, &log), 0) << log;
  const test::Csv prof = test::read_csv(dir + "/profiles.csv");
  const test::Csv cyc = test::read_csv(dir + "/cycles.csv");
  EXPECT_GT(cyc.rows.size(), 0u);
  const char* const channels[][2] = {{"e_damp_n", "e_damp_n"},
                                     {"e_damp_t", "e_damp_t"},
                                     {"e_slip", "e_slip"},
                                     {"e_bb", "e_bb"},
                                     {"n_ruptured", "n_ruptured"}};
  std::map<std::string, std::map<std::string, double>> sum;  // cycle -> column -> Σ over bins
  std::map<std::string, int> bins;
  for (std::size_t r = 0; r < prof.rows.size(); ++r) {
    const std::string c = prof.str(r, "cycle");
    ++bins[c];
    for (const auto& ch : channels) sum[c][ch[0]] += prof.num(r, ch[0]);
    // the bins tile the range: area = width × height, phi a fraction
    EXPECT_GT(prof.num(r, "area"), 0.0);
    EXPECT_GE(prof.num(r, "phi"), 0.0);
    EXPECT_LT(prof.num(r, "phi"), 1.0);
  }
  int with_ruptures = 0;
  double damp_seen = 0;
  for (std::size_t r = 0; r < cyc.rows.size(); ++r) {
    const std::string c = cyc.str(r, "cycle");
    SCOPED_TRACE(tag + " cycle " + c);
    EXPECT_EQ(bins[c], 24);  // profiles.bins' default
    for (const auto& ch : channels) {
      const double total = cyc.num(r, ch[1]), got = sum[c][ch[0]];
      EXPECT_LE(std::fabs(got - total), 1e-9 * std::fabs(total)) << ch[0] << ": Σ bins " << got << ", cycle " << total;
    }
    damp_seen += cyc.num(r, "e_damp_n");
    if (cyc.num(r, "n_ruptured") > 0) ++with_ruptures;
  }
  EXPECT_GT(damp_seen, 0.0);  // the check compared losses, not zeros
  if (!::testing::Test::HasFailure()) std::filesystem::remove_all(dir);
  return with_ruptures;
}

}  // namespace

TEST(Profiles, KernelWeightsSumToOneAndStayWithinTheSupport) {
  for (const auto kernel : {ProfileKernel::gaussian, ProfileKernel::box}) {
    for (const bool periodic : {false, true}) {
      ProfileParams par;
      par.bins = 20;
      par.kernel = kernel;
      par.width = 0.7;
      Profiles prof(par);
      prof.state().periodic = periodic;
      prof.state().y0 = -3.0;
      prof.state().ly = 10.0;  // bins of 0.5
      const double support = kernel == ProfileKernel::gaussian ? 3.0 * par.width : par.width;
      std::vector<std::pair<std::int32_t, double>> w;
      for (double y = -4.2; y < 8.5; y += 0.173) {
        prof.weights(y, w);
        double sum = 0, centre = 0;
        for (const auto& [b, x] : w) {
          ASSERT_GE(b, 0);
          ASSERT_LT(b, 20);
          EXPECT_GT(x, 0.0);
          sum += x;
          // the bin reaches into the support around the deposit (its image, or the range's edge)
          double yb = -3.0 + 0.5 * (b + 0.5), yd = y;
          if (periodic) {
            double d = yb - yd;
            d -= 10.0 * std::nearbyint(d / 10.0);
            yb = yd + d;
          } else {
            yd = std::fmin(std::fmax(yd, -3.0), 7.0);
          }
          EXPECT_LE(std::fabs(yb - yd), support + 0.25 + 1e-12) << "y " << y << " bin " << b;
          centre += x * (yb - yd);
        }
        EXPECT_NEAR(sum, 1.0, 1e-14) << "y " << y;
        // away from the edges of an open range the deposit's centre is where the loss was (within one d̄)
        if (periodic || (y > -3.0 + support && y < 7.0 - support)) {
          EXPECT_LT(std::fabs(centre), 1.0) << "y " << y;
        }
      }
    }
  }
}

TEST(Profiles, WetShearCellLossProfilesSumToTheCycleTotals) {
  // alone, and with output.dissipation (whose shares take a parting pair's own sums: the
  // profiles deposit them first)
  for (const bool shares : {false, true}) {
    SCOPED_TRACE(shares ? "with output.dissipation" : "alone");
    const int ruptures = expect_profiles_sum_to_cycles(
        shares ? "profiles_shear_shares" : "profiles_shear",
        {"protocol.period=100", "protocol.compress_max_time=100", "protocol.servo_max_cycles=1",
         "protocol.fixed_max_cycles=1", "protocol.measure_cycles=1",
         shares ? "output.dissipation=true" : "output.dissipation=false"});
    EXPECT_GT(ruptures, 0);  // the rupture density was tested on ruptures
  }
}

TEST(Profiles, LeesEdwardsLossProfilesSumToTheCycleTotals) {
  for (const bool shares : {false, true}) {
    SCOPED_TRACE(shares ? "with output.dissipation" : "alone");
    expect_profiles_sum_to_cycles(
        shares ? "profiles_le_shares" : "profiles_le",
        {"scenario.type=lees_edwards", "lees_edwards.n_particles=150", "lees_edwards.window=0.05",
         "lees_edwards.compress_max_time=200", "lees_edwards.settle_cycles=1", "lees_edwards.measure_cycles=2",
         "lees_edwards.shear_rate=2e-3", shares ? "output.dissipation=true" : "output.dissipation=false"});
  }
}

TEST(Profiles, StressProfileHoldsThePassVirial) {
  // at every sample the pairs' virial deposited (in the fine cells until the cycle's end,
  // then in the bins) is the force pass's own virial (the forces recovered from the pair
  // history are the pass's; wall pairs with their arm)
  for (const bool wet : {true, false}) {
    SCOPED_TRACE(wet ? "wet" : "dry");
    Simulation sim(resolve(test::tree({"output.profiles=true", "profiles.sample_every=10", "analysis.sample_every=10",
                                       "protocol.period=100", "protocol.compress_max_time=100",
                                       wet ? "capillary.enabled=true" : "capillary.enabled=false"})));
    while (!sim.profiles()->state().active && !sim.finished()) sim.step();
    ASSERT_TRUE(sim.profiles()->state().active);
    auto sums = [&] {
      const auto& st = sim.profiles()->state();
      double xy = 0, yy = 0;
      for (std::size_t b = 0; b < st.vir_xy.size(); ++b) {
        xy += st.vir_xy[b];
        yy += st.vir_yy[b];
      }
      for (std::size_t c = 0; c < st.fine_cells; ++c) {
        xy += st.fine[Profiles::kFineVirXy * st.fine_cells + c];
        yy += st.fine[Profiles::kFineVirYy * st.fine_cells + c];
      }
      return std::pair{xy, yy};
    };
    int checked = 0;
    for (int k = 0; k < 400 && checked < 8; ++k) {
      const auto before = sums();
      const StepEvents ev = sim.step();
      if (!ev.sampled || ev.cycle_ended) continue;
      const auto after = sums();
      const StepTotals& t = sim.last_totals();
      const double xy = 0.5 * (t.vxy + t.vyx), yy = t.vyy;
      EXPECT_LE(std::fabs((after.first - before.first) - xy), 1e-9 * std::fabs(yy)) << xy;
      EXPECT_LE(std::fabs((after.second - before.second) - yy), 1e-9 * std::fabs(yy)) << yy;
      EXPECT_GT(yy, 0.0);
      ++checked;
    }
    EXPECT_EQ(checked, 8);
  }
}

TEST(Profiles, AScenarioWithoutCyclesRefusesThem) {
  const auto specs = test::random_gas(3, 50, 12.0, 12.0, 0.8, 1.2, 0.1);
  try {
    Simulation sim(test::particles_config({"output.profiles=true", "time.t_end=1"}), specs);
    FAIL() << "output.profiles = true was accepted without cycles";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("output.profiles"), std::string::npos) << e.what();
  }
}

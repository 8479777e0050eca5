// Every SIMD pair loop that runs on this CPU (AVX-512 and AVX2 on x86-64, NEON on ARM)
// must give, pair by pair, bit-identical forces, torques and history to the scalar
// reference loop (the same evaluator, contact/pair_eval.hpp), for every
// variant (periodic or not, wet or dry, sampling the virial) and every law there is (each
// slip rule and normal law, and when wet each formation mode with the Coulomb cap on the
// contact or the net force: the choices of their config keys), in a state with touching,
// sliding, bridged, rupturing and forming pairs. The loss totals are
// summed in another order (per lane), so they agree to rounding.
#include <gtest/gtest.h>

#include <fmt/ranges.h>

#include <cmath>
#include <cstring>
#include <set>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <vector>

#include "contact/force_pass.hpp"
#include "contact/kernel_table.hpp"
#include "io/config.hpp"
#include "scenario/scenario.hpp"
#include "support/test_support.hpp"

using namespace wetdem;

namespace {

/// The state of `sim` through one force pass with fa and one with fb, on copies.
struct TwoPasses {
  Particles pa, pb;
  PairList la, lb;
  StepTotals ta, tb;
  ForceScratch sa, sb;  ///< with what each pair did (ForceParams::record_events, record_losses)
};

TwoPasses two_passes(Simulation& sim, const ForceParams& fa, const ForceParams& fb, bool sample) {
  TwoPasses r{sim.particles(), sim.particles(), sim.pairs(), sim.pairs(), {}, {}, {}, {}};
  for (PairList* l : {&r.la, &r.lb}) {  // the pairs' own sums from zero: the pass's losses alone
    l->own_losses = true;
    for (auto* v : own_loss_arrays(*l)) v->assign(l->size(), 0.0);
  }
  r.ta = force_pass(r.pa, r.la, sim.domain(), fa, r.sa, sample, 1);
  r.tb = force_pass(r.pb, r.lb, sim.domain(), fb, r.sb, sample, 1);
  return r;
}

/// Each pair's losses (ForceParams::record_losses: added to its own sums, zero before the pass) and events
/// (record_events) against the pass's totals: the same terms, summed in pair order here (to rounding), the
/// events counted, a rupture's energy its ec_smax.
void expect_record_sums_to_totals(const PairRecord& rec, const PairList& pl, const StepTotals& t, std::size_t n_pairs) {
  ASSERT_EQ(rec.size(), n_pairs);
  ASSERT_EQ(pl.own_damp_n.size(), n_pairs);
  double dn = 0, dt = 0, sl = 0, bb = 0, bf = 0;
  std::int64_t formed = 0, ruptured = 0;
  for (std::size_t q = 0; q < n_pairs; ++q) {
    dn += pl.own_damp_n[q];
    dt += pl.own_damp_t[q];
    sl += pl.own_slip[q];
    bb += rec.e_bb(q, pl);
    if (!rec.e_bf.empty()) bf += rec.e_bf[q];
    const auto ev = static_cast<int>(rec.event[q]);
    formed += ev & 1;
    ruptured += (ev >> 1) & 1;
  }
  auto near = [](double a, double b) { return std::fabs(a - b) <= 1e-12 * (std::fabs(a) + std::fabs(b)) + 1e-300; };
  EXPECT_TRUE(near(dn, t.damp_n)) << dn << " " << t.damp_n;
  EXPECT_TRUE(near(dt, t.damp_t)) << dt << " " << t.damp_t;
  EXPECT_TRUE(near(sl, t.slip)) << sl << " " << t.slip;
  EXPECT_TRUE(near(bb, t.e_bb)) << bb << " " << t.e_bb;
  EXPECT_TRUE(near(bf, t.e_bf)) << bf << " " << t.e_bf;
  EXPECT_EQ(formed, t.formed);
  EXPECT_EQ(ruptured, t.ruptured);
}

bool same(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

/// Forces, torques, history and flags of the two passes equal to the bit.
void expect_same_bits(const TwoPasses& r) {
  EXPECT_TRUE(same(r.pa.fx, r.pb.fx));
  EXPECT_TRUE(same(r.pa.fy, r.pb.fy));
  EXPECT_TRUE(same(r.pa.tq, r.pb.tq));
  EXPECT_TRUE(same(r.la.xi, r.lb.xi));
  EXPECT_TRUE(same(r.la.fdn, r.lb.fdn));
  EXPECT_TRUE(same(r.la.fdt, r.lb.fdt));
  EXPECT_EQ(r.la.flags, r.lb.flags);
}

/// Every field of the totals: the counts equal, the sums equal to rounding (the SIMD loops
/// add them per lane, then the lanes).
void expect_same_totals(const StepTotals& ta, const StepTotals& tb) {
  StepTotals::for_each_field(
      [](const char* name, const auto& a, const auto& b) {
        if constexpr (std::is_integral_v<std::remove_cvref_t<decltype(a)>>) {
          EXPECT_EQ(a, b) << name;
        } else {
          EXPECT_LE(std::fabs(a - b), 1e-12 * (std::fabs(a) + std::fabs(b)) + 1e-300) << name << ": " << a << " " << b;
        }
      },
      ta, tb);
}

/// The allowed strings of a choice key (the registry's list: a new model of a law is
/// enumerated here without an edit of this test).
const std::vector<std::string>& choices(const char* key) {
  static const std::shared_ptr<const config::Registry> keys = config_registry();
  const config::KeyDef* k = keys->find(key);
  if (!k) throw std::runtime_error(fmt::format("no key {}", key));
  return k->choices;
}

/// Every combination of the law keys: slip rule × normal law, and when wet also the
/// formation mode × the normal force of the Coulomb cap.
std::vector<std::vector<std::string>> law_settings(bool wet) {
  std::vector<std::vector<std::string>> out;
  for (const std::string& rule : choices("material.slip_rule"))
    for (const std::string& normal : choices("material.normal_law")) {
      const std::vector<std::string> base = {"material.slip_rule=" + rule, "material.normal_law=" + normal};
      if (!wet) {
        out.push_back(base);
        continue;
      }
      for (const std::string& formation : choices("capillary.formation"))
        for (const std::string& friction : choices("material.friction_normal")) {
          auto s = base;
          s.push_back("capillary.formation=" + formation);
          s.push_back("material.friction_normal=" + friction);
          out.push_back(s);
        }
    }
  return out;
}

/// A state with touching, sliding, bridged, rupturing and forming pairs under the laws
/// `laws`; then every SIMD loop against the reference, with and without the virial.
/// Returns the compiled loop (laws::Choice index) the laws selected.
int compare_all(bool periodic, bool wet, const std::vector<std::string>& laws) {
  const double L = 40.0;
  // a dense, fast gas: plenty of overlaps, slides, bridges forming and breaking
  const auto specs = test::random_gas(periodic ? 11 : 12, 1000, L, L, 0.8, 1.2, 0.6);
  std::vector<std::string> sets = {wet ? "capillary.enabled=true" : "capillary.enabled=false", "time.t_end=10"};
  sets.insert(sets.end(), laws.begin(), laws.end());
  if (periodic)
    for (const char* s : {"domain.periodic_x=true", "domain.periodic_y=true", "domain.xlo=0", "domain.xhi=40",
                          "domain.ylo=0", "domain.yhi=40"})
      sets.push_back(s);
  SimConfig c = test::particles_config(sets);
  Simulation sim(c, specs);
  for (int k = 0; k < 300; ++k) sim.step();  // develop contacts, springs and bridges
  const bool distance = c.law.bridge.formation == capillary::Formation::distance;
  if (wet && distance) {
    EXPECT_GT(sim.ledger().e_bf, 0.0);  // bridges did form apart in the 300 steps
  }
  for (const contact::KernelTable* kernel : simd_kernels_here())
    for (bool sample : {false, true}) {
      SCOPED_TRACE(fmt::format("{} sample {}", kernel->name, sample));
      ForceParams fa = sim.force_params(), fb = sim.force_params();
      fa.simd = false;
      fb.kernel = kernel;
      fa.record_losses = fb.record_losses = true;
      const TwoPasses r = two_passes(sim, fa, fb, sample);
      const PairList& la = r.la;
      const StepTotals &ta = r.ta, &tb = r.tb;
      EXPECT_GT(la.size(), 1000u);
      std::size_t touching = 0, bridged = 0;
      for (std::size_t q = 0; q < la.size(); ++q) {
        touching += la.flags[q] & pairflag::contact;
        bridged += (la.flags[q] & pairflag::bridge) ? 1 : 0;
      }
      EXPECT_GT(touching, 100u);
      if (wet) {
        EXPECT_GT(bridged, 100u);
      }
      expect_same_bits(r);
      expect_same_totals(ta, tb);
      // each pair's record: the same numbers in both loops, and the totals' terms
      for (auto f : {&PairRecord::e_bf, &PairRecord::event})
        EXPECT_EQ(r.sa.rec.*f, r.sb.rec.*f);  // as numbers: a zero's sign may differ between the loops
      for (auto f : {&PairList::own_damp_n, &PairList::own_damp_t, &PairList::own_slip}) EXPECT_EQ(r.la.*f, r.lb.*f);
      expect_record_sums_to_totals(r.sa.rec, la, ta, la.size());
      if (sample) {
        EXPECT_NE(ta.vxx, 0.0);  // the virial was summed
      }
    }
  return contact::law_choice(c.law);
}

}  // namespace

TEST(SimdKernel, LawKeysNameEveryCompiledModel) {
  // every model of the laws has its config string, so the enumeration below reaches it
  EXPECT_EQ(choices("material.slip_rule").size(), static_cast<std::size_t>(laws::kSlipRules));
  EXPECT_EQ(choices("material.normal_law").size(), static_cast<std::size_t>(laws::kNormalModels));
}

TEST(SimdKernel, BitIdenticalToTheScalarReference) {
  if (simd_kernels_here().empty())
    GTEST_SKIP() << "no SIMD pair loop compiled in (WETDEM_SIMD=scalar) or none runs here";
  std::set<int> compiled;  // the laws::Choice of each case: every compiled loop must be reached
  for (bool periodic : {false, true})
    for (bool wet : {false, true})
      for (const auto& laws : law_settings(wet)) {
        SCOPED_TRACE(fmt::format("periodic {} wet {} {}", periodic, wet, fmt::join(laws, " ")));
        compiled.insert(compare_all(periodic, wet, laws));
      }
  EXPECT_EQ(compiled.size(), static_cast<std::size_t>(laws::kChoices));
}

TEST(SimdKernel, PrefetchingAheadChangesNoBit) {
  // the prefetch of large packs (ForceParams::prefetch_min_particles) on a small wet cell,
  // periodic and not: the same forces, history and sums as without it, and (under ASan)
  // no read outside the pair arrays near the end of the list
  if (simd_kernels_here().empty())
    GTEST_SKIP() << "no SIMD pair loop compiled in (WETDEM_SIMD=scalar) or none runs here";
  for (const bool periodic : {false, true}) {
    std::vector<std::string> sets = {"capillary.enabled=true"};
    if (periodic)
      sets = {"scenario.type=lees_edwards", "lees_edwards.n_particles=300", "lees_edwards.compress_max_time=20"};
    Simulation sim(resolve(test::tree(sets)));
    for (int k = 0; k < 1500; ++k) sim.step();
    for (const contact::KernelTable* kernel : simd_kernels_here()) {
      SCOPED_TRACE(fmt::format("{} periodic {}", kernel->name, periodic));
      ForceParams fa = sim.force_params(), fb = sim.force_params();
      fa.kernel = fb.kernel = kernel;
      ASSERT_GT(fa.prefetch_min_particles, sim.particles().size());  // off by default at this size
      fb.prefetch_min_particles = 0;
      const TwoPasses r = two_passes(sim, fa, fb, false);  // the sampling loops do not prefetch
      expect_same_bits(r);
      EXPECT_EQ(std::memcmp(&r.ta, &r.tb, sizeof r.ta), 0);  // the same loop: the same sums
      EXPECT_GT(r.ta.damp_n, 0.0);                           // pairs in contact: the loop did work
    }
  }
}

TEST(SimdKernel, LeesEdwardsImagesAreBitIdenticalToTheScalarReference) {
  // a wet Lees–Edwards box while it shears: pairs across the sliding boundary, with the
  // shifted image and the velocity jump, in every loop; Σ k F (the boundary work) agrees
  if (simd_kernels_here().empty())
    GTEST_SKIP() << "no SIMD pair loop compiled in (WETDEM_SIMD=scalar) or none runs here";
  SimConfig c = resolve(
      test::tree({"scenario.type=lees_edwards", "lees_edwards.n_particles=300", "lees_edwards.compress_max_time=60",
                  "lees_edwards.shear_rate=0.01", "lees_edwards.window=0.1"}));
  Simulation sim(c);
  for (int k = 0; k < 4000; ++k) sim.step();
  ASSERT_NE(sim.phase(), Phase::compress);
  ASSERT_TRUE(sim.domain().lees_edwards);
  ASSERT_NE(sim.domain().le_vx, 0.0);
  for (const contact::KernelTable* kernel : simd_kernels_here())
    for (bool sample : {false, true}) {
      SCOPED_TRACE(fmt::format("{} sample {}", kernel->name, sample));
      ForceParams fa = sim.force_params(), fb = sim.force_params();
      fa.simd = false;
      fb.kernel = kernel;
      const TwoPasses r = two_passes(sim, fa, fb, sample);
      const StepTotals &ta = r.ta, &tb = r.tb;
      expect_same_bits(r);
      EXPECT_NE(ta.le_fx, 0.0);  // pairs across the boundary exist
      expect_same_totals(ta, tb);
    }
}

TEST(SimdKernel, RecordingEachPairChangesNoBitOfTheStep) {
  // ForceParams::record_losses only stores events and adds to the pairs' own sums: forces, history,
  // flags and totals are those of a pass without it, on the reference loop and on the best SIMD loop
  for (bool wet : {false, true}) {
    const auto specs = test::random_gas(13, 800, 36.0, 36.0, 0.8, 1.2, 0.6);
    Simulation sim(test::particles_config({wet ? "capillary.enabled=true" : "capillary.enabled=false",
                                           "capillary.formation=distance", "time.t_end=10"}),
                   specs);
    for (int k = 0; k < 200; ++k) sim.step();
    for (bool simd : {false, true}) {
      SCOPED_TRACE(fmt::format("wet {} simd {}", wet, simd));
      ForceParams off = sim.force_params(), on = sim.force_params();
      off.simd = on.simd = simd;
      on.record_losses = true;
      const TwoPasses r = two_passes(sim, off, on, false);
      expect_same_bits(r);
      StepTotals::for_each_field([](const char* name, const auto& a, const auto& b) { EXPECT_EQ(a, b) << name; }, r.ta,
                                 r.tb);
      EXPECT_EQ(r.sa.rec.size(), 0u);  // off: nothing kept
      expect_record_sums_to_totals(r.sb.rec, r.lb, r.tb, r.lb.size());
      for (auto f : {&PairList::own_damp_n, &PairList::own_damp_t, &PairList::own_slip})
        for (const double v : r.la.*f) EXPECT_EQ(v, 0.0);  // off: nothing added
    }
  }
}

// The scenario seam (scenario/scenario.hpp): the registry, a scenario added to it from
// here alone, and a scenario that is not in it driving the whole pipeline of Simulation.
//
// Why: Simulation must not know which scenario it runs. A new scenario (a Lees–Edwards
// box, say) plugs in by implementing Scenario (and the optional parts it has) and
// registering its type; the cycle statistics follow its clock, its phases end the run,
// its health check and its boundary work reach the run, an unknown type is refused.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.hpp"
#include "io/config.hpp"
#include "scenario/scenario.hpp"
#include "support/test_support.hpp"

using namespace wetdem;

namespace {

/// A periodic gas whose clock starts at the first sample and which ends after two
/// cycles; it counts the stages Simulation calls and reports a constant work per step.
class CyclingBox final : public Scenario, public ScenarioCycles {
 public:
  int protocol_calls = 0, ledger_calls = 0;

  std::unique_ptr<Scenario> clone() const override { return std::make_unique<CyclingBox>(*this); }
  const char* type() const override { return "cycling_box"; }
  std::vector<ParticleSpec> build(Rng& rng) override {
    (void)rng;
    return test::lattice_pack(3, 8, 8, 1.3, 0.9, 1.1, 0.05);
  }
  Domain domain() const override {
    Domain d;
    d.periodic_x = d.periodic_y = true;
    d.xhi = 8 * 1.3;
    d.yhi = 8 * 1.3 * std::sqrt(3.0) / 2.0;
    return d;
  }
  void attach(const Particles& p) override { (void)p; }
  std::int64_t end_step() const override { return -1; }
  void protocol(Particles& p, Domain& dom, std::int64_t step) override {
    (void)p, (void)dom, (void)step;
    ++protocol_calls;
  }
  double ledger(Particles& p, const Domain& dom, const StepTotals& t, bool initial) override {
    (void)p, (void)dom, (void)t;
    if (!initial) ++ledger_calls;
    return 1e-3;
  }
  bool samples_regularly() const override { return true; }
  double fill_sample(Sample& s, const Domain& dom) const override {
    s.p1 = s.p2 = s.p_cf = s.gap = 0.0;
    return dom.lx() * dom.ly();
  }
  ScenarioCycles* cycles() override { return this; }
  const ScenarioCycles* cycles() const override { return this; }
  const CycleClock& clock() const override { return clock_; }
  std::int64_t cycles_left() const override { return clock_.started() ? 2 : -1; }
  Phase phase() const override { return phase_; }
  bool finished() const override { return phase_ == Phase::done; }
  bool on_sample(const Particles& p, std::int64_t step, double dt_since_last) override {
    (void)p, (void)dt_since_last;
    if (clock_.started()) return false;
    clock_.start(step);
    phase_ = Phase::measure;
    return true;
  }
  bool on_cycle_end(std::int64_t step, const CycleRow& row) override {
    (void)step;
    if (row.cycle < 2) return false;
    phase_ = Phase::done;
    return true;
  }
  std::string check_health(const Particles& p, std::int64_t step, double t) const override {
    (void)p, (void)t;
    return step >= fail_at ? "the box says no" : "";
  }
  void save(io::FieldWriter& w) const override { w.field("shear_start", clock_.shear_start()); }
  void load(io::FieldReader& r) override { clock_.start(r.get<std::int64_t>("shear_start")); }

  std::int64_t fail_at = 1 << 30;

 private:
  CycleClock clock_{0.05, 100, 0.02};
  Phase phase_ = Phase::compress;
};

}  // namespace

TEST(Scenario, RegistryKnowsTheShearCellAndParticlesAndRefusesOthers) {
  EXPECT_STREQ(make_scenario("shear_cell", {})->type(), "shear_cell");
  EXPECT_STREQ(make_scenario("particles", {})->type(), "particles");
  EXPECT_STREQ(make_scenario("lees_edwards", {})->type(), "lees_edwards");
  try {
    (void)make_scenario("couette", {});
    FAIL() << "an unknown scenario was built";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("\"couette\" is not a scenario; allowed: \"shear_cell\", \"particles\", \"lees_edwards\""),
              std::string::npos)
        << e.what();
  }
}

TEST(Scenario, EveryChoiceOfScenarioTypeIsRegisteredAndEveryRegisteredTypeIsAChoice) {
  // the config key lists the types (docs/config.md, the "not allowed" message); resolve()
  // asks the registry: a choice without its entry would be refused by resolve, never
  // validated as another scenario
  const config::KeyDef* k = config::find_key("scenario.type");
  ASSERT_NE(k, nullptr);
  for (const std::string& name : k->choices) {
    const ScenarioType* t = find_scenario_type(name);
    ASSERT_NE(t, nullptr) << name;
    EXPECT_TRUE(t->resolve && t->make) << name;
    EXPECT_EQ(resolve(test::tree({"scenario.type=" + name, "particles.file=x.csv", "time.t_end=1"})).scenario, name);
  }
  // every type registered by src/ (not by a test: test_*) can be named in a config
  for (const ScenarioType& t : scenario_types()) {
    if (t.name.rfind("test_", 0) == 0) continue;
    EXPECT_NE(std::find(k->choices.begin(), k->choices.end(), t.name), k->choices.end())
        << t.name << " is registered but not among scenario.type's choices (io/config_registry.cpp)";
  }
  EXPECT_EQ(find_scenario_type("gas"), nullptr);
}

namespace {

/// scenario.type = "test_two_disks": two disks in an open box moving head-on, apart after
/// one collision; its config is the gap between them (the test's own struct).
struct TwoDisksConfig {
  double gap = 0.2;
  double speed = 0.1;
};

class TwoDisks final : public Scenario {
 public:
  TwoDisks(const ScenarioContext& ctx, const TwoDisksConfig& c) : ctx_(ctx), cfg_(c) {}
  std::unique_ptr<Scenario> clone() const override { return std::make_unique<TwoDisks>(*this); }
  const char* type() const override { return "test_two_disks"; }
  std::vector<ParticleSpec> build(Rng& rng) override {
    (void)rng;
    ParticleSpec a, b;
    a.x = -0.5 - 0.5 * cfg_.gap;
    b.x = 0.5 + 0.5 * cfg_.gap;
    a.vx = cfg_.speed;
    b.vx = -cfg_.speed;
    return {a, b};
  }
  std::int64_t end_step() const override { return std::llround(ctx_.t_end / ctx_.dt); }

 private:
  ScenarioContext ctx_;
  TwoDisksConfig cfg_;
};

/// Registers "test_two_disks" once: its config from the tree (time.t_end decides the gap,
/// so that a value reaches the scenario through resolve), its factory; nothing else.
const ScenarioType& two_disks_type() {
  static const bool once = [] {
    ScenarioType t;
    t.name = "test_two_disks";
    t.resolve = [](const config::Tree& tree) {
      TwoDisksConfig c;
      c.gap = 0.01 * tree.get_real("time.t_end");
      return std::any(c);
    };
    t.make = [](const ScenarioContext& ctx, const std::any& c) -> std::unique_ptr<Scenario> {
      return std::make_unique<TwoDisks>(ctx, scenario_config_as<TwoDisksConfig>(c, "test_two_disks"));
    };
    register_scenario(std::move(t));
    return true;
  }();
  (void)once;
  return scenario_type("test_two_disks");
}

}  // namespace

TEST(Scenario, AScenarioAddedThroughTheRegistryAloneRunsThroughSimulation) {
  const ScenarioType& type = two_disks_type();
  EXPECT_THROW(register_scenario(type), RuntimeError);  // a name is registered once
  EXPECT_NE(scenario_type_list().find("\"test_two_disks\""), std::string::npos);

  // the common keys as the CLI resolves them, the scenario's own from its entry
  const config::Tree tree = test::tree({"capillary.enabled=false", "time.t_end=20", "output.every=100"});
  SimConfig c = resolve(tree);
  c.scenario = type.name;
  c.scenario_config = type.resolve(tree);
  EXPECT_DOUBLE_EQ(c.scenario_as<TwoDisksConfig>().gap, 0.2);

  Simulation sim(c);
  EXPECT_STREQ(sim.scenario().type(), "test_two_disks");
  EXPECT_EQ(sim.clock(), nullptr);  // a minimal scenario: no optional part
  EXPECT_EQ(sim.scenario().report(), nullptr);
  ASSERT_EQ(sim.particles().n_system, 2u);
  const double v0 = sim.particles().vx[0];
  ASSERT_GT(v0, 0.0);
  while (!sim.finished()) sim.step();
  EXPECT_EQ(sim.step_count(), std::llround(20.0 / c.dt));
  // they met and bounced (restitution < 1): apart, each going back, momentum kept
  const Particles& p = sim.particles();
  EXPECT_LT(p.vx[0], 0.0);
  EXPECT_GT(p.vx[1], 0.0);
  EXPECT_LT(-p.vx[0], v0);
  EXPECT_NEAR(p.m[0] * p.vx[0] + p.m[1] * p.vx[1], 0.0, 1e-12);
  EXPECT_GT(std::fabs(p.x[1] - p.x[0]), 1.0);
  // it cannot start a new run from another's state: it has no extension part
  EXPECT_NE(sim.start_as_new_run().find("scenario \"test_two_disks\" cannot start a new run"), std::string::npos);
}

TEST(Scenario, AnUnknownTypeIsRefusedWithTheRegisteredTypes) {
  try {
    (void)scenario_type("gas");
    FAIL() << "an unknown scenario type was found";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("scenario.type = \"gas\""), std::string::npos) << m;
    for (const ScenarioType& t : scenario_types()) EXPECT_NE(m.find("\"" + t.name + "\""), std::string::npos) << m;
  }
  SimConfig c = resolve(test::tree({}));
  c.scenario = "gas";
  EXPECT_THROW(Simulation{c}, InputError);
}

TEST(Scenario, AScenarioOutsideTheRegistryDrivesThePipelineAndItsCycles) {
  SimConfig c = test::particles_config({"analysis.sample_every=10"});
  auto box = std::make_unique<CyclingBox>();
  Simulation sim(c, std::move(box));
  const auto& sc = dynamic_cast<const CyclingBox&>(sim.scenario());
  ASSERT_NE(sim.clock(), nullptr);
  std::vector<std::int64_t> cycles;
  bool done = false;
  for (int k = 0; k < 1000 && !done; ++k) {
    const StepEvents ev = sim.step();
    if (ev.cycle_ended) {
      cycles.push_back(ev.cycle_row.cycle);
      // the scenario's boundary work of every step of the cycle is in the cycle's e_w
      EXPECT_NEAR(ev.cycle_row.e_w, 100 * 1e-3, 1e-12);
    }
    done = ev.done;
  }
  EXPECT_TRUE(done);
  EXPECT_TRUE(sim.finished());
  EXPECT_EQ(cycles, (std::vector<std::int64_t>{1, 2}));
  EXPECT_EQ(sim.step_count(), 10 + 200);  // clock started at the first sample (step 10)
  EXPECT_EQ(sc.protocol_calls, 210);
  EXPECT_EQ(sc.ledger_calls, 210);
  EXPECT_EQ(sim.phase(), Phase::done);
  EXPECT_NEAR(sim.ledger().e_w, 210 * 1e-3, 1e-12);
}

TEST(Scenario, ItsHealthCheckStopsTheRun) {
  SimConfig c = test::particles_config();
  auto box = std::make_unique<CyclingBox>();
  box->fail_at = 5;
  Simulation sim(c, std::move(box));
  for (int k = 0; k < 4; ++k) sim.step();
  EXPECT_NO_THROW(sim.check_health());
  sim.step();
  EXPECT_THROW(sim.check_health(), HealthError);
}

// The output schemas (src/run/output_schemas.cpp): rows and headers as the files have
// always had them, the reader that finds columns by name, and JSON numbers that read
// back bit for bit (io/json.hpp).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numbers>
#include <random>

#include "core/error.hpp"
#include "diag/cycle_stats.hpp"
#include "io/json.hpp"
#include "io/particle_csv.hpp"
#include "run/output_schemas.hpp"
#include "run/summary.hpp"
#include "scenario/scenario.hpp"

using namespace wetdem;

namespace {

CycleRow sample_cycle_row(int k) {
  CycleRow r;
  r.cycle = 3 + k;
  r.phase = Phase::measure;
  r.start_step = 1000 * k;
  r.end_step = 1000 * k + 999;
  double x = 0.1 + k;
  for (double* f :
       {&r.p1,          &r.p2,         &r.p_cf,       &r.p_stress,     &r.sxx,          &r.sxy,      &r.syy,
        &r.gap,         &r.e_w,        &r.de_kin,     &r.de_el,        &r.de_cap,       &r.de_grav,  &r.e_bb,
        &r.e_l_balance, &r.e_l_direct, &r.e_diss,     &r.residual,     &r.e_damp_n,     &r.e_damp_t, &r.e_slip,
        &r.de_el_n,     &r.de_el_t,    &r.de_kin_rot, &r.mean_bridges, &r.mean_contacts})
    *f = (x *= -1.37);
  r.d2min_mean = std::numeric_limits<double>::quiet_NaN();
  r.n_formed = 17;
  r.n_ruptured = 12;
  return r;
}

std::uint64_t bits(double v) {
  std::uint64_t b;
  std::memcpy(&b, &v, sizeof b);
  return b;
}

}  // namespace

TEST(OutputSchema, RowsAndHeadersAreTheFilesFormat) {
  // the column lists are a contract (docs/outputs.md): a change here must be a deliberate one
  const std::vector<std::string> cycles = {"cycle",
                                           "phase",
                                           "start_step",
                                           "end_step",
                                           "p1",
                                           "p2",
                                           "p_cf",
                                           "p_stress",
                                           "sxx",
                                           "sxy",
                                           "syy",
                                           "gap",
                                           "e_w",
                                           "de_kin",
                                           "de_el",
                                           "de_cap",
                                           "de_grav",
                                           "e_bb",
                                           "e_l_balance",
                                           "e_l_direct",
                                           "e_diss",
                                           "residual",
                                           "e_damp_n",
                                           "e_damp_t",
                                           "e_slip",
                                           "de_el_n",
                                           "de_el_t",
                                           "de_kin_rot",
                                           "n_formed",
                                           "n_ruptured",
                                           "mean_bridges",
                                           "mean_contacts",
                                           "d2min_mean",
                                           "e_bf",
                                           "e_l_paper",
                                           "strain",
                                           "shear_rate",
                                           "mu_eff",
                                           "inertial_number",
                                           "cohesion_number",
                                           "e_bb_count"};
  EXPECT_EQ(run::cycles_schema().names(), cycles);
  const CycleRow r = sample_cycle_row(1);
  const std::string row = run::cycles_schema().row(r);
  EXPECT_EQ(row.substr(0, 22), "4,measure,1000,1999,-1");
  EXPECT_EQ(static_cast<std::size_t>(std::count(row.begin(), row.end(), ',')), cycles.size() - 1);
  EXPECT_NE(row.find(",17,12,"), std::string::npos);  // n_formed, n_ruptured as integers
  const std::vector<std::string> bins = {"cycle",   "phase",      "branch",    "bin",  "alpha_lo",   "alpha_hi",
                                         "e_bb",    "n_ruptured", "n_formed",  "e_w",  "e_l_direct", "d2min_mean",
                                         "d2min_n", "p_cf",       "n_samples", "steps"};
  EXPECT_EQ(run::alpha_bins_schema().names(), bins);
  BinRow b;
  b.cycle = 2;
  b.phase = Phase::shear_fixed;
  b.branch = "down";
  b.bin = 4;
  b.alpha_lo = -0.4444444444444444;
  b.alpha_hi = 0.4444444444444444;
  b.e_bb = 1e-9;
  b.d2min_mean = std::nan("");
  b.p_cf = 0.2;
  b.steps = 12;
  EXPECT_EQ(run::alpha_bins_schema().row(b),
            "2,shear_fixed,down,4,-0.4444444444444444,0.4444444444444444,1e-09,0,0,0,0,nan,0,0.2,0,12\n");
  // events.csv (output.events): its columns, a row, and the row read back
  EXPECT_EQ(run::events_schema().header(), "step,t,phase,cycle,alpha,kind,id_i,id_j,x,y,gap,energy,age,wall\n");
  BridgeEvent e;
  e.step = 1234;
  e.t = 24.68;
  e.phase = Phase::measure;
  e.cycle = 7;
  e.alpha = -1.25;
  e.kind = BridgeEventKind::rupture;
  e.id_i = 3;
  e.id_j = 410;
  e.x = 0.5;
  e.y = -2.0;
  e.gap = 0.1875;
  e.energy = 0.006;
  e.age = 12.5;
  e.wall = 1;
  const std::string erow = run::events_schema().row(e);
  EXPECT_EQ(erow, "1234,24.68,measure,7,-1.25,rupture,3,410,0.5,-2,0.1875,0.006,12.5,1\n");
  const auto back = run::events_schema().read(run::events_schema().header() + erow);
  ASSERT_EQ(back.size(), 1u);
  EXPECT_EQ(back[0].kind, BridgeEventKind::rupture);
  EXPECT_EQ(back[0].phase, Phase::measure);
  EXPECT_EQ(back[0].id_j, 410);
  EXPECT_EQ(back[0].energy, 0.006);
  // timeseries.csv keeps the columns it has, in their order: a new column is appended to
  // the schema (then docs/outputs.md is regenerated), never renamed, moved or removed, so
  // that a reader of an older run finds each column where it was
  const std::string kept =
      "t,step,phase,cycle,alpha,e_kin,e_kin_rot,e_el_n,e_el_t,e_cap,e_cap_overlap,e_grav,e_w,e_bb,e_damp_n,"
      "e_damp_t,e_slip,e_l_direct,e_l_balance,residual,n_contacts,n_bridges,n_formed,n_ruptured,"
      "max_overlap,p1,p2,p_cf,p_stress,sxx,sxy,syy,gap,top_y,top_vy,top_fy,bottom_y,bottom_vy,bottom_fy,"
      "e_bf,e_l_paper,fixed_fx,fixed_fy,driven_fx,driven_fy,driven_work,strain,shear_rate,box_ly,mu_eff,"
      "inertial_number,cohesion_number";
  std::string head;
  for (const std::string& n : run::timeseries_schema().names()) {
    if (head.size() >= kept.size()) break;
    head += (head.empty() ? "" : ",") + n;
  }
  EXPECT_EQ(head, kept);
  EXPECT_EQ(run::final_state_schema().subset(0).header(), "id,x,y,vx,vy,omega,d,group\n");
  // output.dissipation: the particles' shares of the losses follow
  EXPECT_EQ(run::final_state_schema().subset(run::kDissipation).header(),
            "id,x,y,vx,vy,omega,d,group,d_damp_n,d_damp_t,d_slip,d_bb\n");
}

TEST(OutputSchema, EachRunWritesOnlyTheColumnsOfItsCapabilities) {
  // a run's files keep the schema's order and drop exactly the columns whose capability it
  // lacks (those would be NaN by construction)
  const auto names_of = [](const auto& schema, unsigned caps) { return schema.subset(caps).names(); };
  const std::vector<std::string> walls = {"p1",     "p2",     "p_cf",     "gap",       "top_y",
                                          "top_vy", "top_fy", "bottom_y", "bottom_vy", "bottom_fy"};
  const std::vector<std::string> box = {"strain", "shear_rate",      "box_ly",
                                        "mu_eff", "inertial_number", "cohesion_number"};
  const std::vector<std::string> stress = {"p_stress", "sxx", "sxy", "syy"};
  const auto& ts = run::timeseries_schema();
  auto without = [&](std::vector<std::vector<std::string>> drop) {
    std::vector<std::string> out;
    for (const auto& n : ts.names()) {
      bool d = false;
      for (const auto& g : drop) d = d || std::find(g.begin(), g.end(), n) != g.end();
      if (!d) out.push_back(n);
    }
    return out;
  };
  const std::vector<std::string> work = {"driven_work"};
  const unsigned cell = run::kWalls | run::kStressArea | run::kDrivenWork | run::kD2min;
  EXPECT_EQ(names_of(ts, cell), without({box}));                                           // shear cell
  EXPECT_EQ(names_of(ts, run::kShearBox | run::kStressArea), without({walls, work}));      // Lees–Edwards
  EXPECT_EQ(names_of(ts, run::kStressArea | run::kDrivenWork), without({walls, box}));     // periodic particles
  EXPECT_EQ(names_of(ts, run::kDrivenWork | run::kD2min), without({walls, box, stress}));  // open particles
  EXPECT_EQ(names_of(ts, run::kAllCapabilities), ts.names());
  const auto cyc = names_of(run::cycles_schema(), cell);
  EXPECT_EQ(std::count(cyc.begin(), cyc.end(), "mu_eff"), 0);
  EXPECT_EQ(std::count(cyc.begin(), cyc.end(), "p_cf"), 1);
  const auto le = names_of(run::cycles_schema(), run::kShearBox | run::kStressArea);
  EXPECT_EQ(std::count(le.begin(), le.end(), "mu_eff"), 1);
  EXPECT_EQ(std::count(le.begin(), le.end(), "p_cf"), 0);
  EXPECT_EQ(std::count(le.begin(), le.end(), "d2min_mean"), 0);
  // a resumed run continues with the columns of the header already written
  const auto sel = ts.select(run::split_csv_line("t,step,phase,strain,no_such_column,p_cf"));
  EXPECT_EQ(sel.names(), (std::vector<std::string>{"t", "step", "phase", "strain", "p_cf"}));
  // docs/outputs.md says which runs have which column
  EXPECT_NE(ts.markdown().find("| written by |"), std::string::npos);
  EXPECT_NE(ts.markdown().find("Lees–Edwards"), std::string::npos);
}

TEST(OutputSchema, LeesEdwardsCycleObservablesComeFromTheCycleMeans) {
  CycleRow r;
  r.sxy = -0.03;
  r.syy = 0.1;
  ShearBoxState b;
  b.strain = 2.5;
  b.shear_rate = -0.01;
  b.cohesion_force = 0.2;
  run::add_box_observables(r, b);
  EXPECT_DOUBLE_EQ(r.mu_eff, 0.3);
  EXPECT_DOUBLE_EQ(r.strain, 2.5);
  EXPECT_DOUBLE_EQ(r.inertial_number, 0.01 * std::sqrt(4.0 / std::numbers::pi / 0.1));
  EXPECT_DOUBLE_EQ(r.cohesion_number, 2.0);
  EXPECT_TRUE(std::isnan(CycleRow{}.mu_eff));  // other scenarios: not measured
}

TEST(OutputSchema, FinalStateIsTheParticleCsvFormat) {
  // sorted by id, walls included (their spin is 0), and the same text as io::final_state_csv (which the
  // particle CSV fuzzer reads back)
  std::vector<ParticleSpec> specs = {{0.5, 1.25, -0.1, 0.2, 1e-7, 1.1, Group::fixed, 0},
                                     {3.0, 1.0 / 3.0, 0.0, -0.0, 0.0, 0.9, Group::system, -1},
                                     {-2.5, 7.0, 1e300, -1e-300, 2.0, 1.0, Group::driven, 1}};
  const Particles p = make_particles(specs, MassScaling::d2);
  const std::string csv = run::final_state_csv(p);
  EXPECT_EQ(csv, io::final_state_csv(p));
  EXPECT_EQ(csv.substr(0, csv.find('\n', csv.find('\n') + 1) + 1),
            "id,x,y,vx,vy,omega,d,group\n0,0.5,1.25,-0.1,0.2,0,1.1,fixed\n");
}

TEST(OutputSchema, ReaderFindsColumnsByName) {
  const auto& s = run::cycles_schema();
  const CycleRow a = sample_cycle_row(1), b = sample_cycle_row(2);
  const std::string text = s.header() + s.row(a) + s.row(b) + "4,measure,1,2";  // a half-written last line
  const auto rows = s.read(text);
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(s.row(rows[0]), s.row(a));
  EXPECT_EQ(s.row(rows[1]), s.row(b));
  EXPECT_EQ(rows[1].phase, Phase::measure);
  // columns in another order (and one the reader does not know) are still found by name
  const std::string shuffled = "extra,e_diss,cycle,phase,n_formed\nx,2.5,7,shear_servo,9\n";
  const auto r2 = s.read(shuffled);
  ASSERT_EQ(r2.size(), 1u);
  EXPECT_EQ(r2[0].e_diss, 2.5);
  EXPECT_EQ(r2[0].cycle, 7);
  EXPECT_EQ(r2[0].phase, Phase::shear_servo);
  EXPECT_EQ(r2[0].n_formed, 9);
}

TEST(OutputSchema, PerCycleAveragesSkipTheColumnsThatIdentifyARow) {
  const std::vector<CycleRow> m = {sample_cycle_row(1), sample_cycle_row(2)};
  const auto avg = run::per_cycle_averages(m, 10.0);
  EXPECT_FALSE(avg.contains("cycle"));
  EXPECT_FALSE(avg.contains("phase"));
  EXPECT_FALSE(avg.contains("start_step"));
  EXPECT_TRUE(avg.contains("e_diss"));
  EXPECT_DOUBLE_EQ(avg["n_formed"]["mean"].get<double>(), 17.0);
  EXPECT_TRUE(avg["d2min_mean"]["mean"].is_number_float());  // NaN: written as null
  EXPECT_NE(io::json_text(avg).find("\"d2min_mean\": {\n    \"mean\": null"), std::string::npos);
}

TEST(Json, NumbersReadBackBitForBit) {
  std::mt19937_64 rng(7);
  std::vector<double> vals = {0.0,
                              -0.0,
                              1.0,
                              2.0,
                              -3.0,
                              0.1,
                              1.0 / 3.0,
                              1e-5,
                              1e15,
                              1e16,
                              123456789012.0,
                              6.573e4,
                              std::numeric_limits<double>::denorm_min(),
                              std::numeric_limits<double>::min(),
                              std::numeric_limits<double>::max(),
                              -std::numeric_limits<double>::max(),
                              0.16033104109276300};
  for (int k = 0; k < 2000; ++k) {
    double v;
    const std::uint64_t b = rng();
    std::memcpy(&v, &b, sizeof v);
    if (std::isfinite(v)) vals.push_back(v);
  }
  io::JsonDoc arr = io::JsonDoc::array();
  for (double v : vals) arr.push_back(v);
  const io::JsonDoc j = {{"values", arr}, {"n", static_cast<std::int64_t>(-42)}, {"nan", std::nan("")}};
  const std::string text = io::json_text(j);
  const io::JsonDoc back = io::parse_json(text, "test");
  ASSERT_EQ(back["values"].size(), vals.size());
  for (std::size_t k = 0; k < vals.size(); ++k)
    EXPECT_EQ(bits(back["values"][k].get<double>()), bits(vals[k])) << text.substr(0, 0) << vals[k];
  EXPECT_EQ(back["n"].get<std::int64_t>(), -42);
  EXPECT_TRUE(back["nan"].is_null());
  // the text summary.json has always had: shortest digits, integral values without ".0"
  EXPECT_EQ(io::json_text({{"a", 2.0}, {"b", 0.1}, {"c", 1e-5}}), "{\n  \"a\": 2,\n  \"b\": 0.1,\n  \"c\": 1e-05\n}\n");
  EXPECT_EQ(io::json_text(io::JsonDoc::object()), "{}\n");
  EXPECT_THROW(io::parse_json("{\"a\": 1", "x"), RuntimeError);
}

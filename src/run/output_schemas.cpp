// The column tables of the run's CSV files (docs/outputs.md, where they are generated
// from here by scripts/gen_outputs_doc.sh).
#include "run/output_schemas.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <numeric>

#include "run/scenario.hpp"
#include "run/summary.hpp"
#include "sim/simulation.hpp"

namespace wetdem::run {

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

// which runs have the columns of a capability (docs/outputs.md, "written by")
const char* const kWallsScope = "runs with walls: shear cell";
const char* const kBoxScope = "runs in a sheared periodic box: Lees–Edwards";
const char* const kD2minScope = "runs in an open (not periodic) domain: shear cell";
const char* const kStressScope =
    "runs with an area for the stress: shear cell, Lees–Edwards; particles with a periodic box or `domain.area`";

template <class Row>
Column<Row> with_walls(Column<Row> c) {
  return needing(std::move(c), kWalls, kWallsScope);
}
template <class Row>
Column<Row> with_stress(Column<Row> c) {
  return needing(std::move(c), kStressArea, kStressScope);
}

Phase phase_from_name(const std::string& s) {
  for (int k = 0; k <= kLastPhase; ++k)
    if (s == phase_name(static_cast<Phase>(k))) return static_cast<Phase>(k);
  return Phase::compress;
}

using TR = TimeseriesRow;

/// Total force of the system on the non-system particles of group `g` (x or y).
double group_force(const Particles& p, Group g, bool x) {
  double f = 0;
  for (std::size_t k = p.n_system; k < p.size(); ++k)
    if (p.group[k] == g) f += x ? p.fx[k] : p.fy[k];
  return f;
}

template <class F>
Column<TR> ts(std::string name, std::string unit, std::string meaning, std::string how, F get, std::string paper = "") {
  return computed<TR>(std::move(name), std::move(unit), std::move(meaning), std::move(how), get, std::move(paper));
}
/// A wall column: nan without walls.
template <class F>
Column<TR> wall(std::string name, std::string unit, std::string meaning, bool top, F get, std::string paper = "") {
  return needing(ts(
                     std::move(name), std::move(unit), std::move(meaning), "",
                     [top, get](const TR& r) -> double {
                       const WallState* w = top ? r.top : r.bottom;
                       return w ? get(*w) : kNan;
                     },
                     std::move(paper)),
                 kWalls, kWallsScope);
}

/// A column of the sheared periodic box (nan for other scenarios).
template <class F>
Column<TR> box(std::string name, std::string unit, std::string meaning, std::string how, F get) {
  return needing(ts(std::move(name), std::move(unit), std::move(meaning), std::move(how),
                    [get](const TR& r) -> double {
                      const ShearBoxState* b = shear_box(r.sim);
                      return b ? get(*b, r.sample) : kNan;
                    }),
                 kShearBox, kBoxScope);
}

Schema<TR> make_timeseries() {
  const std::string E = "energy", P = "pressure";
  return Schema<TR>(
      "timeseries.csv",
      {
          ts(
              "t", "τc", "time", "step × dt", [](const TR& r) { return r.sim.time(); }, "t"),
          ts("step", "–", "steps done", "", [](const TR& r) { return r.sim.step_count(); }),
          ts("phase", "–",
             "`compress`, `shear_servo` (phase A), `shear_fixed` (phase B), `measure`, `done`; `free` for the "
             "particles scenario",
             "", [](const TR& r) { return std::string(phase_name(r.sim.phase())); }),
          ts(
              "cycle", "–", "shear cycle of the step just completed (1-based; 0 before shearing)", "",
              [](const TR& r) { return r.sim.cycle(); }, "C_n"),
          ts(
              "alpha", "degree", "shear angle α(t)", "α_m sin(2π(t − t_s)/T)",
              [](const TR& r) { return r.sim.alpha() * 180.0 / std::numbers::pi; }, "α"),
          ts(
              "e_kin", E, "kinetic energy of the system particles, translation + rotation", "Σ m v²/2 + I ω²/2",
              [](const TR& r) { return r.stored.e_kin(); }, "E_k (the paper's is translation only)"),
          ts("e_kin_rot", E, "its rotational part", "Σ I ω²/2", [](const TR& r) { return r.stored.e_kin_rot; }),
          ts(
              "e_el_n", E, "normal spring energy over touching pairs, walls included", "Σ kn x²/2",
              [](const TR& r) { return r.stored.e_el_n; }, "E_el"),
          ts("e_el_t", E, "tangential spring energy", "Σ kt ξ²/2", [](const TR& r) { return r.stored.e_el_t; }),
          ts(
              "e_cap", E, "capillary energy of bridges with S ≥ 0", "Σ E_c(S) (paper eq. 3, ε = 8.8975)",
              [](const TR& r) { return r.stored.e_cap; }, "E_c"),
          ts("e_cap_overlap", E,
             "the potential of the constant contact force of bridged pairs that overlap (S < 0, so ≤ 0)", "Σ F_c(0) S",
             [](const TR& r) { return r.stored.e_cap_overlap; }),
          ts("e_grav", E, "gravitational energy (0 without gravity)", "Σ m g y",
             [](const TR& r) { return r.stored.e_grav; }),
          ts(
              "e_w", E, "cumulative work of the walls on the system",
              "∫ Σ_j F_j·v_j dt over wall particles j (trapezoid)", [](const TR& r) { return r.sim.ledger().e_w; },
              "E_w (corrected, docs/model.md)"),
          ts(
              "e_bb", E, "cumulative rupture loss", "Σ E_c(S_max) over ruptured bridges",
              [](const TR& r) { return r.sim.ledger().e_bb; }, "E_bb"),
          ts(
              "e_damp_n", E, "cumulative normal dashpot loss", "Σ −½(f_d,old + f_d,new) v_n dt",
              [](const TR& r) { return r.sim.ledger().damp_n; }, "part of E_l"),
          ts(
              "e_damp_t", E, "cumulative tangential dashpot loss", "",
              [](const TR& r) { return r.sim.ledger().damp_t; }, "part of E_l"),
          ts(
              "e_slip", E, "cumulative Coulomb slip loss, incl. the spring energy released when a contact opens",
              "Σ kt ½(ξ_old + ξ_new)(ξ* − ξ_new)", [](const TR& r) { return r.sim.ledger().slip; }, "part of E_l"),
          ts(
              "e_l_direct", E, "cumulative direct losses", "`e_damp_n + e_damp_t + e_slip`",
              [](const TR& r) { return r.sim.ledger().e_l_direct(); }, "E_l, measured"),
          ts(
              "e_l_balance", E, "losses from the energy balance",
              "`e_w + e_bf − Δ(stored) − e_bb`, Δ from t = 0, stored = e_kin + e_el_n + e_el_t + e_cap + e_cap_overlap "
              "+ e_grav",
              [](const TR& r) { return r.e_l_balance; }, "E_l from eq. 4"),
          ts("residual", E, "the integration error of the budget", "`e_l_balance − e_l_direct`",
             [](const TR& r) { return r.e_l_balance - r.sim.ledger().e_l_direct(); }),
          ts("n_contacts", "–", "touching pairs (walls included)", "", [](const TR& r) { return r.stored.n_contacts; }),
          ts("n_bridges", "–", "capillary bridges alive", "", [](const TR& r) { return r.stored.n_bridges; }),
          ts("n_formed", "–", "cumulative bridge formations", "`n_formed − n_ruptured = n_bridges`",
             [](const TR& r) { return r.sim.ledger().formed; }),
          ts("n_ruptured", "–", "cumulative ruptures", "", [](const TR& r) { return r.sim.ledger().ruptured; }),
          ts("max_overlap", "–", "largest overlap over the smaller diameter of its pair", "",
             [](const TR& r) { return r.stored.max_overlap; }),
          with_walls(ts(
              "p1", P,
              "force of the system on the top wall particles along the outward normal of the wall shape, over Lx", "",
              [](const TR& r) { return r.sample.p1; }, "P_1")),
          with_walls(ts(
              "p2", P, "the same for the bottom wall", "", [](const TR& r) { return r.sample.p2; }, "P_2")),
          with_walls(ts(
              "p_cf", P, "wall pressure", "(p1 + p2)/2", [](const TR& r) { return r.sample.p_cf; }, "P_cf")),
          with_stress(ts(
              "p_stress", P, "pressure of the stress tensor (`sxx`, `syy`)", "(Π_xx + Π_yy)/2",
              [](const TR& r) { return r.sample.p_stress; }, "pressure from the Cauchy stress tensor")),
          with_stress(ts("sxx", P, "stress tensor Π, xx (compression positive)",
                         "Π = (1/A)[Σ ℓ⊗F + Σ m v⊗v], ℓ = r_i − r_j for system pairs and centre → contact point for "
                         "wall contacts, A = Lx × gap",
                         [](const TR& r) { return r.sample.sxx; })),
          with_stress(
              ts("sxy", P, "stress tensor Π, xy (symmetrised)", "as `sxx`", [](const TR& r) { return r.sample.sxy; })),
          with_stress(ts("syy", P, "stress tensor Π, yy", "as `sxx`", [](const TR& r) { return r.sample.syy; })),
          with_walls(
              ts("gap", "d̄", "interior height", "C_top − C_bot − d_wall", [](const TR& r) { return r.sample.gap; })),
          wall(
              "top_y", "d̄", "top wall baseline C (y of the endpoints)", true, [](const WallState& w) { return w.base; },
              "C"),
          wall("top_vy", "d̄/τc", "top baseline velocity (servo phases; 0 when fixed)", true,
               [](const WallState& w) { return w.vel; }),
          wall("top_fy", "force", "total vertical force of the system on the top wall", true,
               [](const WallState& w) { return w.force_y; }),
          wall(
              "bottom_y", "d̄", "bottom wall baseline C", false, [](const WallState& w) { return w.base; }, "C"),
          wall("bottom_vy", "d̄/τc", "bottom baseline velocity", false, [](const WallState& w) { return w.vel; }),
          wall("bottom_fy", "force", "total vertical force of the system on the bottom wall", false,
               [](const WallState& w) { return w.force_y; }),
          ts("e_bf", E,
             "cumulative energy brought by bridges formed between disks that do not touch (0 unless "
             "capillary.formation = \"distance\")",
             "Σ [E_c(S) − ½ F_c(S) v_n dt] over those formations", [](const TR& r) { return r.sim.ledger().e_bf; }),
          ts(
              "e_l_paper", E,
              "losses from the paper's balance, which has no e_bf (equal to e_l_balance unless capillary.formation = "
              "\"distance\")",
              "`e_w − Δ(stored) − e_bb`", [](const TR& r) { return r.e_l_balance - r.sim.ledger().e_bf; },
              "E_l of eq. 13 as printed"),
          ts("fixed_fx", "force",
             "total force of the system on the particles of group `fixed` (shear cell: the side walls), x",
             "Σ F_x over the fixed particles (their pair forces: system pairs only, so minus the force of that group "
             "on the system)",
             [](const TR& r) { return group_force(r.sim.particles(), Group::fixed, true); }),
          ts("fixed_fy", "force", "the same, y", "",
             [](const TR& r) { return group_force(r.sim.particles(), Group::fixed, false); }),
          ts("driven_fx", "force",
             "total force of the system on the particles of group `driven` (shear cell: the top and bottom walls), x",
             "Σ F_x over the driven particles",
             [](const TR& r) { return group_force(r.sim.particles(), Group::driven, true); }),
          ts("driven_fy", "force", "the same, y", "",
             [](const TR& r) { return group_force(r.sim.particles(), Group::driven, false); }),
          needing(ts("driven_work", E,
                     "cumulative work of the driven particles on the system (in the shear cell and the particles "
                     "scenario every boundary work, equal to `e_w`; not measured in a Lees–Edwards box, whose "
                     "boundaries are its images)",
                     "particles: Σ −½(F_old + F_new)·v dt over driven particles; shear cell: the walls' −½(F_y,old + "
                     "F_y,new)(y_new − y_old), "
                     "the same trapezoid",
                     [](const TR& r) { return r.sim.scenario().driven_work(); }),
                  kDrivenWork, "runs that measure it: shear cell, particles"),
          box("strain", "–", "Lees–Edwards: the imposed shear strain γ", "Σ Δshift / ly",
              [](const ShearBoxState& b, const Sample&) { return b.strain; }),
          box("shear_rate", "1/τc", "Lees–Edwards: γ̇ of the last step", "Δγ / dt",
              [](const ShearBoxState& b, const Sample&) { return b.shear_rate; }),
          box("box_ly", "d̄", "Lees–Edwards: box height (servo-controlled at constant stress)", "",
              [](const ShearBoxState& b, const Sample&) { return b.ly; }),
          box("mu_eff", "–", "Lees–Edwards: effective friction, shear over normal stress", "−`sxy` / `syy`",
              [](const ShearBoxState&, const Sample& s) { return -s.sxy / s.syy; }),
          box("inertial_number", "–", "Lees–Edwards: I = |γ̇| d̄ sqrt(ρ/p), ρ = 4/π m̄/d̄² (disks), p = `syy`", "",
              [](const ShearBoxState& b, const Sample& s) {
                return std::fabs(b.shear_rate) * std::sqrt(4.0 / std::numbers::pi / s.syy);
              }),
          box("cohesion_number", "–",
              "Lees–Edwards: Co = F_c(0) / (p d̄), F_c(0) of two average disks (0 dry), p = `syy`", "",
              [](const ShearBoxState& b, const Sample& s) { return b.cohesion_force / s.syy; }),
      });
}

using CR = CycleRow;
Column<CR> cm(std::string name, std::string unit, std::string meaning, std::string how, double CR::*m,
              std::string paper = "") {
  return member<CR>(std::move(name), std::move(unit), std::move(meaning), std::move(how), m, std::move(paper));
}
Column<CR> cm(std::string name, std::string unit, std::string meaning, std::string how, std::int64_t CR::*m,
              std::string paper = "") {
  return member<CR>(std::move(name), std::move(unit), std::move(meaning), std::move(how), m, std::move(paper));
}

Schema<CR> make_cycles() {
  const std::string E = "energy", P = "pressure";
  auto phase = computed<CR>("phase", "–", "the phase the cycle belongs to", "",
                            [](const CR& r) { return std::string(phase_name(r.phase)); });
  phase.set = [](CR& r, const std::string& s) { r.phase = phase_from_name(s); };
  return Schema<CR>(
      "cycles.csv",
      {
          identifying(cm("cycle", "–", "cycle number", "", &CR::cycle, "C_n")),
          identifying(phase),
          identifying(cm("start_step", "–", "first step of the cycle", "", &CR::start_step)),
          identifying(cm("end_step", "–", "last step of the cycle", "", &CR::end_step)),
          with_walls(cm("p1", P, "cycle mean of `p1`", "", &CR::p1)),
          with_walls(cm("p2", P, "cycle mean of `p2`", "", &CR::p2)),
          with_walls(cm("p_cf", P, "cycle mean of `p_cf`", "", &CR::p_cf, "P_cf")),
          with_stress(cm("p_stress", P, "cycle mean of `p_stress`", "", &CR::p_stress)),
          with_stress(cm("sxx", P, "cycle mean of `sxx`", "", &CR::sxx)),
          with_stress(cm("sxy", P, "cycle mean of `sxy`", "", &CR::sxy)),
          with_stress(cm("syy", P, "cycle mean of `syy`", "", &CR::syy)),
          with_walls(cm("gap", "d̄", "cycle mean of `gap`", "", &CR::gap)),
          cm("e_w", E, "work of the walls during the cycle", "", &CR::e_w, "E_w"),
          cm("de_kin", E, "change of e_kin over the cycle", "", &CR::de_kin, "ΔE_k"),
          cm("de_el", E, "change of e_el_n + e_el_t", "", &CR::de_el, "ΔE_el"),
          cm("de_cap", E, "change of e_cap + e_cap_overlap", "", &CR::de_cap, "ΔE_c"),
          cm("de_grav", E, "change of e_grav", "", &CR::de_grav),
          cm("e_bb", E, "rupture loss during the cycle", "", &CR::e_bb, "E_bb"),
          cm("e_l_balance", E, "losses from the energy balance",
             "exactly `e_w + e_bf − de_kin − de_el − de_cap − de_grav − e_bb`", &CR::e_l_balance, "E_l"),
          cm("e_l_direct", E, "direct losses of the cycle", "`e_damp_n + e_damp_t + e_slip`", &CR::e_l_direct,
             "E_l, measured"),
          cm("e_diss", E, "dissipated energy", "`e_l_balance + e_bb`", &CR::e_diss, "E_diss"),
          cm("residual", E, "the integration error of the cycle's budget", "`e_l_balance − e_l_direct`", &CR::residual),
          cm("e_damp_n", E, "normal dashpot loss of the cycle", "", &CR::e_damp_n),
          cm("e_damp_t", E, "tangential dashpot loss of the cycle", "", &CR::e_damp_t),
          cm("e_slip", E, "Coulomb slip loss of the cycle", "", &CR::e_slip),
          cm("de_el_n", E, "change of e_el_n", "", &CR::de_el_n),
          cm("de_el_t", E, "change of e_el_t", "", &CR::de_el_t),
          cm("de_kin_rot", E, "change of e_kin_rot", "", &CR::de_kin_rot),
          cm("n_formed", "–", "bridges formed during the cycle", "", &CR::n_formed),
          cm("n_ruptured", "–", "bridges ruptured during the cycle", "", &CR::n_ruptured),
          cm("mean_bridges", "–", "cycle mean of `n_bridges`", "", &CR::mean_bridges),
          cm("mean_contacts", "–", "cycle mean of `n_contacts`", "", &CR::mean_contacts),
          needing(cm("d2min_mean", "d̄²", "mean over the cycle's D²min intervals of the per-particle average of D²min",
                     "", &CR::d2min_mean, "D²_min"),
                  kD2min, kD2minScope),
          cm("e_bf", E,
             "energy brought by bridges formed apart during the cycle (0 unless capillary.formation = \"distance\")",
             "", &CR::e_bf),
          cm("e_l_paper", E, "losses from the paper's balance (no e_bf)",
             "exactly `e_w − de_kin − de_el − de_cap − de_grav − e_bb`", &CR::e_l_paper, "E_l of eq. 13 as printed"),
          needing(
              cm("strain", "–", "Lees–Edwards: the imposed shear strain γ at the end of the cycle", "", &CR::strain),
              kShearBox, kBoxScope),
          needing(cm("shear_rate", "1/τc", "Lees–Edwards: γ̇ of the cycle's last step (steady shear: the imposed rate)",
                     "", &CR::shear_rate),
                  kShearBox, kBoxScope),
          needing(cm("mu_eff", "–", "Lees–Edwards: effective friction of the cycle",
                     "−`sxy` / `syy` of the cycle means", &CR::mu_eff),
                  kShearBox, kBoxScope),
          needing(cm("inertial_number", "–", "Lees–Edwards: inertial number of the cycle",
                     "|`shear_rate`| d̄ sqrt(ρ/p), ρ = 4/π m̄/d̄², p = `syy` (cycle mean)", &CR::inertial_number),
                  kShearBox, kBoxScope),
          needing(cm("cohesion_number", "–", "Lees–Edwards: cohesion number of the cycle",
                     "F_c(0) / (p d̄), p = `syy` (cycle mean); 0 dry", &CR::cohesion_number),
                  kShearBox, kBoxScope),
          cm("e_bb_count", E,
             "the paper's estimate of the rupture loss `e_bb` from the bridge count: one E_c(S_max) per net "
             "decrease of N_b between consecutive samples (compare with the exact `e_bb`)",
             "E_c(S_max; d = 1) × Σ max(0, N_b,k−1 − N_b,k) over the cycle's samples, its start and end the first "
             "and last points; E_c(S_max; d = 1): two disks of the mean diameter d̄ (reduced diameter 1), the "
             "value config.toml lists as \"E_c(S_max) for d = 1\"; 0 dry",
             &CR::e_bb_count, "E_bb (eq. 12: E_c(S_max) × ruptures)"),
      });
}

using EV = BridgeEvent;
Column<EV> evm(std::string name, std::string unit, std::string meaning, std::string how, double EV::*m) {
  return member<EV>(std::move(name), std::move(unit), std::move(meaning), std::move(how), m);
}
Column<EV> evm(std::string name, std::string unit, std::string meaning, std::string how, std::int64_t EV::*m) {
  return member<EV>(std::move(name), std::move(unit), std::move(meaning), std::move(how), m);
}

BridgeEventKind kind_from_name(const std::string& s) {
  for (auto k : {BridgeEventKind::form_contact, BridgeEventKind::form_distance, BridgeEventKind::rupture})
    if (s == bridge_event_kind_name(k)) return k;
  return BridgeEventKind::form_contact;
}

Schema<EV> make_events() {
  auto phase = computed<EV>("phase", "–",
                            "the phase of the step (as in `timeseries.csv`, but the phase the step "
                            "ran in: a run's last step is not `done`)",
                            "", [](const EV& r) { return std::string(phase_name(r.phase)); });
  phase.set = [](EV& r, const std::string& s) { r.phase = phase_from_name(s); };
  auto kind = computed<EV>("kind", "–",
                           "`form_contact` (formed between touching disks), `form_distance` (formed between disks "
                           "apart: capillary.formation = \"distance\") or `rupture`",
                           "", [](const EV& r) { return std::string(bridge_event_kind_name(r.kind)); });
  kind.set = [](EV& r, const std::string& s) { r.kind = kind_from_name(s); };
  return Schema<EV>(
      "events.csv",
      {
          evm("step", "–",
              "the step whose force pass saw the event (0: the initial pass, bridges of pairs touching "
              "at the start)",
              "", &EV::step),
          evm("t", "τc", "time", "step × dt", &EV::t),
          phase,
          evm("cycle", "–", "shear cycle of the step (1-based; 0 before shearing)", "", &EV::cycle),
          evm("alpha", "degree", "shear angle α at the step", "", &EV::alpha),
          kind,
          evm("id_i", "–", "the smaller stable id of the pair (final_state.csv `id`)", "", &EV::id_i),
          evm("id_j", "–", "the larger stable id", "", &EV::id_j),
          evm("x", "d̄",
              "x of the point halfway between the two surfaces on the line of centres (the contact "
              "point of touching disks), in the box",
              "", &EV::x),
          evm("y", "d̄", "its y", "", &EV::y),
          evm("gap", "d̄", "surface separation S at the event (< 0: overlap)",
              "r − (d_i + d_j)/2, r the minimum-image distance", &EV::gap),
          evm("energy", "energy", "the energy the ledger booked for the event",
              "rupture: E_c(S_max) of the pair (Σ over ruptures = `e_bb`); form_distance: E_c(S) − ½ F_c(S) v_n dt "
              "(Σ = `e_bf`); form_contact: 0; the initial pass (step 0): 0, its bridges are in the stored energy at "
              "the start",
              &EV::energy),
          evm("age", "τc",
              "rupture: the bridge's life (from the step it formed; from the start of a run `--from` "
              "for the bridges it started with); formations: 0",
              "(step − birth step) × dt", &EV::age),
          evm("wall", "–",
              "1 when one of the two is not a system particle (a wall of the shear cell, a fixed or "
              "driven particle), else 0",
              "", &EV::wall),
      });
}

using BR = BinRow;
template <class T>
Column<BR> bm(std::string name, std::string unit, std::string meaning, T BR::*m) {
  return member<BR>(std::move(name), std::move(unit), std::move(meaning), "", m);
}

Schema<BR> make_alpha_bins() {
  auto phase = computed<BR>("phase", "–", "the phase of the cycle", "",
                            [](const BR& r) { return std::string(phase_name(r.phase)); });
  phase.set = [](BR& r, const std::string& s) { r.phase = phase_from_name(s); };
  return Schema<BR>(
      "alpha_bins.csv",
      {
          identifying(bm("cycle", "–", "cycle number", &BR::cycle)),
          identifying(phase),
          identifying(bm("branch", "–", "`up` (dα/dt > 0), `down` or `all`", &BR::branch)),
          identifying(bm("bin", "–", "bin number, 0 at −α_m", &BR::bin)),
          bm("alpha_lo", "degree", "lower bin edge", &BR::alpha_lo),
          bm("alpha_hi", "degree", "upper bin edge", &BR::alpha_hi),
          bm("e_bb", "energy", "rupture loss in the bin", &BR::e_bb),
          bm("n_ruptured", "–", "ruptures in the bin", &BR::n_ruptured),
          bm("n_formed", "–", "formations in the bin", &BR::n_formed),
          bm("e_w", "energy", "wall work in the bin", &BR::e_w),
          bm("e_l_direct", "energy", "direct losses in the bin", &BR::e_l_direct),
          needing(bm("d2min_mean", "d̄²", "mean D²min of the intervals centred in the bin", &BR::d2min_mean), kD2min,
                  kD2minScope),
          needing(bm("d2min_n", "–", "number of those intervals", &BR::d2min_n), kD2min, kD2minScope),
          with_walls(bm("p_cf", "pressure", "mean P_cf of the samples in the bin", &BR::p_cf)),
          bm("n_samples", "–", "number of those samples", &BR::n_samples),
          bm("steps", "–", "steps counted in the bin", &BR::steps),
      });
}

using PfR = ProfileRow;
template <class T>
Column<PfR> pm(std::string name, std::string unit, std::string meaning, std::string how, T PfR::*m) {
  return member<PfR>(std::move(name), std::move(unit), std::move(meaning), std::move(how), m);
}

Schema<PfR> make_profiles() {
  auto phase = computed<PfR>("phase", "–", "the phase of the cycle", "",
                             [](const PfR& r) { return std::string(phase_name(r.phase)); });
  phase.set = [](PfR& r, const std::string& s) { r.phase = phase_from_name(s); };
  const std::string share = "the bin's share of the cycle's total (cycles.csv `";
  const std::string kernel =
      "`): each pair's loss of every booked step at its contact point, spread with the kernel; "
      "Σ over the bins = the total; ÷ `area` = the density";
  return Schema<PfR>(
      "profiles.csv",
      {
          identifying(pm("cycle", "–", "cycle number", "", &PfR::cycle)),
          identifying(phase),
          identifying(pm("bin", "–", "bin number, 0 at the bottom", "", &PfR::bin)),
          pm("y_lo", "d̄", "lower bin edge", "bins fixed at the cycle's start", &PfR::y_lo),
          pm("y_hi", "d̄", "upper bin edge", "", &PfR::y_hi),
          pm("y", "d̄", "bin centre", "", &PfR::y),
          pm("area", "d̄²", "the bin's area", "cell width × bin height", &PfR::area),
          pm("e_damp_n", "energy", "normal dashpot loss in the bin", share + "e_damp_n" + kernel, &PfR::e_damp_n),
          pm("e_damp_t", "energy", "tangential dashpot loss in the bin", share + "e_damp_t" + kernel, &PfR::e_damp_t),
          pm("e_slip", "energy", "Coulomb slip loss in the bin", share + "e_slip" + kernel, &PfR::e_slip),
          pm("e_bb", "energy", "bridge rupture loss in the bin", share + "e_bb" + kernel, &PfR::e_bb),
          pm("n_ruptured", "–", "ruptures in the bin (a kernel-weighted count)", share + "n_ruptured" + kernel,
             &PfR::n_ruptured),
          pm("phi", "–", "packing fraction", "system disks' areas spread with the kernel, ÷ `area`, sample mean",
             &PfR::phi),
          pm("vx", "d̄/τc", "velocity x (lab frame)", "mass-weighted over the samples, kernel at the centres", &PfR::vx),
          pm("vy", "d̄/τc", "velocity y", "as `vx`", &PfR::vy),
          pm("shear_rate", "1/τc", "dvx/dy", "central differences of `vx`, one-sided in the edge bins",
             &PfR::shear_rate),
          pm("sxy", "pressure", "shear stress σxy of the bin (the sign of cycles.csv `sxy`)",
             "pairs' virial ½(ℓx Fy + ℓy Fx) at their contact points + Σ m (vx − `vx`)(vy − `vy`) at the centres, "
             "÷ `area`, sample mean",
             &PfR::sxy),
          pm("syy", "pressure", "normal stress σyy of the bin (compression > 0)", "as `sxy` with ℓy Fy, m (vy − `vy`)²",
             &PfR::syy),
          pm("n_samples", "–", "samples of the cycle (`phi`, `vx`, `vy`, `sxy`, `syy`)", "", &PfR::n_samples),
      });
}

using PaR = ProfileAlphaRow;
template <class T>
Column<PaR> pam(std::string name, std::string unit, std::string meaning, std::string how, T PaR::*m) {
  return member<PaR>(std::move(name), std::move(unit), std::move(meaning), std::move(how), m);
}

Schema<PaR> make_profiles_alpha() {
  auto phase = computed<PaR>("phase", "–", "the phase of the cycle", "",
                             [](const PaR& r) { return std::string(phase_name(r.phase)); });
  phase.set = [](PaR& r, const std::string& s) { r.phase = phase_from_name(s); };
  const std::string share = "the bin's share of alpha_bins.csv's row of the same cycle, branch and α bin (`";
  const std::string kernel =
      "`): the losses of the steps booked in that α bin, deposited as in profiles.csv; Σ over the height bins = "
      "that row's value";
  return Schema<PaR>(
      "profiles_alpha.csv",
      {
          identifying(pam("cycle", "–", "cycle number", "", &PaR::cycle)),
          identifying(phase),
          identifying(pam("branch", "–", "`up` (dα/dt > 0) or `down`", "as alpha_bins.csv", &PaR::branch)),
          identifying(pam("alpha_bin", "–", "α bin number, 0 at −α_m", "as alpha_bins.csv `bin`", &PaR::alpha_bin)),
          pam("alpha_lo", "deg", "lower α edge", "", &PaR::alpha_lo),
          pam("alpha_hi", "deg", "upper α edge", "", &PaR::alpha_hi),
          identifying(pam("bin", "–", "height bin number, 0 at the bottom", "the bins of profiles.csv", &PaR::bin)),
          pam("y_lo", "d̄", "lower bin edge", "bins fixed at the cycle's start", &PaR::y_lo),
          pam("y_hi", "d̄", "upper bin edge", "", &PaR::y_hi),
          pam("y", "d̄", "bin centre", "", &PaR::y),
          pam("area", "d̄²", "the bin's area", "cell width × bin height", &PaR::area),
          pam("e_damp_n", "energy", "normal dashpot loss in the bin and α bin",
              "Σ over the branches, α bins and height bins = cycles.csv `e_damp_n`", &PaR::e_damp_n),
          pam("e_damp_t", "energy", "tangential dashpot loss in the bin and α bin", "as `e_damp_n`", &PaR::e_damp_t),
          pam("e_slip", "energy", "Coulomb slip loss in the bin and α bin",
              "e_damp_n + e_damp_t + e_slip: " + share + "e_l_direct" + kernel, &PaR::e_slip),
          pam("e_bb", "energy", "bridge rupture loss in the bin and α bin", share + "e_bb" + kernel, &PaR::e_bb),
          pam("n_ruptured", "–", "ruptures in the bin and α bin (a kernel-weighted count)",
              share + "n_ruptured" + kernel, &PaR::n_ruptured),
      });
}

using PR = ParticleRow;
template <class F>
Column<PR> pc(std::string name, std::string unit, std::string meaning, F get) {
  return computed<PR>(std::move(name), std::move(unit), std::move(meaning), "", get);
}

/// The particle's share of a loss channel (diag/dissipation.hpp), output.dissipation only.
Column<PR> share(std::size_t c, const std::string& what, const std::string& ledger) {
  return needing(computed<PR>(LossShares::kNames[c], "energy",
                              "the particle's share of the " + what +
                                  " since the run's start; Σ over all particles "
                                  "(walls included) = `" +
                                  ledger + "` of timeseries.csv",
                              "Σ over the steps and the particle's pairs of half the pair's loss",
                              [c](const PR& r) {
                                return (*r.shares)[LossShares::kChannels * static_cast<std::size_t>(r.p->id[r.k]) + c];
                              }),
                 kDissipation, "runs with `output.dissipation = true`");
}

Schema<PR> make_final_state() {
  return Schema<PR>("final_state.csv",
                    {
                        pc("id", "–", "particle id (the row of the input, or the builder's order)",
                           [](const PR& r) { return static_cast<std::int64_t>(r.p->id[r.k]); }),
                        pc("x", "d̄", "position x", [](const PR& r) { return r.p->x[r.k]; }),
                        pc("y", "d̄", "position y", [](const PR& r) { return r.p->y[r.k]; }),
                        pc("vx", "d̄/τc", "velocity x", [](const PR& r) { return r.p->vx[r.k]; }),
                        pc("vy", "d̄/τc", "velocity y", [](const PR& r) { return r.p->vy[r.k]; }),
                        pc("omega", "1/τc", "angular velocity", [](const PR& r) { return r.p->omega[r.k]; }),
                        pc("d", "d̄", "diameter", [](const PR& r) { return r.p->d[r.k]; }),
                        pc("group", "–", "`system`, `fixed` or `driven`",
                           [](const PR& r) { return std::string(group_name(r.p->group[r.k])); }),
                        share(0, "normal dashpot loss", "e_damp_n"),
                        share(1, "tangential dashpot loss", "e_damp_t"),
                        share(2, "Coulomb slip loss (with the spring's turn terms)", "e_slip"),
                        share(3, "bridge rupture loss E_c(S_max)", "e_bb"),
                    });
}

template <class Row>
std::string generated_block(const Schema<Row>& s) {
  return "<!-- BEGIN GENERATED COLUMNS: " + s.file() + " (scripts/gen_outputs_doc.sh) -->\n" + s.markdown() +
         "<!-- END GENERATED COLUMNS: " + s.file() + " -->\n";
}

}  // namespace

TimeseriesRow::TimeseriesRow(const Simulation& s, const Sample& smp) : sim(s), sample(smp), stored(s.stored()) {
  const Ledger& L = s.ledger();
  e_l_balance = L.e_w + L.e_bf - (stored.total() - s.stored_at_start().total()) - L.e_bb;
  top = wall(s, WallId::top);
  bottom = wall(s, WallId::bottom);
}

unsigned capabilities(const Simulation& sim) {
  unsigned c = 0;
  if (wall(sim, WallId::top) || wall(sim, WallId::bottom)) c |= kWalls;
  if (shear_box(sim)) c |= kShearBox;
  Sample probe;
  if (std::isfinite(sim.scenario().fill_sample(probe, sim.domain()))) c |= kStressArea;
  if (std::isfinite(sim.scenario().driven_work())) c |= kDrivenWork;
  if (!sim.domain().periodic()) c |= kD2min;
  if (sim.loss_shares().on) c |= kDissipation;
  return c;
}

void add_box_observables(CycleRow& r, const ShearBoxState& b) {
  r.strain = b.strain;
  r.shear_rate = b.shear_rate;
  r.mu_eff = -r.sxy / r.syy;
  r.inertial_number = std::fabs(b.shear_rate) * std::sqrt(4.0 / std::numbers::pi / r.syy);
  r.cohesion_number = b.cohesion_force / r.syy;
}

const Schema<TimeseriesRow>& timeseries_schema() {
  static const Schema<TimeseriesRow> s = make_timeseries();
  return s;
}
const Schema<CycleRow>& cycles_schema() {
  static const Schema<CycleRow> s = make_cycles();
  return s;
}
const Schema<BinRow>& alpha_bins_schema() {
  static const Schema<BinRow> s = make_alpha_bins();
  return s;
}
const Schema<BridgeEvent>& events_schema() {
  static const Schema<BridgeEvent> s = make_events();
  return s;
}
const Schema<ProfileRow>& profiles_schema() {
  static const Schema<ProfileRow> s = make_profiles();
  return s;
}
const Schema<ProfileAlphaRow>& profiles_alpha_schema() {
  static const Schema<ProfileAlphaRow> s = make_profiles_alpha();
  return s;
}
const Schema<ParticleRow>& final_state_schema() {
  static const Schema<ParticleRow> s = make_final_state();
  return s;
}

void final_state_csv(io::Sink& out, const Particles& p, const std::vector<double>* shares, int threads) {
  std::vector<std::size_t> order(p.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return p.id[a] < p.id[b]; });
  const auto s = final_state_schema().subset(shares ? kDissipation : 0u);
  out += s.header();
  io::put_rows(out, order.size(), threads, [&](std::size_t k, io::Sink& q) {
    q += s.row(ParticleRow{&p, order[k], shares});
  });
}

std::string final_state_csv(const Particles& p, const std::vector<double>* shares) {
  return io::text_of([&](io::Sink& s) { final_state_csv(s, p, shares); });
}

std::string outputs_markdown() {
  return generated_block(timeseries_schema()) + "\n" + generated_block(cycles_schema()) + "\n" +
         generated_block(alpha_bins_schema()) + "\n" + generated_block(profiles_schema()) + "\n" +
         generated_block(profiles_alpha_schema()) + "\n" + generated_block(final_state_schema()) + "\n" +
         generated_block(events_schema()) + "\n" +
         "<!-- BEGIN GENERATED COLUMNS: summary.json (scripts/gen_outputs_doc.sh) -->\n" + summary_markdown() +
         "<!-- END GENERATED COLUMNS: summary.json -->\n";
}

}  // namespace wetdem::run

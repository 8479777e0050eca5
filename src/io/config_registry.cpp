// The config registry: every key with its type, default, allowed range, unit and meaning
// (docs/config.md is generated from it), and how its allowed values are described.
#include "io/config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "io/config_internal.hpp"

namespace wetdem::config {

namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

KeyDef real(std::string key, double def, double lo, double hi, bool lo_open, bool hi_open, std::string unit,
            std::string doc) {
  KeyDef k;
  k.key = std::move(key);
  k.type = Type::real;
  k.def = def;
  k.lo = lo;
  k.hi = hi;
  k.has_lo = std::isfinite(lo);
  k.has_hi = std::isfinite(hi);
  k.lo_open = lo_open;
  k.hi_open = hi_open;
  k.unit = std::move(unit);
  k.doc = std::move(doc);
  return k;
}
KeyDef real_derived(std::string key, double lo, double hi, bool lo_open, bool hi_open, std::string unit,
                    std::string doc, std::string derived) {
  KeyDef k = real(std::move(key), 0.0, lo, hi, lo_open, hi_open, std::move(unit), std::move(doc));
  k.def = std::monostate{};
  k.derived = std::move(derived);
  return k;
}
KeyDef integer(std::string key, std::int64_t def, double lo, double hi, std::string unit, std::string doc) {
  KeyDef k;
  k.key = std::move(key);
  k.type = Type::integer;
  k.def = def;
  k.lo = lo;
  k.hi = hi;
  k.has_lo = std::isfinite(lo);
  k.has_hi = std::isfinite(hi);
  k.unit = std::move(unit);
  k.doc = std::move(doc);
  return k;
}
KeyDef boolean(std::string key, bool def, std::string doc) {
  KeyDef k;
  k.key = std::move(key);
  k.type = Type::boolean;
  k.def = def;
  k.doc = std::move(doc);
  return k;
}
KeyDef string(std::string key, std::string def, std::vector<std::string> choices, std::string doc) {
  KeyDef k;
  k.key = std::move(key);
  k.type = Type::string;
  k.def = std::move(def);
  k.choices = std::move(choices);
  k.doc = std::move(doc);
  return k;
}

/// The [lees_edwards] keys (the Lees–Edwards scenario, docs/experiments/lees_edwards.md).
void add_lees_edwards_keys(std::vector<KeyDef>& r) {
  r.push_back(integer("lees_edwards.n_particles", 400, 2, 1e8, "", "number of disks in the periodic box"));
  r.push_back(real("lees_edwards.d_min", 0.8, 0.0, 10.0, true, false, "d̄", "smallest diameter (uniform in [d_min, d_max])"));
  r.push_back(real("lees_edwards.d_max", 1.2, 0.0, 10.0, true, false, "d̄", "largest diameter"));
  r.push_back(real("lees_edwards.phi_init", 0.45, 0.0, 0.55, true, false, "",
                   "packing fraction of the random initial placement (the box is then compressed to p_target)"));
  r.push_back(real("lees_edwards.aspect", 0.6, 0.05, 20.0, false, false, "",
                   "lx/ly of the initial box (the compression shortens ly: 0.6 gives a box about square)"));
  r.push_back(string("lees_edwards.mode", "steady", {"steady", "oscillatory"},
                     "steady shear at shear_rate, or oscillatory: γ(t) = amplitude sin(2πt/period)"));
  r.push_back(real("lees_edwards.shear_rate", 1e-3, -10.0, 10.0, false, false, "1/τc", "γ̇ of the steady mode (≠ 0)"));
  r.push_back(real("lees_edwards.amplitude", 0.1, 0.0, 100.0, true, false, "", "strain amplitude γ0 of the oscillatory mode"));
  r.push_back(real("lees_edwards.period", 2000.0, 0.0, inf, true, false, "τc", "period of the oscillatory mode (one cycle)"));
  r.push_back(real("lees_edwards.window", 0.5, 0.0, 1e6, true, false, "",
                   "strain per cycle of the steady mode (the statistics of cycles.csv run over these windows)"));
  r.push_back(string("lees_edwards.normal", "stress", {"stress", "volume"},
                     "while shearing: constant normal stress (the box height servo-controlled to p_target) or constant volume"));
  r.push_back(real("lees_edwards.p_target", 0.1, 0.0, 10.0, true, false, "m̄/τc²", "normal stress p_yy: the compression's target and, with normal = \"stress\", the shear's"));
  r.push_back(real("lees_edwards.servo_damping", 1.0, 0.0, 1e9, true, false, "m̄/(d̄ τc)",
                   "box-height servo: d ly/dt = (p_yy − p_target) / servo_damping"));
  r.push_back(real("lees_edwards.compress_max_time", 5000.0, 0.0, inf, true, false, "τc", "the compression stops here even if not at rest"));
  r.push_back(real("lees_edwards.compress_ke_tol", 1e-7, 0.0, inf, true, false, "m̄d̄²/τc² per particle",
                   "at rest when the kinetic energy per particle is below this ..."));
  r.push_back(real("lees_edwards.compress_p_tol", 0.01, 0.0, 1.0, true, true, "", "... and p_yy is within this fraction of p_target ..."));
  r.push_back(real("lees_edwards.compress_hold_time", 20.0, 0.0, inf, false, false, "τc", "... continuously for this long"));
  r.push_back(integer("lees_edwards.settle_cycles", 1, 0, 1e6, "cycles", "cycles (steady: strain windows) sheared before measuring"));
  r.push_back(integer("lees_edwards.measure_cycles", 4, 1, 1e6, "cycles", "measured cycles (steady: strain windows); then the run ends"));
}

std::vector<KeyDef> make_registry() {
  std::vector<KeyDef> r;
  // [scenario]
  r.push_back(string("scenario.type", "shear_cell", {"shear_cell", "particles", "lees_edwards"},
                     "what to simulate: the paper's shear cell, particles read from [particles] file, or a Lees–Edwards periodic box ([lees_edwards])"));
  r.push_back(integer("scenario.seed", 1, 0, 9.2e18, "", "random seed: diameters, initial velocities (a run is reproducible from it)"));
  // [particles]
  r.push_back(string("particles.file", "", {},
                     "CSV with columns x,y,vx,vy,omega,d,group (group: system|fixed|driven); relative to the config file"));
  // [domain]
  r.push_back(boolean("domain.periodic_x", false, "periodic in x (particles scenario only; box [xlo, xhi))"));
  r.push_back(boolean("domain.periodic_y", false, "periodic in y (particles scenario only; box [ylo, yhi))"));
  r.push_back(real("domain.xlo", 0.0, -inf, inf, false, false, "d̄", "periodic box, lower x"));
  r.push_back(real("domain.xhi", 0.0, -inf, inf, false, false, "d̄", "periodic box, upper x"));
  r.push_back(real("domain.ylo", 0.0, -inf, inf, false, false, "d̄", "periodic box, lower y"));
  r.push_back(real("domain.yhi", 0.0, -inf, inf, false, false, "d̄", "periodic box, upper y"));
  r.push_back(real("domain.area", 0.0, 0.0, 1e15, false, false, "d̄²",
                   "area A of the stress tensor (sxx, sxy, syy, p_stress) for a box that is open or periodic in one "
                   "direction only (particles scenario; 0 = none: those columns are nan); a box periodic in x and y "
                   "uses its own area (xhi − xlo)(yhi − ylo) and refuses this key"));
  // [material]
  r.push_back(real("material.kn", 4000.0, 0.0, 1e9, true, false, "m̄g/d̄",
                   "normal spring constant in the paper's units; sets τc, hence g and σ in simulation units "
                   "(in simulation units the spring is always π²/2)"));
  r.push_back(real("material.restitution", 0.5, 0.0, 1.0, true, false, "",
                   "coefficient of restitution e of a pair of average particles; sets ηn (docs/model.md)"));
  r.push_back(real_derived("material.mu", 0.0, 10.0, false, false, "", "Coulomb friction coefficient",
                           "0.25 when capillary.enabled, else 0.29 (paper: μ_wet, μ_dry)"));
  r.push_back(real("material.kt_over_kn", 6.0 / 7.0, 0.0, 10.0, true, false, "",
                   "tangential / normal spring constant (6/7: Mindlin, Poisson ratio 0.25)"));
  r.push_back(real("material.eta_t_over_eta_n", 1.0, 0.0, 10.0, false, false, "",
                   "tangential / normal damping rate (paper: ηt = ηn)"));
  r.push_back(string("material.normal_law", "linear", {"linear"},
                     "normal force law: linear (spring kn x and dashpot −ηn m̄ v_n); docs/model.md §2.1"));
  r.push_back(string("material.slip_rule", "scaled", {"scaled", "luding", "untruncated"},
                     "spring update while sliding: scaled (spring and dashpot scaled to the cap), luding "
                     "(LAMMPS: kt ξ = −(F_t + ηt m̄ v_t)) or untruncated (the spring is never shortened, the "
                     "force only capped: the paper's appendix read literally); docs/model.md §2.4"));
  r.push_back(string("material.friction_normal", "contact", {"contact", "net"},
                     "normal force of the Coulomb cap μ|F_n|: the contact force (the paper's appendix) or the net "
                     "normal force, contact minus capillary attraction; docs/model.md §2.3"));
  r.push_back(string("material.mass_scaling", "d2", {"d2", "d3"}, "particle mass ∝ d² (disks) or ∝ d³ (spheres); m(d̄) = 1"));
  // [time]
  r.push_back(real("time.dt", 0.02, 0.0, 0.2, true, false, "τc", "time step (paper 0.02 = 1/50 of a collision)"));
  r.push_back(real("time.t_end", 0.0, 0.0, inf, false, false, "τc",
                   "end time (particles scenario: required; shear_cell: 0 = the protocol decides, > 0 a hard limit)"));
  // [physics]
  r.push_back(boolean("physics.gravity", false, "gravity along −y, g = π²/(2 kn) in simulation units (paper: unspecified)"));
  // [capillary]
  r.push_back(boolean("capillary.enabled", true, "capillary bridges (wet) or not (dry)"));
  r.push_back(real("capillary.volume", 7.4e-3, 0.0, 1.0, true, true, "d̄³", "liquid volume of every bridge"));
  r.push_back(real("capillary.contact_angle_deg", 12.0, 0.0, 90.0, false, true, "degree", "contact angle θ"));
  r.push_back(real("capillary.surface_tension", 0.072, 0.0, 10.0, true, false, "N/m", "surface tension σ̄ (water 0.072)"));
  r.push_back(string("capillary.rupture", "willett", {"willett", "paper_printed", "paper_corrected", "lian"},
                     "rupture distance S_max formula (docs/model.md)"));
  r.push_back(boolean("capillary.wall_bridges", true, "bridges between system and wall particles"));
  r.push_back(string("capillary.formation", "contact", {"contact", "distance"},
                     "a bridge forms when two disks touch and lives until S > S_max (contact: the paper, with "
                     "hysteresis) or exists whenever S ≤ S_max (distance: no hysteresis); docs/model.md §3.3"));
  // [physical]
  r.push_back(real("physical.diameter", 5e-4, 0.0, 1.0, true, false, "m", "physical mean diameter d̄ (sets σ in simulation units)"));
  r.push_back(real("physical.density", 2500.0, 0.0, 1e5, true, false, "kg/m³", "particle density (glass 2500)"));
  r.push_back(real("physical.g", 9.81, 0.0, 1e3, true, false, "m/s²", "gravitational acceleration (enters τc)"));
  // [shear_cell]
  r.push_back(real("shear_cell.lx", 47.0, 4.0, 1e6, false, false, "d̄", "initial box width between the side walls"));
  r.push_back(real("shear_cell.ly", 17.0, 3.0, 1e6, false, false, "d̄", "initial box height between the top and bottom walls"));
  r.push_back(real("shear_cell.d_min", 0.8, 0.0, 10.0, true, false, "d̄", "smallest system particle diameter"));
  r.push_back(real("shear_cell.d_max", 1.2, 0.0, 10.0, true, false, "d̄", "largest system particle diameter"));
  r.push_back(real("shear_cell.wall_d", 1.0, 0.0, 10.0, true, false, "d̄", "diameter of the wall particles"));
  r.push_back(real("shear_cell.wall_spacing", 1.0, 0.0, 10.0, true, false, "d̄",
                   "centre distance of neighbouring wall particles (≤ wall_d: no gaps)"));
  r.push_back(real("shear_cell.grid_spacing", 0.0, 0.0, 10.0, false, false, "d̄", "initial grid spacing (0 = d_max)"));
  r.push_back(real("shear_cell.init_speed", 0.1, 0.0, 10.0, false, false, "d̄/τc", "initial velocity components uniform in ±init_speed"));
  r.push_back(integer("shear_cell.n_particles", 0, 0, 1e9, "", "number of system particles (0 = fill the grid)"));
  r.push_back(string("shear_cell.packing", "", {},
                     "CSV of the system particles (columns x,y,vx,vy,omega,d,group as particles.file, every row "
                     "group = system; relative to the config file) placed inside the cell instead of the generated "
                     "grid; the walls are still built from lx, ly, wall_d, wall_spacing (empty = generate the pack)"));
  add_lees_edwards_keys(r);
  // [walls]
  r.push_back(real("walls.mass", 0.0, 0.0, 1e12, false, false, "m̄", "mass of a servo-driven wall (0 = number of its particles)"));
  r.push_back(real("walls.damping", 1.0, 0.0, 1e6, false, false, "1/τc", "servo wall damping rate: force −damping·mass·velocity"));
  // [protocol]
  r.push_back(real("protocol.p_init", 0.2, 0.0, 10.0, true, false, "m̄/τc² (force per unit wall length)", "confining pressure P_init (force per unit wall length)"));
  r.push_back(real("protocol.period", 2000.0, 0.0, inf, true, false, "τc",
                   "shear period T (paper: 6.573e4; the default is shortened for a one-minute run)"));
  r.push_back(real("protocol.alpha_max_deg", 4.0, 0.0, 30.0, true, true, "degree", "largest shear angle α_m"));
  r.push_back(string("protocol.first_direction", "up", {"up", "down"},
                     "direction of the first quarter cycle: up (α rises to +α_m first, the paper) or down"));
  r.push_back(real("protocol.compress_max_time", 5000.0, 0.0, inf, true, false, "τc", "compression stops here even if not at rest"));
  r.push_back(real("protocol.compress_ke_tol", 1e-8, 0.0, inf, true, false, "m̄d̄²/τc² per particle",
                   "at rest when the kinetic energy per system particle is below this"));
  r.push_back(real("protocol.compress_v_tol", 1e-4, 0.0, inf, true, false, "d̄/τc", "... and both wall speeds are below this"));
  r.push_back(real("protocol.compress_p_tol", 0.01, 0.0, 1.0, true, false, "", "... and both wall pressures are within this fraction of P_init"));
  r.push_back(real("protocol.compress_hold_time", 20.0, 0.0, inf, false, false, "τc", "... continuously for this long"));
  r.push_back(integer("protocol.servo_min_cycles", 1, 0, 1e6, "cycles", "phase A (top wall under P_init): at least this many cycles"));
  r.push_back(integer("protocol.servo_max_cycles", 2, 0, 1e6, "cycles", "phase A: at most this many cycles"));
  r.push_back(real("protocol.servo_tol", 2e-3, 0.0, 1.0, true, false, "",
                   "phase A ends when the cycle-mean gap changes by less than this fraction"));
  r.push_back(integer("protocol.fixed_min_cycles", 1, 0, 1e6, "cycles", "phase B (both baselines fixed): at least this many cycles"));
  r.push_back(integer("protocol.fixed_max_cycles", 2, 0, 1e6, "cycles", "phase B: at most this many cycles"));
  r.push_back(real("protocol.fixed_tol", 0.02, 0.0, 1.0, true, false, "",
                   "phase B ends when the cycle-mean stress-tensor pressure changes by less than this fraction"));
  r.push_back(integer("protocol.measure_cycles", 3, 1, 1e6, "cycles", "cycles averaged for the statistics (paper: 15)"));
  // [analysis]
  r.push_back(integer("analysis.sample_every", 10, 1, 1e9, "steps", "steps between samples of pressures and counts"));
  r.push_back(real("analysis.d2min_interval", 1.0 / 72.0, 0.0, 0.5, true, false, "T",
                   "D²min interval as a fraction of the period (1/72: ≥ 2 intervals in every α bin)"));
  r.push_back(real("analysis.d2min_radius", 2.5, 0.0, 100.0, true, false, "d_ave", "D²min neighbourhood radius"));
  r.push_back(integer("analysis.alpha_bins", 9, 1, 1000, "", "number of equal α bins over [−α_m, α_m] (paper: 9)"));
  // [output]
  r.push_back(integer("output.every", 1000, 1, 9.2e18, "steps", "steps between timeseries.csv rows"));
  r.push_back(integer("output.snapshot_every", 0, 0, 9.2e18, "steps", "steps between snapshots (0 = none)"));
  r.push_back(boolean("output.final_snapshot", true, "write a snapshot of the last step even when snapshot_every = 0 (for wetdem render)"));
  r.push_back(string("output.snapshot_format", "vtp", {"vtp", "lammps", "both"}, "snapshot format: VTK PolyData, LAMMPS dump, or both"));
  r.push_back(boolean("output.h5md", false,
                      "also write every snapshot's particles (position, velocity, force, spin) to OUT/trajectory.h5 in the H5MD 1.1 layout (needs a build with libhdf5-dev)"));
  r.push_back(boolean("output.gsd", false,
                      "also write every snapshot (positions, velocities, diameters, a type per group, the ledger and stored energies as log data) to OUT/trajectory.gsd in HOOMD's GSD format (OVITO, freud, gsd)"));
  r.push_back(string("output.vtk_encoding", "ascii", {"ascii", "base64"},
                     "data encoding of the .vtp snapshots: ascii text (default), or base64 (VTK inline binary: exact bits, about 25% smaller and much faster to read for large packs)"));
  r.push_back(boolean("output.progress", true, "progress lines on the terminal (also --quiet)"));
  // [neighbor]
  r.push_back(real("neighbor.skin", 0.3, 0.0, 10.0, true, false, "d̄", "Verlet skin: rebuild after a particle moved skin/2"));
  r.push_back(boolean("neighbor.sort", true, "sort particles by cell at rebuilds (memory locality)"));
  // [checkpoint]
  r.push_back(integer("checkpoint.every", 500000, 0, 9.2e18, "steps", "steps between checkpoints (0 = only at the end and on signals)"));
  // [health]
  r.push_back(integer("health.check_every", 100, 1, 1e9, "steps", "steps between numerical health checks"));
  r.push_back(real("health.max_overlap", 0.4, 0.0, 1.0, true, false, "d",
                   "stop if an overlap exceeds this fraction of the smaller diameter (wet packs at P_init = 0.4 reach 0.35)"));
  return r;
}

}  // namespace

const std::vector<KeyDef>& registry() {
  static const std::vector<KeyDef> r = make_registry();
  return r;
}

const KeyDef* find_key(const std::string& key) {
  for (const auto& k : registry())
    if (k.key == key) return &k;
  return nullptr;
}

std::string type_name(Type t) {
  switch (t) {
    case Type::boolean: return "a boolean (true/false)";
    case Type::integer: return "a whole number";
    case Type::real: return "a number";
    case Type::string: return "a string";
  }
  return "?";
}

std::string allowed(const KeyDef& k) {
  if (k.type == Type::boolean) return "true or false";
  if (k.type == Type::string) {
    if (k.choices.empty()) return "any string";
    std::string s = "one of ";
    for (std::size_t i = 0; i < k.choices.size(); ++i) s += (i ? ", " : "") + ("\"" + k.choices[i] + "\"");
    return s;
  }
  if (!k.has_lo && !k.has_hi) return "any finite number";
  auto num = [&](double v) { return k.type == Type::integer ? fmt::format("{}", static_cast<std::int64_t>(v)) : fmt::format("{}", v); };
  std::string lo = k.has_lo ? (k.lo_open ? "(" : "[") + num(k.lo) : "(-inf";
  std::string hi = k.has_hi ? num(k.hi) + (k.hi_open ? ")" : "]") : "inf)";
  return lo + ", " + hi;
}

namespace detail {

std::vector<std::string> sections() {
  std::vector<std::string> out;
  for (const auto& k : registry()) {
    const std::string sec = k.key.substr(0, k.key.find('.'));
    if (std::find(out.begin(), out.end(), sec) == out.end()) out.push_back(sec);
  }
  return out;
}

bool is_section(const std::string& s) {
  const auto all = sections();
  return std::find(all.begin(), all.end(), s) != all.end();
}

std::string section_list() {
  std::string out;
  for (const auto& s : sections()) out += (out.empty() ? "" : ", ") + ("[" + s + "]");
  return out;
}

std::string suggest_section(const std::string& s) {
  if (s.size() > 64) return "";
  std::size_t best = 1000;
  std::string out;
  for (const auto& c : sections()) {
    const std::size_t d = edit_distance(s, c);
    if (d < best) {
      best = d;
      out = c;
    }
  }
  return best <= 3 ? out : "";
}

}  // namespace detail

}  // namespace wetdem::config

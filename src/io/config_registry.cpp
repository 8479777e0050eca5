// The config registry: io's keys (the common sections) with their type, default, allowed
// range, unit and meaning, the scenario types' keys placed among them (docs/config.md is
// generated from the whole), and how allowed values are described.
#include "io/config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/error.hpp"
#include "io/config_internal.hpp"

namespace wetdem::config {

namespace key {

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
KeyDef boolean_derived(std::string key, std::string doc, std::string derived) {
  KeyDef k = boolean(std::move(key), false, std::move(doc));
  k.def = std::monostate{};
  k.derived = std::move(derived);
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

}  // namespace key

namespace {

using namespace key;

/// io's own keys: the common sections, in the order `wetdem config` prints them (the
/// scenario types' sections are placed among them by Registry). scenario.type's choices
/// and doc are the registered types'.
std::vector<KeyDef> base_keys() {
  std::vector<KeyDef> r;
  // [scenario]
  r.push_back(string("scenario.type", "", {}, "what to simulate"));
  r.push_back(integer("scenario.seed", 1, 0, 9.2e18, "",
                      "random seed: diameters, initial velocities (a run is reproducible from it)"));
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
  r.push_back(
      string("material.mass_scaling", "d2", {"d2", "d3"}, "particle mass ∝ d² (disks) or ∝ d³ (spheres); m(d̄) = 1"));
  // [time]
  r.push_back(real("time.dt", 0.02, 0.0, 0.2, true, false, "τc", "time step (paper 0.02 = 1/50 of a collision)"));
  r.push_back(real("time.t_end", 0.0, 0.0, inf, false, false, "τc",
                   "end time (particles scenario: required; shear_cell: 0 = the protocol decides, > 0 a hard limit)"));
  // [physics]
  r.push_back(
      boolean("physics.gravity", false, "gravity along −y, g = π²/(2 kn) in simulation units (paper: unspecified)"));
  // [capillary]
  r.push_back(boolean("capillary.enabled", true, "capillary bridges (wet) or not (dry)"));
  r.push_back(real("capillary.volume", 7.4e-3, 0.0, 1.0, true, true, "d̄³", "liquid volume of every bridge"));
  r.push_back(real("capillary.contact_angle_deg", 12.0, 0.0, 90.0, false, true, "degree", "contact angle θ"));
  r.push_back(
      real("capillary.surface_tension", 0.072, 0.0, 10.0, true, false, "N/m", "surface tension σ̄ (water 0.072)"));
  r.push_back(string("capillary.rupture", "willett", {"willett", "paper_printed", "paper_corrected", "lian"},
                     "rupture distance S_max formula (docs/model.md)"));
  r.push_back(boolean("capillary.wall_bridges", true, "bridges between system and wall particles"));
  r.push_back(string("capillary.formation", "contact", {"contact", "distance"},
                     "a bridge forms when two disks touch and lives until S > S_max (contact: the paper, with "
                     "hysteresis) or exists whenever S ≤ S_max (distance: no hysteresis); docs/model.md §3.3"));
  // [physical]
  r.push_back(real("physical.diameter", 5e-4, 0.0, 1.0, true, false, "m",
                   "physical mean diameter d̄ (sets σ in simulation units)"));
  r.push_back(real("physical.density", 2500.0, 0.0, 1e5, true, false, "kg/m³", "particle density (glass 2500)"));
  r.push_back(real("physical.g", 9.81, 0.0, 1e3, true, false, "m/s²", "gravitational acceleration (enters τc)"));
  // [analysis]
  r.push_back(integer("analysis.sample_every", 10, 1, 1e9, "steps", "steps between samples of pressures and counts"));
  r.push_back(real("analysis.d2min_interval", 1.0 / 72.0, 0.0, 0.5, true, false, "T",
                   "D²min interval as a fraction of the period (1/72: ≥ 2 intervals in every α bin)"));
  r.push_back(real("analysis.d2min_radius", 2.5, 0.0, 100.0, true, false, "d_ave", "D²min neighbourhood radius"));
  r.push_back(integer("analysis.alpha_bins", 9, 1, 1000, "", "number of equal α bins over [−α_m, α_m] (paper: 9)"));
  // [output]
  r.push_back(integer("output.every", 1000, 1, 9.2e18, "steps", "steps between timeseries.csv rows"));
  r.push_back(integer("output.snapshot_every", 0, 0, 9.2e18, "steps", "steps between snapshots (0 = none)"));
  r.push_back(boolean("output.final_snapshot", true,
                      "write a snapshot of the last step even when snapshot_every = 0 (for wetdem render)"));
  r.push_back(string("output.snapshot_format", "vtp", {"vtp", "lammps", "both"},
                     "snapshot format: VTK PolyData, LAMMPS dump, or both"));
  r.push_back(boolean("output.h5md", false,
                      "also write every snapshot's particles (position, velocity, force, spin) to OUT/trajectory.h5 in "
                      "the H5MD 1.1 layout (needs a build with libhdf5-dev)"));
  r.push_back(boolean("output.gsd", false,
                      "also write every snapshot (positions, velocities, diameters, a type per group, the ledger and "
                      "stored energies as log data) to OUT/trajectory.gsd in HOOMD's GSD format (OVITO, freud, gsd)"));
  r.push_back(string("output.vtk_encoding", "ascii", {"ascii", "base64"},
                     "data encoding of the .vtp snapshots: ascii text (default), or base64 (VTK inline binary: exact "
                     "bits, about 25% smaller and much faster to read for large packs)"));
  r.push_back(boolean("output.progress", true, "progress lines on the terminal (also --quiet)"));
  r.push_back(boolean_derived("output.events",
                              "write OUT/events.csv: one row per bridge formation and rupture, with the energy the "
                              "ledger booked for it (docs/outputs.md)",
                              "true for the scenario types whose bridge events are rare (shear_cell, lees_edwards), "
                              "false otherwise (particles)"));
  r.push_back(boolean("output.dissipation", false,
                      "each particle's share of every loss (half of each pair's, per ledger channel, cumulative "
                      "from the run's start: d_damp_n, d_damp_t, d_slip, d_bb in final_state.csv, the snapshots "
                      "and the Python views) and each current contact's own losses in the contact tables "
                      "(docs/outputs.md)"));
  r.push_back(boolean("output.profiles", false,
                      "write OUT/profiles.csv: per cycle (or window, profiles.every), the losses, ruptures, packing "
                      "fraction and velocity across "
                      "the height, coarse-grained over [profiles] bins (docs/dissipation.md, Fields)"));
  // [profiles]
  r.push_back(integer("profiles.bins", 24, 1, 100000, "", "number of equal bins across the cell's height"));
  r.push_back(string("profiles.kernel", "gaussian", {"gaussian", "box"},
                     "coarse-graining kernel in y (and x, profiles.map): a Gaussian truncated at 3σ, or a box; each "
                     "deposit's bin weights "
                     "are the kernel's integrals over the bins, renormalised to sum to one"));
  r.push_back(real("profiles.width", 0.5, 0.0, 1.0, true, false, "d̄",
                   "kernel width: the Gaussian's σ or the box's half width (≤ 1 d̄: a loss lies within one d̄)"));
  r.push_back(boolean("profiles.alpha", false,
                      "also write OUT/profiles_alpha.csv: the loss profiles per α bin (analysis.alpha_bins) and "
                      "branch of each cycle; scenarios whose wall has no α (lees_edwards, particles) refuse it"));
  r.push_back(boolean("profiles.map", false,
                      "also write the x × y maps OUT/maps/cycle_NNNNNN.vti (VTK ImageData, one per cycle or window) "
                      "and OUT/maps.pvd: losses, ruptures, packing fraction, velocity, same kernel in x"));
  r.push_back(integer("profiles.map_bins_x", 0, 0, 100000, "",
                      "number of equal map bins across x (0: cells as wide as the height bins are tall)"));
  r.push_back(integer("profiles.sample_every", 100, 1, 1e9, "steps",
                      "steps between the profiles' samples of packing fraction, velocity and stress (the losses "
                      "are summed every step)"));
  r.push_back(integer("profiles.every", 0, 0, 9.2e18, "steps",
                      "steps per profile window in a scenario without cycles (particles; 0: none, and "
                      "output.profiles is refused there); scenarios with cycles refuse a value > 0"));
  // [neighbor]
  r.push_back(
      real("neighbor.skin", 0.3, 0.0, 10.0, true, false, "d̄", "Verlet skin: rebuild after a particle moved skin/2"));
  r.push_back(boolean("neighbor.sort", true, "sort particles by cell at rebuilds (memory locality)"));
  // [checkpoint]
  r.push_back(integer("checkpoint.every", 500000, 0, 9.2e18, "steps",
                      "steps between checkpoints (0 = only at the end and on signals)"));
  // [health]
  r.push_back(integer("health.check_every", 100, 1, 1e9, "steps", "steps between numerical health checks"));
  r.push_back(
      real("health.max_overlap", 0.4, 0.0, 1.0, true, false, "d",
           "stop if an overlap exceeds this fraction of the smaller diameter (wet packs at P_init = 0.4 reach 0.35)"));
  return r;
}

std::string section_of(const std::string& key) {
  return key.substr(0, key.find('.'));
}

}  // namespace

Registry::Registry(const std::vector<TypeChoice>& scenario_types, const std::vector<KeyBlock>& blocks)
    : keys_(base_keys()) {
  for (KeyDef& k : keys_) {
    if (k.key != "scenario.type") continue;
    // "what to simulate: A, B, or C"
    for (std::size_t i = 0; i < scenario_types.size(); ++i) {
      k.choices.push_back(scenario_types[i].name);
      const bool last = i + 1 == scenario_types.size();
      k.doc += (i == 0 ? ": " : last ? (i == 1 ? " or " : ", or ") : ", ") + scenario_types[i].doc;
    }
    k.def = scenario_types.empty() ? std::string() : scenario_types.front().name;
  }
  for (const KeyBlock& b : blocks) {
    const auto at =
        std::find_if(keys_.begin(), keys_.end(), [&](const KeyDef& k) { return section_of(k.key) == b.before; });
    if (at == keys_.end())
      throw RuntimeError(fmt::format("config keys: a block of keys goes before [{}], which is no section", b.before));
    for (const KeyDef& k : b.keys)
      if (std::any_of(keys_.begin(), keys_.end(),
                      [&](const KeyDef& o) { return section_of(o.key) == section_of(k.key); }))
        throw RuntimeError(
            fmt::format("config keys: '{}' is added to [{}], a section that exists already", k.key, section_of(k.key)));
    keys_.insert(at, b.keys.begin(), b.keys.end());
  }
  for (std::size_t i = 0; i < keys_.size(); ++i) {
    const std::string& key = keys_[i].key;
    if (key.find('.') == std::string::npos || !index_.emplace(key, i).second)
      throw RuntimeError(fmt::format("config keys: '{}' is {}", key,
                                     key.find('.') == std::string::npos ? "not section.name" : "defined twice"));
    const std::string sec = section_of(key);
    if (sections_.empty() || sections_.back() != sec) {
      if (is_section(sec)) throw RuntimeError(fmt::format("config keys: the keys of [{}] are not together", sec));
      sections_.push_back(sec);
    }
  }
}

const KeyDef* Registry::find(const std::string& key) const {
  const auto it = index_.find(key);
  return it == index_.end() ? nullptr : &keys_[it->second];
}

bool Registry::is_section(const std::string& s) const {
  return std::find(sections_.begin(), sections_.end(), s) != sections_.end();
}

const Registry& Tree::registry() const {
  if (!keys_) throw RuntimeError("internal: a config tree made without its keys (make it with wetdem::config_tree())");
  return *keys_;
}

std::string type_name(Type t) {
  switch (t) {
    case Type::boolean:
      return "a boolean (true/false)";
    case Type::integer:
      return "a whole number";
    case Type::real:
      return "a number";
    case Type::string:
      return "a string";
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
  auto num = [&](double v) {
    return k.type == Type::integer ? fmt::format("{}", static_cast<std::int64_t>(v)) : fmt::format("{}", v);
  };
  std::string lo = k.has_lo ? (k.lo_open ? "(" : "[") + num(k.lo) : "(-inf";
  std::string hi = k.has_hi ? num(k.hi) + (k.hi_open ? ")" : "]") : "inf)";
  return lo + ", " + hi;
}

namespace detail {

std::string section_list(const Registry& keys) {
  std::string out;
  for (const auto& s : keys.sections()) out += (out.empty() ? "" : ", ") + ("[" + s + "]");
  return out;
}

std::string suggest_section(const Registry& keys, const std::string& s) {
  if (s.size() > 64) return "";
  std::size_t best = 1000;
  std::string out;
  for (const auto& c : keys.sections()) {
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

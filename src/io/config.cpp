#include "io/config.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#define TOML_EXCEPTIONS 1
#include <toml++/toml.h>

#include "core/error.hpp"

namespace wetdem::config {

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> prev(b.size() + 1), cur(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) prev[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j)
      cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + (a[i - 1] == b[j - 1] ? 0 : 1)});
    std::swap(prev, cur);
  }
  return prev[b.size()];
}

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

std::vector<KeyDef> make_registry() {
  std::vector<KeyDef> r;
  // [scenario]
  r.push_back(string("scenario.type", "shear_cell", {"shear_cell", "particles"},
                     "what to simulate: the paper's shear cell, or particles read from [particles] file"));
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
  // [material]
  r.push_back(real("material.kn", 4000.0, 0.0, 1e9, true, false, "m̄g/d̄",
                   "normal spring constant in the paper's units; sets τc, hence g and σ in simulation units "
                   "(in simulation units the spring is always π²/2)"));
  r.push_back(real("material.restitution", 0.5, 0.0, 1.0, true, false, "",
                   "coefficient of restitution e of a pair of average particles; sets ηn (SPEC §2)"));
  r.push_back(real_derived("material.mu", 0.0, 10.0, false, false, "", "Coulomb friction coefficient",
                           "0.25 when capillary.enabled, else 0.29 (paper: μ_wet, μ_dry)"));
  r.push_back(real("material.kt_over_kn", 6.0 / 7.0, 0.0, 10.0, true, false, "",
                   "tangential / normal spring constant (6/7: Mindlin, Poisson ratio 0.25)"));
  r.push_back(real("material.eta_t_over_eta_n", 1.0, 0.0, 10.0, false, false, "",
                   "tangential / normal damping rate (paper: ηt = ηn)"));
  r.push_back(string("material.slip_rule", "scaled", {"scaled", "luding"},
                     "spring update while sliding: scaled (spring and dashpot scaled to the cap) or luding "
                     "(LAMMPS: kt ξ = −(F_t + ηt m̄ v_t)); docs/model.md"));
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
                     "rupture distance S_max formula (SPEC §3, docs/model.md)"));
  r.push_back(boolean("capillary.wall_bridges", true, "bridges between system and wall particles"));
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

std::string fmt_real(double v) {
  if (v == std::floor(v) && std::fabs(v) < 1e15) return fmt::format("{:.1f}", v);
  return fmt::format("{}", v);  // shortest round-trip representation
}

std::string where(const toml::source_region& src, const std::string& source_name) {
  if (src.begin.line == 0) return source_name;
  return fmt::format("{}:{}", source_name, src.begin.line);
}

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

/// Where TOML text has a non-ASCII byte outside strings and comments (where TOML 1.0
/// never allows one): 0 if nowhere, else the 1-based line (and `column`). Reliable for a
/// document that is valid TOML once its non-ASCII bytes are masked (see safe_parse).
std::size_t non_ascii_outside_strings(const std::string& t, std::size_t& column) {
  std::size_t line = 1, line_start = 0;
  std::size_t k = 0;
  const std::size_t n = t.size();
  auto starts = [&](std::size_t at, const char* s) { return t.compare(at, std::strlen(s), s) == 0; };
  while (k < n) {
    const char c = t[k];
    if (c == '\n') {
      ++line;
      line_start = ++k;
    } else if (c == '#') {
      while (k < n && t[k] != '\n') ++k;
    } else if (starts(k, "\"\"\"") || starts(k, "'''")) {
      const bool basic = c == '"';
      const char* close = basic ? "\"\"\"" : "'''";
      k += 3;
      while (k < n && !starts(k, close)) {
        if (basic && t[k] == '\\') ++k;  // an escape: the next character cannot close
        if (k < n && t[k] == '\n') {
          ++line;
          line_start = k + 1;
        }
        ++k;
      }
      k += 3;
    } else if (c == '"' || c == '\'') {
      ++k;
      while (k < n && t[k] != c && t[k] != '\n') {
        if (c == '"' && t[k] == '\\' && k + 1 < n && t[k + 1] != '\n') ++k;
        ++k;
      }
      if (k < n && t[k] == c) ++k;
    } else if (static_cast<unsigned char>(c) >= 0x80) {
      column = k - line_start + 1;
      return line;
    } else {
      ++k;
    }
  }
  return 0;
}

/// Offset of the first byte of a 1-based line.
std::size_t line_offset(const std::string& t, std::size_t line) {
  std::size_t off = 0;
  for (std::size_t l = 1; l < line; ++l) off = t.find('\n', off) + 1;
  return off;
}

/// Offset of the first byte that is not part of a valid UTF-8 sequence, or npos.
std::size_t invalid_utf8_at(const std::string& t) {
  for (std::size_t k = 0; k < t.size();) {
    const auto b = static_cast<unsigned char>(t[k]);
    const std::size_t len = b < 0x80 ? 1 : (b >> 5) == 0x6 ? 2 : (b >> 4) == 0xE ? 3 : (b >> 3) == 0x1E ? 4 : 0;
    bool ok = len > 0 && k + len <= t.size() && !(len == 2 && b < 0xC2) && b <= 0xF4;
    for (std::size_t q = 1; ok && q < len; ++q) ok = (static_cast<unsigned char>(t[k + q]) & 0xC0) == 0x80;
    if (ok && len >= 3) {
      const auto b1 = static_cast<unsigned char>(t[k + 1]);
      ok = !(b == 0xE0 && b1 < 0xA0) && !(b == 0xED && b1 > 0x9F) &&  // overlong, surrogates
           !(b == 0xF0 && b1 < 0x90) && !(b == 0xF4 && b1 > 0x8F);   // overlong, beyond U+10FFFF
    }
    if (!ok) return k;
    k += len;
  }
  return std::string::npos;
}

/// Not all of toml++ 3.3 can be given a non-ASCII character: it reaches TOML_UNREACHABLE
/// (undefined behaviour; found by tests/fuzz/fuzz_config) when it tests one for whitespace,
/// which it does while scanning a malformed value or key, e.g. `x = 1é` or `v = 0.1z'é'`.
/// Valid TOML has non-ASCII characters only inside strings and comments, where toml++ does
/// not do that. So a text with non-ASCII bytes is first parsed with them masked as 'x'
/// (which finds every syntax error, at the same line and column), then checked for
/// non-ASCII outside strings and comments, and only then parsed as it is.
toml::table safe_parse(const std::string& text, const std::string& source_name) {
  const bool ascii = std::none_of(text.begin(), text.end(), [](char c) { return static_cast<unsigned char>(c) >= 0x80; });
  if (!ascii) {
    // invalid UTF-8 first (where toml++ would say so too, had it got that far)
    if (const std::size_t bad = invalid_utf8_at(text); bad != std::string::npos) {
      const std::size_t line = 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(bad), '\n'));
      throw InputError(fmt::format("{}:{}:{}: malformed TOML: invalid UTF-8 (byte 0x{:02X}); is this a text file in UTF-8?",
                                   source_name, line, bad - line_offset(text, line) + 1, static_cast<unsigned char>(text[bad])));
    }
    std::string masked = text;
    for (char& c : masked)
      if (static_cast<unsigned char>(c) >= 0x80) c = 'x';
    try {
      (void)toml::parse(masked, source_name);
    } catch (const toml::parse_error& e) {
      const std::size_t el = e.source().begin.line, ec = e.source().begin.column;
      std::string what(e.description());
      const std::size_t at = el > 0 && ec > 0 ? line_offset(text, el) + ec - 1 : text.size();
      const auto x = what.find("'x'");
      if (at < text.size() && static_cast<unsigned char>(text[at]) >= 0x80 && x != std::string::npos)
        what.replace(x, 3, "a non-ASCII character");
      throw InputError(fmt::format("{}:{}:{}: malformed TOML: {}", source_name, el, ec, what));
    }
    std::size_t column = 0;
    if (const std::size_t nl = non_ascii_outside_strings(text, column))
      throw InputError(fmt::format("{}:{}:{}: malformed TOML: a non-ASCII character (byte 0x{:02X}) outside a \"string\" or "
                                   "a # comment (TOML allows them nowhere else; is this a text file in UTF-8?)", source_name,
                                   nl, column, static_cast<unsigned char>(text[line_offset(text, nl) + column - 1])));
  }
  return toml::parse(text, source_name);
}

/// "unknown key" with a suggestion, or else the keys of its section (or the sections).
InputError unknown_key(const std::string& origin, const std::string& key) {
  const std::string s = suggest(key);
  if (!s.empty()) return InputError(fmt::format("{}: unknown key '{}' (did you mean '{}'?)", origin, key, s));
  const auto dot = key.find('.');
  const std::string sec = dot == std::string::npos ? key : key.substr(0, dot);
  if (dot == std::string::npos || !is_section(sec))
    return InputError(fmt::format("{}: unknown key '{}'; keys are section.name, the sections are {}", origin, key, section_list()));
  std::string names;
  for (const auto& k : registry())
    if (k.key.compare(0, sec.size() + 1, sec + ".") == 0) names += (names.empty() ? "" : ", ") + k.key.substr(sec.size() + 1);
  return InputError(fmt::format("{}: unknown key '{}'; the keys of [{}] are {} (`wetdem config` lists every key)", origin, key, sec,
                                names));
}

/// What a TOML value is, for messages: `the string "abc"`, `the number 3`, `an array`.
std::string describe(const toml::node& n) {
  if (auto v = n.value_exact<std::string>()) {
    std::string s = *v;
    if (s.size() > 40) s = s.substr(0, 40) + "...";
    return fmt::format("the string \"{}\"", s);
  }
  if (auto v = n.value_exact<std::int64_t>()) return fmt::format("the whole number {}", *v);
  if (auto v = n.value_exact<double>()) return fmt::format("the number {}", *v);
  if (auto v = n.value_exact<bool>()) return fmt::format("the boolean {}", *v ? "true" : "false");
  if (n.is_array()) return "an array";
  if (n.is_table()) return "a table (a [section.subsection] or an inline { ... })";
  return "a date or time";
}

Value from_node(const toml::node& n, const KeyDef& k, const std::string& origin) {
  auto bad_type = [&](const char*) {
    return InputError(fmt::format("{}: key '{}' must be {} (allowed: {}), got {}", origin, k.key, type_name(k.type),
                                  allowed(k), describe(n)));
  };
  switch (k.type) {
    case Type::boolean:
      if (auto v = n.value_exact<bool>()) return *v;
      throw bad_type(n.is_string() ? "a string" : n.is_number() ? "a number" : "another type");
    case Type::integer:
      if (auto v = n.value_exact<std::int64_t>()) return *v;
      if (auto v = n.value_exact<double>()) {
        if (std::isfinite(*v) && *v == std::floor(*v) && std::fabs(*v) < 9.2e18) return static_cast<std::int64_t>(*v);
        throw InputError(fmt::format("{}: key '{}' must be a whole number (allowed: {}), got {}", origin, k.key,
                                     allowed(k), fmt_real(*v)));
      }
      throw bad_type(n.is_string() ? "a string" : n.is_boolean() ? "a boolean" : "another type");
    case Type::real:
      if (auto v = n.value_exact<double>()) return *v;
      if (auto v = n.value_exact<std::int64_t>()) return static_cast<double>(*v);
      throw bad_type(n.is_string() ? "a string" : n.is_boolean() ? "a boolean" : "another type");
    case Type::string:
      if (auto v = n.value_exact<std::string>()) return *v;
      throw bad_type(n.is_number() ? "a number" : n.is_boolean() ? "a boolean" : "another type");
  }
  throw bad_type("?");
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
  if (!k.has_lo && !k.has_hi) return "any number";
  auto num = [&](double v) { return k.type == Type::integer ? fmt::format("{}", static_cast<std::int64_t>(v)) : fmt::format("{}", v); };
  std::string lo = k.has_lo ? (k.lo_open ? "(" : "[") + num(k.lo) : "(-inf";
  std::string hi = k.has_hi ? num(k.hi) + (k.hi_open ? ")" : "]") : "inf)";
  return lo + ", " + hi;
}

std::string value_to_string(const Value& v) {
  if (std::holds_alternative<bool>(v)) return std::get<bool>(v) ? "true" : "false";
  if (std::holds_alternative<std::int64_t>(v)) return fmt::format("{}", std::get<std::int64_t>(v));
  if (std::holds_alternative<double>(v)) return fmt_real(std::get<double>(v));
  if (std::holds_alternative<std::string>(v)) {
    // a TOML basic string: quote, backslash and control characters (but tab) escaped, so
    // that the rendered config parses back (a checkpoint resumes from it)
    std::string out = "\"";
    for (char c : std::get<std::string>(v)) {
      const auto u = static_cast<unsigned char>(c);
      if (c == '"' || c == '\\') {
        out += '\\';
        out += c;
      } else if (c == '\n') {
        out += "\\n";
      } else if ((u < 0x20 && c != '\t') || u == 0x7f) {
        out += fmt::format("\\u{:04X}", static_cast<unsigned>(u));
      } else {
        out += c;
      }
    }
    return out + "\"";
  }
  return "(derived)";
}

void Tree::set(const std::string& key, Value v, const std::string& origin) {
  const KeyDef* k = find_key(key);
  if (!k) {
    throw unknown_key(origin, key);
  }
  if (k->type == Type::real || k->type == Type::integer) {
    const double x = k->type == Type::real ? std::get<double>(v) : static_cast<double>(std::get<std::int64_t>(v));
    const bool bad = !std::isfinite(x) || (k->has_lo && (k->lo_open ? !(x > k->lo) : !(x >= k->lo))) ||
                     (k->has_hi && (k->hi_open ? !(x < k->hi) : !(x <= k->hi)));
    if (bad)
      throw InputError(fmt::format("{}: key '{}' = {} is out of range: allowed {}{}", origin, key, value_to_string(v),
                                   allowed(*k), k->unit.empty() ? "" : " (" + k->unit + ")"));
  }
  if (k->type == Type::string && !k->choices.empty()) {
    const auto& s = std::get<std::string>(v);
    if (std::find(k->choices.begin(), k->choices.end(), s) == k->choices.end())
      throw InputError(fmt::format("{}: key '{}' = \"{}\" is not allowed: {}", origin, key, s, allowed(*k)));
  }
  values_[key] = {std::move(v), origin};
}

Value Tree::get(const std::string& key) const {
  auto it = values_.find(key);
  if (it != values_.end()) return it->second.value;
  const KeyDef* k = find_key(key);
  if (!k) throw InputError("internal: unknown config key '" + key + "'");
  return k->def;
}

bool Tree::get_bool(const std::string& key) const { return std::get<bool>(get(key)); }
std::int64_t Tree::get_int(const std::string& key) const { return std::get<std::int64_t>(get(key)); }
double Tree::get_real(const std::string& key) const {
  Value v = get(key);
  if (std::holds_alternative<std::monostate>(v)) throw InputError("internal: derived key '" + key + "' read before resolution");
  return std::get<double>(v);
}
std::string Tree::get_string(const std::string& key) const { return std::get<std::string>(get(key)); }
std::string Tree::origin(const std::string& key) const {
  auto it = values_.find(key);
  return it == values_.end() ? "default" : it->second.origin;
}

void parse_toml(const std::string& text, const std::string& source_name, Tree& tree) {
  toml::table tbl;
  try {
    tbl = safe_parse(text, source_name);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: malformed TOML: {}", source_name, e.source().begin.line,
                                 e.source().begin.column, e.description()));
  }
  for (auto&& [sk, sn] : tbl) {
    const std::string sec(sk.str());
    const std::string org = where(sn.source(), source_name);
    if (!sn.is_table()) {
      const std::string s = suggest(sec);
      if (sn.is_array_of_tables())
        throw InputError(fmt::format("{}: [[{}]] is an array of tables; wetdem sections are plain tables: write [{}]", org, sec, sec));
      throw InputError(fmt::format("{}: key '{}' is outside any [section]; every key belongs to a section{}", org, sec,
                                   s.empty() ? " such as [time] or [material]"
                                             : fmt::format(" (did you mean '{}', i.e. [{}] {} = ...?)", s, s.substr(0, s.find('.')),
                                                           s.substr(s.find('.') + 1))));
    }
    if (!is_section(sec)) {
      const std::string s = suggest_section(sec);
      throw InputError(fmt::format("{}: unknown section [{}]{}; the sections are {}", org, sec,
                                   s.empty() ? "" : " (did you mean [" + s + "]?)", section_list()));
    }
    for (auto&& [kk, kn] : *sn.as_table()) {
      const std::string key = sec + "." + std::string(kk.str());
      const std::string o = where(kn.source(), source_name);
      const KeyDef* k = find_key(key);
      if (!k) {
        throw unknown_key(o, key);
      }
      tree.set(key, from_node(kn, *k, o), o);
    }
  }
}

void parse_file(const std::string& path, Tree& tree) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec))
    throw InputError(fmt::format("config file '{}' is a directory; give a TOML file", path));
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("cannot read config file '{}': {}", path, std::strerror(errno)));
  std::stringstream ss;
  ss << in.rdbuf();
  const auto slash = path.find_last_of('/');
  tree.base_dir = slash == std::string::npos ? "." : path.substr(0, slash);
  parse_toml(ss.str(), path, tree);
}

void apply_override(const std::string& assignment, Tree& tree) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw InputError(fmt::format("--set '{}': expected key=value, e.g. --set material.mu=0.3", assignment));
  std::string key = assignment.substr(0, eq);
  std::string val = assignment.substr(eq + 1);
  auto trim = [](std::string& s) {
    s.erase(0, s.find_first_not_of(" \t"));
    s.erase(s.find_last_not_of(" \t") + 1);
  };
  trim(key);
  trim(val);
  const KeyDef* k = find_key(key);
  const std::string origin = "--set " + key;
  if (!k) {
    throw unknown_key(origin, key);
  }
  toml::table t;
  bool parsed = false;
  try {
    t = safe_parse("v = " + val, "--set");
    parsed = true;
  } catch (const toml::parse_error&) {  // no TOML value: maybe a bare word
  } catch (const InputError&) {
  }
  if (!parsed || !t.contains("v")) {
    if (k->type == Type::string) {
      // a bare word; it goes into config.toml (and checkpoints) as a TOML string
      if (invalid_utf8_at(val) != std::string::npos)
        throw InputError(fmt::format("{}: value '{}' is not valid UTF-8", origin, val));
      tree.set(key, val, origin);
      return;
    }
    throw InputError(fmt::format("{}: value '{}' is not {} (allowed: {})", origin, val, type_name(k->type), allowed(*k)));
  }
  tree.set(key, from_node(*t.get("v"), *k, origin), origin);
}

std::string suggest(const std::string& key) {
  if (key.size() > 64) return "";  // no key is that long; spare the edit distances
  // a near miss of a whole key ("time.dtt"), or the right name in another section
  // ("time.mu" -> "material.mu"); short words need closer matches ("foo" is no "xlo")
  const auto dot = key.find('.');
  const std::string name = dot == std::string::npos ? key : key.substr(dot + 1);
  const std::size_t tol_full = std::max<std::size_t>(1, std::min<std::size_t>(4, key.size() / 4));
  const std::size_t tol_name = std::min<std::size_t>(3, name.size() / 3);
  std::size_t best = 1000;
  std::string out;
  for (const auto& k : registry()) {
    const std::size_t d_full = edit_distance(key, k.key);
    const std::size_t d_name = edit_distance(name, k.key.substr(k.key.find('.') + 1));
    std::size_t d = 1000;
    if (d_full <= tol_full) d = d_full;
    if (d_name <= tol_name) d = std::min(d, d_name + 1);
    if (d < best) {
      best = d;
      out = k.key;
    }
  }
  return out;
}

std::string render(const Tree& tree, const Resolved& resolved) {
  std::string out;
  out += "# wetdem resolved configuration: every key with its value.\n";
  out += "# Each comment says where the value came from (default, file:line, --set), its unit and allowed range.\n";
  std::string section;
  for (const auto& k : registry()) {
    const std::string sec = k.key.substr(0, k.key.find('.'));
    const std::string name = k.key.substr(k.key.find('.') + 1);
    if (sec != section) {
      out += "\n[" + sec + "]\n";
      section = sec;
    }
    Value v = tree.get(k.key);
    std::string origin = tree.origin(k.key);
    if (std::holds_alternative<std::monostate>(v)) {
      auto it = resolved.derived.find(k.key);
      if (it != resolved.derived.end()) {
        v = it->second.first;
        origin = "derived: " + it->second.second;
      }
    }
    out += fmt::format("# {}\n", k.doc);
    for (char& ch : origin)  // a file name is user text: keep the comment on one line
      if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f) ch = '?';
    out += fmt::format("#   [{}{}allowed {}]\n", origin, k.unit.empty() ? "; " : "; unit " + k.unit + "; ", allowed(k));
    out += fmt::format("{} = {}\n", name, value_to_string(v));
  }
  if (!resolved.info.empty()) {
    out += "\n# Derived quantities (not keys; for the record):\n";
    for (const auto& [name, val] : resolved.info) out += fmt::format("#   {} = {}\n", name, val);
  }
  return out;
}

std::string reference_markdown() {
  std::string out;
  std::string section;
  auto esc = [](std::string t) {
    std::string o;
    for (char c : t) o += (c == '|') ? std::string("\\|") : std::string(1, c);
    return o;
  };
  for (const auto& k : registry()) {
    const std::string sec = k.key.substr(0, k.key.find('.'));
    if (sec != section) {
      out += "\n### [" + sec + "]\n\n| key | type | default | unit | allowed | meaning |\n|---|---|---|---|---|---|\n";
      section = sec;
    }
    const std::string def = std::holds_alternative<std::monostate>(k.def) ? "derived: " + k.derived : value_to_string(k.def);
    std::string type = k.type == Type::boolean ? "bool" : k.type == Type::integer ? "integer" : k.type == Type::real ? "number" : "string";
    out += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", k.key, type, esc(def), esc(k.unit), esc(allowed(k)), esc(k.doc));
  }
  return out;
}

}  // namespace wetdem::config

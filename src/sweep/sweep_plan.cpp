// Sweep file parsing and expansion (see sweep_plan.hpp): TOML -> validated SweepSpec ->
// one RunSpec per run with its name and flattened config; nothing here touches the disk
// but the reading of the sweep file and its base configs.
#include "sweep/sweep_plan.hpp"

#include "run/runner.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#define TOML_EXCEPTIONS 1
#include <toml++/toml.h>

#include "core/error.hpp"
#include "scenario/scenario.hpp"
#include "sim/sim_config.hpp"

namespace wetdem::sweep {

namespace fs = std::filesystem;
using config::Value;

namespace {

constexpr std::size_t kMaxRuns = 1000000;

std::string where(const toml::node& n, const std::string& source) {
  const auto& b = n.source().begin;
  return b.line == 0 ? source : fmt::format("{}:{}", source, b.line);
}

std::string did_you_mean(const std::string& word, const std::vector<std::string>& choices) {
  std::size_t best = 1000;
  std::string out;
  for (const auto& c : choices) {
    const std::size_t d = config::edit_distance(word, c);
    if (d < best) best = d, out = c;
  }
  return best <= 3 ? " (did you mean '" + out + "'?)" : "";
}

const char* node_kind(const toml::node& n) {
  if (n.is_string()) return "a string";
  if (n.is_boolean()) return "a boolean";
  if (n.is_number()) return "a number";
  if (n.is_array()) return "a list";
  if (n.is_table()) return "a table";
  return "another type";
}

const config::KeyDef& key_def(const std::string& key, const std::string& origin) {
  const auto keys = config_registry();
  const config::KeyDef* k = keys->find(key);
  if (!k) {
    const std::string s = config::suggest(*keys, key);
    throw InputError(
        fmt::format("{}: unknown config key '{}'{}; keys are written \"section.name\", e.g. \"protocol.p_init\"",
                    origin, key, s.empty() ? "" : " (did you mean '" + s + "'?)"));
  }
  return *k;
}

/// A TOML scalar as a config value of the key's type (same rules as config files), then
/// validated (range, choices) on a scratch tree so the message names the sweep file line.
Value to_value(const toml::node& n, const config::KeyDef& k, const std::string& origin) {
  auto bad = [&] {
    return InputError(fmt::format("{}: key '{}' must be {} (allowed: {}), got {}", origin, k.key,
                                  config::type_name(k.type), config::allowed(k), node_kind(n)));
  };
  Value v;
  switch (k.type) {
    case config::Type::boolean:
      if (auto b = n.value_exact<bool>())
        v = *b;
      else
        throw bad();
      break;
    case config::Type::integer:
      if (auto i = n.value_exact<std::int64_t>())
        v = *i;
      else if (auto d = n.value_exact<double>();
               d && std::isfinite(*d) && *d == std::floor(*d) && std::fabs(*d) < 9.2e18)
        v = static_cast<std::int64_t>(*d);
      else
        throw bad();
      break;
    case config::Type::real:
      if (auto d = n.value_exact<double>())
        v = *d;
      else if (auto i = n.value_exact<std::int64_t>())
        v = static_cast<double>(*i);
      else
        throw bad();
      break;
    case config::Type::string:
      if (auto s = n.value_exact<std::string>())
        v = *s;
      else
        throw bad();
      break;
  }
  config::Tree scratch = config_tree();
  scratch.set(k.key, v, origin);  // throws InputError naming origin, key, value and allowed
  return v;
}

/// Leaves of a table as dotted keys: `"protocol.p_init" = ...`, `protocol.p_init = ...`
/// (a nested table in TOML) and `[set.protocol]` sub-tables all give "protocol.p_init".
void flatten(const toml::table& t, const std::string& prefix,
             std::vector<std::pair<std::string, const toml::node*>>& out) {
  for (auto&& [k, n] : t) {
    const std::string key = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    if (const auto* sub = n.as_table())
      flatten(*sub, key, out);
    else
      out.emplace_back(key, &n);
  }
}

/// Flattened leaves in file order (toml++ tables iterate sorted by key).
std::vector<std::pair<std::string, const toml::node*>> leaves(const toml::table& t) {
  std::vector<std::pair<std::string, const toml::node*>> out;
  flatten(t, "", out);
  std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    const auto& sa = a.second->source().begin;
    const auto& sb = b.second->source().begin;
    return std::tie(sa.line, sa.column) < std::tie(sb.line, sb.column);
  });
  return out;
}

std::string resolve_path(const std::string& p, const std::string& dir) {
  fs::path q(p);
  if (q.is_relative()) q = fs::path(dir) / q;
  return fs::absolute(q).lexically_normal().string();
}

std::string existing_base(const std::string& p, const std::string& dir, const std::string& origin) {
  const std::string abs = resolve_path(p, dir);
  if (!fs::is_regular_file(abs))
    throw InputError(fmt::format(
        "{}: base config '{}' does not exist (looked for {}; relative paths are relative to the sweep file)", origin, p,
        abs));
  return abs;
}

bool valid_name(const std::string& s) {
  if (s.empty() || s.size() > 64) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' || c == '-' ||
           c == '.' || c == '+';
  });
}

std::string name_safe(const std::string& s) {
  std::string o;
  for (char c : s) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                    c == '-' || c == '.' || c == '+';
    o += ok ? c : '_';
  }
  return o;
}

void set_override(config::Tree& t, const std::string& key, const Value& v, const std::string& origin,
                  const std::string& dir) {
  if (key == "particles.file" && std::holds_alternative<std::string>(v)) {
    const std::string& f = std::get<std::string>(v);
    t.set(key, f.empty() ? f : resolve_path(f, dir), origin);
    return;
  }
  t.set(key, v, origin);
}

}  // namespace

std::string value_text(const Value& v) {
  if (std::holds_alternative<std::string>(v)) return std::get<std::string>(v);
  return config::value_to_string(v);
}

std::string render_set_values(const config::Tree& tree) {
  std::string out;
  std::string section;
  for (const auto& k : tree.registry().keys()) {
    if (!tree.is_set(k.key)) continue;
    const auto dot = k.key.find('.');
    const std::string sec = k.key.substr(0, dot);
    if (sec != section) {
      out += (out.empty() ? "[" : "\n[") + sec + "]\n";
      section = sec;
    }
    out += k.key.substr(dot + 1) + " = " + config::value_to_string(tree.get(k.key)) + "\n";
  }
  return out;
}

namespace {

/// [sweep]: base, seeds, description.
void parse_sweep_table(const toml::table& tbl, const std::string& source, SweepSpec& spec) {
  const auto* sw = tbl["sweep"].as_table();
  if (!sw) return;
  const std::vector<std::string> keys = {"base", "seeds", "description"};
  for (auto&& [k, n] : *sw) {
    const std::string key(k.str());
    const std::string org = where(n, source);
    if (key == "base") {
      const auto s = n.value_exact<std::string>();
      if (!s)
        throw InputError(
            fmt::format("{}: sweep.base must be a string (a config file path), got {}", org, node_kind(n)));
      spec.base = existing_base(*s, spec.dir, org);
    } else if (key == "description") {
      const auto s = n.value_exact<std::string>();
      if (!s) throw InputError(fmt::format("{}: sweep.description must be a string, got {}", org, node_kind(n)));
      spec.description = *s;
    } else if (key == "seeds") {
      const auto* arr = n.as_array();
      if (!arr || arr->empty())
        throw InputError(
            fmt::format("{}: sweep.seeds must be a non-empty list of whole numbers ≥ 0, e.g. [1, 2, 3]", org));
      std::set<std::int64_t> uniq;
      const config::KeyDef& kd = key_def("scenario.seed", org);
      for (const auto& e : *arr) {
        const Value v = to_value(e, kd, where(e, source));
        const std::int64_t s = std::get<std::int64_t>(v);
        if (!uniq.insert(s).second)
          throw InputError(fmt::format("{}: sweep.seeds lists seed {} twice", where(e, source), s));
        spec.seeds.push_back(s);
      }
    } else {
      throw InputError(fmt::format("{}: unknown key 'sweep.{}'{}; allowed: base, seeds, description", org, key,
                                   did_you_mean(key, keys)));
    }
  }
}

/// [set]: one value per key, for every run.
void parse_set_table(const toml::table& tbl, const std::string& source, SweepSpec& spec) {
  const auto* st = tbl["set"].as_table();
  if (!st) return;
  for (const auto& [key, n] : leaves(*st)) {
    const std::string org = where(*n, source);
    const config::KeyDef& kd = key_def(key, org);
    if (n->is_array())
      throw InputError(fmt::format(
          "{}: [set] '{}' is a list; [set] values apply to every run, lists of values go in [grid]", org, key));
    spec.sets.emplace_back(key, to_value(*n, kd, org));
    spec.set_origins.push_back(org);
  }
}

/// [grid]: a list of values per key; the runs are their product.
void parse_grid_table(const toml::table& tbl, const std::string& source, SweepSpec& spec) {
  const auto* gr = tbl["grid"].as_table();
  if (!gr) return;
  for (const auto& [key, n] : leaves(*gr)) {
    const std::string org = where(*n, source);
    const config::KeyDef& kd = key_def(key, org);
    const auto* arr = n->as_array();
    if (!arr)
      throw InputError(fmt::format(
          "{}: [grid] '{}' must be a list of values, e.g. [0.1, 0.2]; a single value goes in [set]", org, key));
    if (arr->empty())
      throw InputError(fmt::format("{}: [grid] '{}' is an empty list: it would give no runs", org, key));
    std::vector<Value> vals;
    std::set<std::string> uniq;
    for (const auto& e : *arr) {
      const Value v = to_value(e, kd, where(e, source));
      if (!uniq.insert(config::value_to_string(v)).second)
        throw InputError(
            fmt::format("{}: [grid] '{}' lists the value {} twice", where(e, source), key, config::value_to_string(v)));
      vals.push_back(v);
    }
    spec.grid.emplace_back(key, std::move(vals));
    spec.grid_origins.push_back(org);
  }
}

/// [[variant]]: named sets of values, each a column of runs.
void parse_variants(const toml::table& tbl, const std::string& source, SweepSpec& spec) {
  const auto* va = tbl["variant"].as_array();
  if (!va) return;
  std::set<std::string> names;
  for (const auto& e : *va) {
    const auto& t = *e.as_table();
    const std::string org = where(e, source);
    Variant v;
    for (const auto& [key, n] : leaves(t)) {
      const std::string o = where(*n, source);
      if (key == "name") {
        const auto s = n->value_exact<std::string>();
        if (!s || !valid_name(*s))
          throw InputError(
              fmt::format("{}: variant name must be a short string of letters, digits, _ - . + (it becomes part of "
                          "the run directory names), got {}",
                          o, s ? "\"" + *s + "\"" : node_kind(*n)));
        v.name = *s;
      } else if (key == "base") {
        const auto s = n->value_exact<std::string>();
        if (!s)
          throw InputError(
              fmt::format("{}: variant base must be a string (a config file path), got {}", o, node_kind(*n)));
        v.base = existing_base(*s, spec.dir, o);
      } else {
        const config::KeyDef& kd = key_def(key, o);
        if (n->is_array())
          throw InputError(fmt::format("{}: variant value '{}' is a list; lists of values go in [grid]", o, key));
        v.sets.emplace_back(key, to_value(*n, kd, o));
        v.origins.push_back(o);
      }
    }
    if (v.name.empty()) throw InputError(fmt::format("{}: every [[variant]] needs a name, e.g. name = \"wet\"", org));
    if (!names.insert(v.name).second) throw InputError(fmt::format("{}: two variants are named '{}'", org, v.name));
    spec.variants.push_back(std::move(v));
  }
}

/// A key may vary in one place only; sweep.seeds and scenario.seed exclude each other.
void check_conflicts(const std::string& source, const SweepSpec& spec) {
  std::map<std::string, std::string> grid_keys;
  for (std::size_t g = 0; g < spec.grid.size(); ++g) grid_keys[spec.grid[g].first] = spec.grid_origins[g];
  for (std::size_t s = 0; s < spec.sets.size(); ++s)
    if (grid_keys.count(spec.sets[s].first))
      throw InputError(fmt::format("{}: '{}' is both in [set] and in [grid] ({})", spec.set_origins[s],
                                   spec.sets[s].first, grid_keys[spec.sets[s].first]));
  for (const auto& v : spec.variants)
    for (std::size_t s = 0; s < v.sets.size(); ++s)
      if (grid_keys.count(v.sets[s].first))
        throw InputError(fmt::format("{}: '{}' is both in variant '{}' and in [grid] ({})", v.origins[s],
                                     v.sets[s].first, v.name, grid_keys[v.sets[s].first]));
  if (!spec.seeds.empty()) {
    if (grid_keys.count("scenario.seed"))
      throw InputError(fmt::format("{}: scenario.seed is in [grid] and sweep.seeds is given: use one of them", source));
    for (std::size_t s = 0; s < spec.sets.size(); ++s)
      if (spec.sets[s].first == "scenario.seed")
        throw InputError(fmt::format("{}: scenario.seed is in [set] and sweep.seeds is given: use one of them",
                                     spec.set_origins[s]));
    for (const auto& v : spec.variants)
      for (std::size_t s = 0; s < v.sets.size(); ++s)
        if (v.sets[s].first == "scenario.seed")
          throw InputError(fmt::format("{}: scenario.seed is in variant '{}' and sweep.seeds is given: use one of them",
                                       v.origins[s], v.name));
  }
}

}  // namespace

SweepSpec parse_sweep(const std::string& text, const std::string& source, const std::string& dir) {
  SweepSpec spec;
  spec.source = source;
  spec.dir = fs::absolute(dir.empty() ? fs::path(".") : fs::path(dir)).lexically_normal().string();
  toml::table tbl;
  try {
    tbl = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("{}:{}:{}: malformed TOML: {}", source, e.source().begin.line, e.source().begin.column,
                                 e.description()));
  }
  const std::vector<std::string> tables = {"sweep", "set", "grid", "variant"};
  for (auto&& [k, n] : tbl) {
    const std::string name(k.str());
    if (std::find(tables.begin(), tables.end(), name) == tables.end())
      throw InputError(
          fmt::format("{}: unknown table '{}' in a sweep file{}; allowed: [sweep], [set], [grid], [[variant]] "
                      "(config keys go in [set] or [grid] as \"section.name\")",
                      where(n, source), name, did_you_mean(name, tables)));
    if (name == "variant" ? !n.is_array_of_tables() : !n.is_table())
      throw InputError(fmt::format(
          "{}: '{}' must be {}", where(n, source), name,
          name == "variant" ? "an array of tables, written [[variant]]" : "a table, written [" + name + "]"));
  }

  parse_sweep_table(tbl, source, spec);
  parse_set_table(tbl, source, spec);
  parse_grid_table(tbl, source, spec);
  parse_variants(tbl, source, spec);
  check_conflicts(source, spec);
  return spec;
}

void add_command_line_sets(SweepSpec& spec, const std::vector<std::string>& sets) {
  for (const auto& a : sets) {
    config::Tree t = config_tree();
    config::apply_override(a, t);  // validates key and value; InputError naming them
    const std::string key = t.values().begin()->first;
    config::SetValue sv = t.values().begin()->second;
    // a file named on the command line is relative to the working directory, as with `wetdem run`
    if (key == "particles.file" && !std::get<std::string>(sv.value).empty())
      sv.value = std::filesystem::absolute(std::get<std::string>(sv.value)).lexically_normal().string();
    for (const auto& [gk, vals] : spec.grid)
      if (gk == key)
        throw InputError(fmt::format("{}: '{}' is also in the sweep's [grid]; vary it there or fix it here, not both",
                                     sv.origin, key));
    if (key == "scenario.seed" && !spec.seeds.empty())
      throw InputError(fmt::format("{}: scenario.seed is set and sweep.seeds is given: use one of them", sv.origin));
    bool replaced = false;
    for (std::size_t s = 0; s < spec.sets.size(); ++s)
      if (spec.sets[s].first == key) {
        spec.sets[s].second = sv.value;
        spec.set_origins[s] = sv.origin;
        replaced = true;
      }
    if (!replaced) {
      spec.sets.emplace_back(key, sv.value);
      spec.set_origins.push_back(sv.origin);
    }
  }
}

SweepSpec parse_sweep_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(fmt::format("cannot read sweep file '{}'", path));
  std::stringstream ss;
  ss << in.rdbuf();
  const fs::path p(path);
  return parse_sweep(ss.str(), path, p.has_parent_path() ? p.parent_path().string() : ".");
}

std::vector<std::string> coord_columns(const SweepSpec& spec) {
  std::vector<std::string> c;
  if (!spec.variants.empty()) c.push_back("variant");
  for (const auto& [k, v] : spec.grid) c.push_back(k);
  if (!spec.seeds.empty()) c.push_back("scenario.seed");
  return c;
}

const std::vector<std::string>& context_keys() {
  static const std::vector<std::string> k = {"capillary.enabled", "protocol.p_init", "protocol.period", "material.mu",
                                             "scenario.seed"};
  return k;
}

std::vector<std::string> context_columns(const SweepSpec& spec) {
  const auto coords = coord_columns(spec);
  std::vector<std::string> out;
  for (const auto& k : context_keys())
    if (std::find(coords.begin(), coords.end(), k) == coords.end()) out.push_back(k);
  return out;
}

std::vector<RunSpec> expand(const SweepSpec& spec) {
  // the number of runs, guarded against an accidental explosion
  std::size_t n_grid = 1;
  for (const auto& [k, vals] : spec.grid) {
    n_grid *= vals.size();
    if (n_grid > kMaxRuns) throw InputError(fmt::format("{}: the grid has more than {} runs", spec.source, kMaxRuns));
  }
  const std::size_t n_var = spec.variants.empty() ? 1 : spec.variants.size();
  const std::size_t n_seed = spec.seeds.empty() ? 1 : spec.seeds.size();
  const std::size_t total = n_var * n_grid * n_seed;
  if (total > kMaxRuns)
    throw InputError(fmt::format("{}: the sweep has {} runs, more than {}", spec.source, total, kMaxRuns));

  // short names of the grid keys in directory names (the full key where two would clash)
  std::map<std::string, int> short_count;
  auto short_of = [](const std::string& k) { return k.substr(k.rfind('.') + 1); };
  for (const auto& [k, v] : spec.grid) ++short_count[short_of(k)];
  if (!spec.seeds.empty()) ++short_count["seed"];
  const int width = std::max<int>(4, static_cast<int>(std::to_string(total > 0 ? total - 1 : 0).size()));
  const auto ctx_cols = context_columns(spec);

  std::vector<RunSpec> runs;
  runs.reserve(total);
  std::size_t index = 0;
  for (std::size_t vi = 0; vi < n_var; ++vi) {
    const Variant* var = spec.variants.empty() ? nullptr : &spec.variants[vi];
    const std::string base = var && !var->base.empty() ? var->base : spec.base;
    config::Tree base_tree = config_tree();
    if (!base.empty()) {
      config::parse_file(base, base_tree);
      if (base_tree.is_set("particles.file")) {
        const std::string f = base_tree.get_string("particles.file");
        if (!f.empty())
          base_tree.set("particles.file", resolve_path(f, base_tree.base_dir), base_tree.origin("particles.file"));
      }
    }
    for (std::size_t gi = 0; gi < n_grid; ++gi) {
      // odometer: the first grid key varies slowest
      std::vector<std::size_t> pick(spec.grid.size());
      std::size_t rest = gi;
      for (std::size_t g = spec.grid.size(); g-- > 0;) {
        pick[g] = rest % spec.grid[g].second.size();
        rest /= spec.grid[g].second.size();
      }
      for (std::size_t si = 0; si < n_seed; ++si, ++index) {
        config::Tree t = base_tree;
        for (std::size_t s = 0; s < spec.sets.size(); ++s)
          set_override(t, spec.sets[s].first, spec.sets[s].second, spec.set_origins[s], spec.dir);
        if (var)
          for (std::size_t s = 0; s < var->sets.size(); ++s)
            set_override(t, var->sets[s].first, var->sets[s].second, var->origins[s], spec.dir);
        RunSpec r;
        r.index = index;
        r.name = fmt::format("run_{:0{}}", index, width);
        if (var) {
          r.coords.push_back({"variant", var->name});
          r.name += "_" + var->name;
        }
        for (std::size_t g = 0; g < spec.grid.size(); ++g) {
          const auto& [key, vals] = spec.grid[g];
          const Value& v = vals[pick[g]];
          set_override(t, key, v, spec.grid_origins[g], spec.dir);
          r.coords.push_back({key, value_text(v)});
          const std::string sn = short_count[short_of(key)] > 1 ? key : short_of(key);
          r.name += "_" + sn + "=" + name_safe(value_text(v));
        }
        if (!spec.seeds.empty()) {
          t.set("scenario.seed", spec.seeds[si], spec.source + " [sweep] seeds");
          r.coords.push_back({"scenario.seed", std::to_string(spec.seeds[si])});
          r.name += "_seed=" + std::to_string(spec.seeds[si]);
        }
        if (r.name.size() > 200) r.name.resize(200);  // the index keeps it unique
        SimConfig c;
        try {
          c = resolve(t);
          check_before_first_step(c);  // everything the run checks before its first step
        } catch (const InputError& e) {
          throw InputError(fmt::format("{}: run {} ({}): {}", spec.source, index, r.name, e.what()));
        }
        for (const auto& key : ctx_cols) {
          if (key == "material.mu")
            r.context.push_back({key, config::value_to_string(Value(c.mu))});
          else
            r.context.push_back({key, value_text(t.get(key))});
        }
        r.config_text = "# wetdem sweep: " + r.name +
                        " (every value set by the base config, [set], the variant, the grid and the seed)\n" +
                        render_set_values(t);
        runs.push_back(std::move(r));
      }
    }
  }
  return runs;
}

}  // namespace wetdem::sweep

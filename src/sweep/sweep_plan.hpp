#pragma once
// The sweep file and its expansion into runs. A sweep is a base config, fixed
// overrides ([set]), optional named variants ([[variant]], e.g. wet and dry with their
// own base files), a grid ([grid]: every combination of its lists) and seeds. All of
// it is validated against the config registry and resolved (wetdem::resolve) for every
// run before anything is started, so a misspelt key or an out-of-range value is an
// InputError (exit 2) naming the sweep file line, not a failure hours later.
//
// Expansion is deterministic: variants (in file order) outermost, then the grid keys in
// the order they appear in the file (first key slowest), then seeds innermost. Each run
// gets a stable directory name from its index and its varying values, and a flattened
// config (every value set by base, [set], variant, grid and seed) that is written to
// RUN/sweep_config.toml and passed to `wetdem run`. That text is also what identifies a
// run on resume: a run directory whose sweep_config.toml differs is not this run.
#include <cstddef>
#include <string>
#include <vector>

#include "io/config.hpp"

namespace wetdem::sweep {

/// One varying dimension value of a run: key (or "variant") and its value as text.
struct Coord {
  std::string key;    ///< config key, "scenario.seed" for seeds, "variant" for the variant name
  std::string value;  ///< CSV text: 0.1, true, 2000.0, wet
};

struct RunSpec {
  std::size_t index = 0;
  std::string name;            ///< directory name inside the sweep output, e.g. run_0003_p_init=0.1_enabled=false
  std::vector<Coord> coords;   ///< the varying values, in column order
  std::vector<Coord> context;  ///< resolved values of a few keys the plots need (see context_keys())
  std::string config_text;     ///< flattened config TOML (RUN/sweep_config.toml)
};

struct Variant {
  std::string name;
  std::string base;  ///< absolute path of the variant's base config ("" = the sweep's)
  std::vector<std::pair<std::string, config::Value>> sets;
  std::vector<std::string> origins;
};

struct SweepSpec {
  std::string source;  ///< sweep file path (for messages)
  std::string dir;     ///< directory of the sweep file (relative paths resolve against it)
  std::string base;    ///< absolute path of the base config ("" = built-in defaults)
  std::string description;
  std::vector<std::pair<std::string, config::Value>> sets;  ///< [set], file order
  std::vector<std::string> set_origins;
  std::vector<Variant> variants;                                         ///< [[variant]] (empty: one unnamed)
  std::vector<std::pair<std::string, std::vector<config::Value>>> grid;  ///< [grid], file order
  std::vector<std::string> grid_origins;
  std::vector<std::int64_t> seeds;  ///< [sweep] seeds (empty: none)
};

/// Parse a sweep file's text (source names it in messages; dir resolves relative paths).
/// Throws InputError for any problem: unknown table or key, wrong type, empty list, ...
SweepSpec parse_sweep(const std::string& text, const std::string& source, const std::string& dir);
SweepSpec parse_sweep_file(const std::string& path);
/// Add --set KEY=VALUE assignments to spec.sets (after the file's [set], replacing a
/// value it gives for the same key). A key that is also in [grid] (or scenario.seed
/// with sweep.seeds) is an InputError, as it is in [set].
void add_command_line_sets(SweepSpec& spec, const std::vector<std::string>& sets);

/// Every run of the sweep, in order. Each run's config is checked with resolve(), so a
/// contradiction (d_min > d_max, ...) is an InputError naming the run.
std::vector<RunSpec> expand(const SweepSpec& spec);

/// Column names of the varying values (grid keys, "variant", "scenario.seed"), in order.
std::vector<std::string> coord_columns(const SweepSpec& spec);
/// Keys always written to runs.csv/sweep.csv (resolved per run) when they are not
/// already coordinates: the plots need wet/dry, P_init, T, μ and the seed.
const std::vector<std::string>& context_keys();
/// The context columns actually written for this sweep (context_keys() minus coords).
std::vector<std::string> context_columns(const SweepSpec& spec);

/// Value text as used in names and CSV cells (strings unquoted).
std::string value_text(const config::Value& v);
/// Render the explicitly set values of a tree as a TOML config (registry order).
std::string render_set_values(const config::Tree& tree);

}  // namespace wetdem::sweep

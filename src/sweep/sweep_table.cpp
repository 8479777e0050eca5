// runs.csv, sweep_manifest.json and sweep.csv (see sweep_table.hpp). sweep.csv copies the
// numbers of summary.json as text, so equal runs give equal bytes.
#include "sweep/sweep_table.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "io/files.hpp"
#include "io/json.hpp"
#include "run/output_schemas.hpp"
#include "sweep/run_state.hpp"

namespace wetdem::sweep {

namespace fs = std::filesystem;

std::vector<std::string> averaged_columns() {
  // the same selection as summary.json's measure.per_cycle (run/summary.cpp), less the
  // sheared box's observables: sweep.csv keeps its columns and their order (a Lees–Edwards
  // sweep reads them from its runs' cycles.csv and summary.json)
  std::vector<std::string> out;
  for (const auto& c : run::cycles_schema().columns())
    if (!c.identifies && (c.needs & run::kShearBox) == 0) out.push_back(c.name);
  return out;
}

std::string csv_cell(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string o = "\"";
  for (char c : s) o += c == '"' ? std::string("\"\"") : std::string(1, c);
  return o + "\"";
}

namespace {

std::string head_columns(const SweepSpec& spec) {
  std::string h = "run,dir";
  for (const auto& c : coord_columns(spec)) h += "," + c;
  for (const auto& c : context_columns(spec)) h += "," + c;
  return h;
}

std::string head_cells(const RunSpec& r) {
  std::string s = std::to_string(r.index) + "," + csv_cell(r.name);
  for (const auto& c : r.coords) s += "," + csv_cell(c.value);
  for (const auto& c : r.context) s += "," + csv_cell(c.value);
  return s;
}

std::string number_or_nan(const std::map<std::string, std::string>& j, const std::string& key) {
  const auto it = j.find(key);
  if (it == j.end() || it->second == "null") return "nan";
  return it->second;
}

}  // namespace

std::string runs_csv(const SweepSpec& spec, const std::vector<RunSpec>& runs) {
  std::string out = head_columns(spec) + "\n";
  for (const auto& r : runs) out += head_cells(r) + "\n";
  return out;
}

std::string manifest_json(const SweepSpec& spec, const std::vector<RunSpec>& runs) {
  using io::JsonDoc;
  auto strings = [](const std::vector<std::string>& v) {
    JsonDoc a = JsonDoc::array();
    for (const auto& x : v) a.push_back(x);
    return a;
  };
  auto set_table = [](const std::vector<std::pair<std::string, config::Value>>& sets) {
    JsonDoc o = JsonDoc::object();
    for (const auto& [k, v] : sets) o[k] = value_text(v);
    return o;
  };
  JsonDoc j = JsonDoc::object();
  j["wetdem_version"] = WETDEM_VERSION;
  j["sweep_file"] = spec.source;
  j["description"] = spec.description;
  j["base"] = spec.base;
  j["n_runs"] = static_cast<std::int64_t>(runs.size());
  j["columns"] = strings(coord_columns(spec));
  j["context_columns"] = strings(context_columns(spec));
  j["set"] = set_table(spec.sets);
  JsonDoc grid = JsonDoc::object();
  for (const auto& [k, vals] : spec.grid) {
    JsonDoc a = JsonDoc::array();
    for (const auto& v : vals) a.push_back(value_text(v));
    grid[k] = std::move(a);
  }
  j["grid"] = std::move(grid);
  JsonDoc variants = JsonDoc::array();
  for (const auto& v : spec.variants)
    variants.push_back(JsonDoc{{"name", v.name}, {"base", v.base}, {"set", set_table(v.sets)}});
  j["variants"] = std::move(variants);
  JsonDoc seeds = JsonDoc::array();
  for (auto s : spec.seeds) seeds.push_back(std::to_string(s));
  j["seeds"] = std::move(seeds);
  JsonDoc rs = JsonDoc::array();
  for (const auto& r : runs) {
    JsonDoc o = JsonDoc::object();
    o["index"] = static_cast<std::int64_t>(r.index);
    o["dir"] = r.name;
    for (const auto& c : r.coords) o[c.key] = c.value;
    rs.push_back(std::move(o));
  }
  j["runs"] = std::move(rs);
  return io::json_text(j);
}

std::string sweep_csv_header(const SweepSpec& spec) {
  std::string h = head_columns(spec) + ",status,n_system,measure_cycles";
  for (const auto& c : averaged_columns()) h += "," + c + "_mean," + c + "_stderr";
  return h + ",state_hash\n";
}

std::string run_status(const RunSpec& run, const std::string& run_dir) {
  const RunDirInfo info = inspect_run_dir(run_dir, run.config_text);
  if (info.exists && info.config_present && !info.config_matches) return "stale";  // another config's results
  if (!info.exists || !info.config_present) return "pending";
  return info.summary_status.empty() ? "pending" : info.summary_status;
}

std::string sweep_csv_row(const RunSpec& run, const std::string& run_dir) {
  std::string status = run_status(run, run_dir);
  std::map<std::string, std::string> j;
  if (status == "complete") {
    std::ifstream in(fs::path(run_dir) / "summary.json", std::ios::binary);
    std::stringstream ss;
    ss << in.rdbuf();
    try {
      j = flatten_json(ss.str());
    } catch (const RuntimeError&) {
      status = "unreadable";
    }
  }
  const bool ok = status == "complete";
  auto cell = [&](const std::string& key) { return ok ? number_or_nan(j, key) : std::string("nan"); };
  std::string row = head_cells(run) + "," + status + "," + cell("n_system") + "," + cell("measure.cycles");
  for (const auto& c : averaged_columns())
    row += "," + cell("measure.per_cycle." + c + ".mean") + "," + cell("measure.per_cycle." + c + ".stderr");
  row += "," + (ok && j.count("state_hash") ? j["state_hash"] : std::string(""));
  return row + "\n";
}

std::string sweep_csv(const SweepSpec& spec, const std::vector<RunSpec>& runs, const std::string& out_dir) {
  std::string out = sweep_csv_header(spec);
  for (const auto& r : runs) out += sweep_csv_row(r, (fs::path(out_dir) / r.name).string());
  return out;
}

}  // namespace wetdem::sweep

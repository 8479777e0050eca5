#include "run/summary.hpp"

#include <cstdlib>

#include <fmt/format.h>

#include <cmath>

#include "core/error.hpp"
#include "io/files.hpp"
#include "run/output_schemas.hpp"
#include "run/scenario.hpp"
#include "sim/simulation.hpp"
#include "wetdem_version.hpp"

namespace wetdem::run {

namespace {

using io::JsonDoc;

/// What the scalar fields of summary.json are computed from.
struct SummaryRow {
  const Simulation& sim;
  const SimConfig& cfg;
  const SummaryInput& in;
  Stored st;
  double e_l_balance;
  SummaryRow(const Simulation& s, const SimConfig& c, const SummaryInput& i)
      : sim(s),
        cfg(c),
        in(i),
        st(s.stored()),
        e_l_balance(s.ledger().e_w + s.ledger().e_bf - (st.total() - s.stored_at_start().total()) - s.ledger().e_bb) {}
};
using SR = SummaryRow;
using Field = Column<SR>;

template <class F>
Field f(std::string name, std::string unit, std::string meaning, F get) {
  return computed<SR>(std::move(name), std::move(unit), std::move(meaning), "", get);
}

double per_step_ns(double wall, std::int64_t steps, double particles) {
  return steps > 0 ? wall * 1e9 / (static_cast<double>(steps) * particles) : std::nan("");
}

Schema<SR> make_head() {
  return Schema<SR>(
      "summary.json",
      {
          f("wetdem_version", "–", "version of the program that wrote the file",
            [](const SR&) { return std::string(WETDEM_VERSION); }),
          f("status", "–", "`complete`, `interrupted` or `failed` (see above)",
            [](const SR& r) { return r.in.status; }),
          only_if(f("failure", "–", "of a failed run: `health` or `io`", [](const SR& r) { return r.in.failure; }),
                  [](const SR& r) { return !r.in.failure.empty(); }),
          only_if(
              f("message", "–", "what happened, where, and what to change", [](const SR& r) { return r.in.message; }),
              [](const SR& r) { return !r.in.message.empty(); }),
          f("scenario", "–", "`scenario.type` of the run", [](const SR& r) { return r.cfg.scenario; }),
          f("shortened", "–", "whether the protocol is shorter than the paper's",
            [](const SR& r) { return !shortened_note(r.sim).empty(); }),
          only_if(f("shortened_note", "–", "how it is shortened", [](const SR& r) { return shortened_note(r.sim); }),
                  [](const SR& r) { return !shortened_note(r.sim).empty(); }),
          f("steps", "–", "steps done", [](const SR& r) { return r.sim.step_count(); }),
          f("t", "τc", "time reached", [](const SR& r) { return r.sim.time(); }),
          f("dt", "τc", "time step", [](const SR& r) { return r.cfg.dt; }),
          f("n_system", "–", "system particles",
            [](const SR& r) { return static_cast<std::int64_t>(r.sim.particles().n_system); }),
          f("n_particles", "–", "all particles (system + wall)",
            [](const SR& r) { return static_cast<std::int64_t>(r.sim.particles().size()); }),
          f("threads", "–", "OpenMP threads of this process",
            [](const SR& r) { return static_cast<std::int64_t>(r.in.threads); }),
          f("wall_seconds", "s", "wall time of the whole run, earlier processes of a resumed run included",
            [](const SR& r) { return r.in.wall_seconds; }),
          f("ns_per_particle_step", "ns", "wall time of this process over its steps × all particles",
            [](const SR& r) {
              return per_step_ns(r.in.wall_this_process, r.in.steps_this_process,
                                 static_cast<double>(r.sim.particles().size()));
            }),
          f("ns_per_system_particle_step", "ns", "the same per system particle",
            [](const SR& r) {
              return per_step_ns(r.in.wall_this_process, r.in.steps_this_process,
                                 static_cast<double>(r.sim.particles().n_system));
            }),
          f("state_hash", "–", "FNV-1a of positions, velocities and spins in id order (hex)",
            [](const SR& r) { return fmt::format("{:016x}", r.sim.state_hash()); }),
      });
}

Schema<SR> make_derived() {
  const auto cell = [](const SR& r) { return has_cycles(r.sim); };
  return Schema<SR>(
      "derived",
      {
          f("kn_sim", "m̄/τc²", "normal spring constant in simulation units",
            [](const SR& r) { return r.cfg.law.normal.kn; }),
          f("kt_sim", "m̄/τc²", "tangential spring constant", [](const SR& r) { return r.cfg.law.tangential.kt; }),
          f("eta_n", "1/τc", "normal damping rate ηn", [](const SR& r) { return r.cfg.law.normal.eta_n; }),
          f("eta_t", "1/τc", "tangential damping rate ηt", [](const SR& r) { return r.cfg.law.tangential.eta_t; }),
          f("mu", "–", "friction coefficient μ", [](const SR& r) { return r.cfg.mu; }),
          f("sigma_sim", "m̄/τc²", "surface tension in simulation units", [](const SR& r) { return r.cfg.sigma_sim; }),
          f("tau_c_seconds", "s", "the time unit τc", [](const SR& r) { return r.cfg.tau_c_s; }),
          f("m_bar_kg", "kg", "the mass unit m̄", [](const SR& r) { return r.cfg.mass_kg; }),
          f("g_sim", "d̄/τc²", "gravity in simulation units (0 when off)", [](const SR& r) { return r.cfg.g_sim; }),
          only_if(f("steps_per_cycle", "–", "steps of a shear cycle, round(T/dt)",
                    [](const SR& r) { return static_cast<std::int64_t>(r.sim.clock()->steps_per_cycle()); }),
                  cell),
          only_if(f("period_effective", "τc", "the period actually used (a whole number of steps)",
                    [](const SR& r) { return r.sim.clock()->period_effective(); }),
                  cell),
          only_if(f("lx", "d̄", "box width between the side walls",
                    [](const SR& r) { return r.sim.scenario().report()->cell_width(); }),
                  [](const SR& r) {
                    return r.sim.scenario().report() && std::isfinite(r.sim.scenario().report()->cell_width());
                  }),
      });
}

Schema<SR> make_ledger() {
  const std::string E = "energy";
  return Schema<SR>(
      "ledger",
      {
          f("e_w", E, "final `e_w` of timeseries.csv", [](const SR& r) { return r.sim.ledger().e_w; }),
          f("e_bb", E, "final `e_bb`", [](const SR& r) { return r.sim.ledger().e_bb; }),
          f("e_bf", E, "final `e_bf`", [](const SR& r) { return r.sim.ledger().e_bf; }),
          f("e_damp_n", E, "final `e_damp_n`", [](const SR& r) { return r.sim.ledger().damp_n; }),
          f("e_damp_t", E, "final `e_damp_t`", [](const SR& r) { return r.sim.ledger().damp_t; }),
          f("e_slip", E, "final `e_slip`", [](const SR& r) { return r.sim.ledger().slip; }),
          f("e_l_direct", E, "final `e_l_direct`", [](const SR& r) { return r.sim.ledger().e_l_direct(); }),
          f("e_l_balance", E, "final `e_l_balance`", [](const SR& r) { return r.e_l_balance; }),
          f("e_l_paper", E, "final `e_l_paper`", [](const SR& r) { return r.e_l_balance - r.sim.ledger().e_bf; }),
          f("residual", E, "final `residual`", [](const SR& r) { return r.e_l_balance - r.sim.ledger().e_l_direct(); }),
          f("n_formed", "–", "final `n_formed`", [](const SR& r) { return r.sim.ledger().formed; }),
          f("n_ruptured", "–", "final `n_ruptured`", [](const SR& r) { return r.sim.ledger().ruptured; }),
      });
}

Schema<SR> make_stored_final() {
  const std::string E = "energy";
  return Schema<SR>("stored_final",
                    {
                        f("e_kin", E, "final `e_kin`", [](const SR& r) { return r.st.e_kin(); }),
                        f("e_kin_rot", E, "final `e_kin_rot`", [](const SR& r) { return r.st.e_kin_rot; }),
                        f("e_el_n", E, "final `e_el_n`", [](const SR& r) { return r.st.e_el_n; }),
                        f("e_el_t", E, "final `e_el_t`", [](const SR& r) { return r.st.e_el_t; }),
                        f("e_cap", E, "final `e_cap`", [](const SR& r) { return r.st.e_cap; }),
                        f("e_cap_overlap", E, "final `e_cap_overlap`", [](const SR& r) { return r.st.e_cap_overlap; }),
                        f("e_grav", E, "final `e_grav`", [](const SR& r) { return r.st.e_grav; }),
                        f("n_contacts", "–", "final `n_contacts`", [](const SR& r) { return r.st.n_contacts; }),
                        f("n_bridges", "–", "final `n_bridges`", [](const SR& r) { return r.st.n_bridges; }),
                    });
}

Schema<SR> make_tail() {
  return Schema<SR>(
      "summary.json",
      {
          f("neighbor_builds", "–", "neighbour list builds",
            [](const SR& r) { return static_cast<std::int64_t>(r.sim.neighbor().stats().builds); }),
          f("wetdem_commit", "–",
            "git commit the program was built from (`-dirty`: with uncommitted changes; `unknown`: built outside git)",
            [](const SR&) { return std::string(WETDEM_GIT_COMMIT); }),
          f("ended_by", "–",
            "what ended the run: `protocol` (shear cell: every phase done), `t_end` (time.t_end reached first; "
            "for a shear cell the protocol was cut), `health`, `io` or `signal`",
            [](const SR& r) { return r.in.ended_by; }),
      });
}

const Schema<SR>& head() {
  static const Schema<SR> s = make_head();
  return s;
}
const Schema<SR>& derived() {
  static const Schema<SR> s = make_derived();
  return s;
}
const Schema<SR>& ledger() {
  static const Schema<SR> s = make_ledger();
  return s;
}
const Schema<SR>& stored_final() {
  static const Schema<SR> s = make_stored_final();
  return s;
}
const Schema<SR>& tail() {
  static const Schema<SR> s = make_tail();
  return s;
}

JsonDoc cell_json(const Cell& c) {
  if (const auto* d = std::get_if<double>(&c)) return JsonDoc(*d);
  if (const auto* i = std::get_if<std::int64_t>(&c)) return JsonDoc(*i);
  if (const auto* b = std::get_if<bool>(&c)) return JsonDoc(*b);
  return JsonDoc(std::get<std::string>(c));
}

/// The fields of a table that are present for this row, into `obj`.
void put(JsonDoc& obj, const Schema<SR>& s, const SR& r) {
  for (const auto& c : s.columns())
    if (!c.present || c.present(r)) obj[c.name] = cell_json(c.get(r));
}

JsonDoc object_of(const Schema<SR>& s, const SR& r) {
  JsonDoc o = JsonDoc::object();
  put(o, s, r);
  return o;
}

JsonDoc phases(const Simulation& sim) {
  JsonDoc a = JsonDoc::array();
  for (const auto& h : sim.scenario().history()) {
    JsonDoc p = JsonDoc::object();
    p["phase"] = phase_name(h.phase);
    p["start_step"] = h.start_step;
    p["end_step"] = h.end_step;
    p["cycles"] = h.cycles;
    p["reason"] = h.reason;
    a.push_back(std::move(p));
  }
  return a;
}

}  // namespace

JsonDoc per_cycle_averages(const std::vector<CycleRow>& measure, double ns, unsigned caps) {
  JsonDoc out = JsonDoc::object();
  const Schema<CycleRow> cols = cycles_schema().subset(caps);
  for (const auto& col : cols.columns()) {
    if (col.identifies) continue;
    double sum = 0, sq = 0;
    std::size_t n = 0;
    for (const auto& r : measure) {
      const double v = cell_number(col.get(r));
      if (!std::isfinite(v)) continue;
      sum += v;
      ++n;
    }
    const double mean = n ? sum / static_cast<double>(n) : std::nan("");
    for (const auto& r : measure) {
      const double v = cell_number(col.get(r));
      if (std::isfinite(v)) sq += (v - mean) * (v - mean);
    }
    const double se = n > 1 ? std::sqrt(sq / static_cast<double>(n - 1) / static_cast<double>(n)) : std::nan("");
    JsonDoc m = JsonDoc::object();
    m["mean"] = mean;
    m["stderr"] = se;
    m["mean_per_particle"] = mean / ns;
    m["stderr_per_particle"] = se / ns;
    out[col.name] = std::move(m);
  }
  return out;
}

std::vector<std::pair<std::string, std::string>> provenance_of(const std::string& config_text) {
  std::vector<std::pair<std::string, std::string>> out;
  const std::string tag = "# provenance.";
  std::size_t pos = 0;
  while (pos < config_text.size()) {
    std::size_t e = config_text.find('\n', pos);
    if (e == std::string::npos) e = config_text.size();
    const std::string line = config_text.substr(pos, e - pos);
    pos = e + 1;
    if (line.rfind(tag, 0) != 0) {
      if (!line.empty() && line[0] != '#') break;  // the header comments only
      continue;
    }
    const auto eq = line.find(" = ");
    if (eq == std::string::npos) continue;
    out.emplace_back(line.substr(tag.size(), eq - tag.size()), line.substr(eq + 3));
  }
  return out;
}

JsonDoc units_of_files(const Simulation& sim) {
  const unsigned caps = capabilities(sim);
  JsonDoc u = JsonDoc::object();
  auto add = [&u](const auto& schema) {
    JsonDoc f = JsonDoc::object();
    for (const auto& c : schema.columns()) f[c.name] = c.unit;
    u[schema.file()] = std::move(f);
  };
  add(timeseries_schema().subset(caps));
  if (has_cycles(sim)) {
    add(cycles_schema().subset(caps));
    add(alpha_bins_schema().subset(caps));
  }
  if (sim.profiles()) add(profiles_schema());
  if (sim.profiles() && sim.config().profiles_alpha) add(profiles_alpha_schema());
  add(final_state_schema().subset(caps));
  if (sim.config().events) add(events_schema());
  return u;
}

JsonDoc summary_doc(const Simulation& sim, const SimConfig& c, const std::vector<CycleRow>& measure,
                    const SummaryInput& in) {
  const SummaryRow r(sim, c, in);
  JsonDoc j = JsonDoc::object();
  put(j, head(), r);
  j["derived"] = object_of(derived(), r);
  j["ledger"] = object_of(ledger(), r);
  j["stored_final"] = object_of(stored_final(), r);
  // the scenario's own scalars (a Lees–Edwards box: its size, the nominal I and Co)
  const ScenarioReport* report = sim.scenario().report();
  if (const auto vals = report ? report->summary_values() : std::vector<std::pair<std::string, double>>{};
      !vals.empty()) {
    JsonDoc sv = JsonDoc::object();
    for (const auto& [name, v] : vals) sv[name] = v;
    j["scenario"] = std::move(sv);
  }
  if (has_cycles(sim)) {
    j["phases"] = phases(sim);
    // averages over the measure cycles: mean and standard error, totals and per particle
    JsonDoc m = JsonDoc::object();
    m["cycles"] = static_cast<std::int64_t>(measure.size());
    m["per_cycle"] = per_cycle_averages(measure, static_cast<double>(sim.particles().n_system), capabilities(sim));
    j["measure"] = std::move(m);
  }
  j["units"] = units_of_files(sim);
  if (const auto prov = provenance_of(in.config_text); !prov.empty()) {
    JsonDoc p = JsonDoc::object();
    for (const auto& [k, v] : prov) {
      if (v.size() >= 2 && v.front() == '"' && v.back() == '"')
        p[k] = v.substr(1, v.size() - 2);
      else if (k == "step")
        p[k] = static_cast<std::int64_t>(std::strtoll(v.c_str(), nullptr, 10));
      else
        p[k] = std::strtod(v.c_str(), nullptr);
    }
    j["provenance"] = std::move(p);
  }
  JsonDoc timers = JsonDoc::object();
  for (std::size_t s = 0; s < static_cast<std::size_t>(Stage::count); ++s)
    timers[stage_name(static_cast<Stage>(s))] = sim.timers().seconds(static_cast<Stage>(s));
  j["timers_seconds"] = std::move(timers);
  put(j, tail(), r);
  return j;
}

std::string summary_markdown() {
  std::vector<ColumnDoc> d = head().docs();
  for (const auto* s : {&derived(), &ledger(), &stored_final()})
    for (auto& c : s->docs(s->file() + ".")) d.push_back(std::move(c));
  for (auto& c : tail().docs()) d.push_back(std::move(c));
  return markdown_table(d, "field");
}

std::string summary_field(const std::string& dir, const std::string& key) {
  const std::string path = dir + "/summary.json";
  if (!io::file_exists(path)) return "";
  try {
    const io::JsonDoc j = io::parse_json(io::read_file(path), path);
    const auto it = j.find(key);
    return it != j.end() && it->is_string() ? it->get<std::string>() : "";
  } catch (const std::exception&) {
    return "";
  }
}

}  // namespace wetdem::run

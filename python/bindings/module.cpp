// wetdem._wetdem: the compiled part of the Python module `wetdem` (docs/python.md).
//
// A top layer over wetdem_core, in the spirit of LAMMPS' `lammps` module: a Simulation
// built from the same config tree as `wetdem run` (TOML file, then "section.key" overrides
// through config::apply_override, exactly the path of --set, so a bad key or value raises
// with the CLI's message), stepped from Python, with the state exposed as read-only NumPy
// views over the simulator's own arrays (no copies), and `.run(out_dir)` through the run
// layer (run_simulation: the same files as the CLI).
//
// Views: the particle arrays are std::vectors that the neighbour rebuild re-sorts (system
// particles by cell) and may reallocate, so a view is valid until the next step()/run();
// every access of `.particles` returns fresh views (cheap: no copy). Each view keeps the
// Simulation alive (its base object). x, y, vx, vy, omega are writeable: NumPy writes go
// straight into the state, so the Simulation keeps a copy of those five arrays from when
// it handed them out and compares at its next use (step, run, save, contacts, stored,
// pressures, particles, sync): a change is checked (system particles only, finite, the
// health checks of a step: overlaps, escapes, speed against the skin) and undone with a
// ValueError when refused; an accepted one rebuilds the neighbour list and F(t)
// (Simulation::state_changed) before the next step or reading that needs them.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <exception>
#include <filesystem>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "contact/contact_table.hpp"
#include "core/error.hpp"
#include "io/config.hpp"
#include "neighbor/pair_list.hpp"
#include "run/runner.hpp"
#include "run/step_loop.hpp"
#include "scenario/scenario.hpp"
#include "sim/checkpoint.hpp"
#include "sim/sim_config.hpp"
#include "sim/simulation.hpp"

namespace py = pybind11;
using namespace wetdem;

namespace {

/// A Python value as the text after "key=" of --set, for config::apply_override. A str
/// for a string key becomes a TOML string (whatever it looks like); a str for another key
/// is passed as typed (`{"time.dt": "0.01"}` is `--set time.dt=0.01`, and a bad one gets
/// the CLI's message); bool, int and float become TOML values.
std::string toml_text(const std::string& key, const py::handle& v) {
  if (py::isinstance<py::bool_>(v)) return v.cast<bool>() ? "true" : "false";
  if (py::isinstance<py::str>(v)) {
    const config::KeyDef* k = config_registry()->find(key);
    if (!k || k->type != config::Type::string) return v.cast<std::string>();
    // a TOML basic string: the value arrives as the string itself, whatever it looks like
    std::string s = v.cast<std::string>(), out = "\"";
    for (unsigned char c : s) {
      if (c == '"' || c == '\\') {
        out += '\\';
        out += static_cast<char>(c);
      } else if (c < 0x20 || c == 0x7f) {
        static const char* hex = "0123456789ABCDEF";
        out += "\\u00";
        out += hex[c >> 4];
        out += hex[c & 15];
      } else {
        out += static_cast<char>(c);
      }
    }
    return out + "\"";
  }
  if (py::isinstance<py::int_>(v) || py::hasattr(v, "__index__")) return py::str(py::int_(v.attr("__index__")()));
  if (py::isinstance<py::float_>(v) || py::hasattr(v, "__float__")) {
    // repr is the shortest round-trip form and valid TOML (1e-05, 0.1, inf, nan); a
    // whole number keeps its ".0", so it stays a float
    return py::repr(py::float_(v.attr("__float__")()));
  }
  throw py::type_error("overrides['" + key + "']: a " + std::string(py::str(v.get_type().attr("__name__"))) +
                       " is not a config value (give a bool, int, float or str)");
}

/// The config tree of `wetdem run [CONFIG] --set k=v ...` (apps/wetdem/main.cpp make_tree).
config::Tree make_tree(const std::optional<std::string>& file, const py::dict& overrides) {
  config::Tree t = config_tree();
  if (file && !file->empty()) config::parse_file(*file, t);
  for (auto item : overrides) {
    if (!py::isinstance<py::str>(item.first)) throw py::type_error("overrides: keys are strings 'section.key'");
    const std::string key = item.first.cast<std::string>();
    config::apply_override(key + "=" + toml_text(key, item.second), t);
  }
  // particles.file as an absolute path, so OUT/config.toml is self-contained
  if (t.is_set("particles.file")) {
    std::string f = t.get_string("particles.file");
    if (!f.empty() && f[0] != '/') {
      const std::string base = t.origin("particles.file").rfind("--set", 0) == 0 ? "." : t.base_dir;
      f = std::filesystem::absolute(std::filesystem::path(base) / f).lexically_normal().string();
      t.set("particles.file", f, t.origin("particles.file"));
    }
  }
  return t;
}

/// The Simulation as Python sees it: the simulator plus the config tree it was built from
/// and the last sample (pressures and stress tensor) a step produced.
class PySimulation {
 public:
  PySimulation(const std::optional<std::string>& file, const py::dict& overrides, int threads)
      : tree_(make_tree(file, overrides)), cfg_(resolve(tree_)), threads_(checked_threads(threads)) {
    try {
      sim_ = std::make_unique<Simulation>(cfg_);
    } catch (const RuntimeError& e) {
      throw InputError(std::string("the initial configuration cannot be set up: ") + e.what());
    }
    sim_->set_threads(threads_);
    check_periodic_box(*sim_, cfg_);  // run/runner.hpp: what run_simulation checks
    try {
      sim_->check_health();
    } catch (const HealthError& e) {
      throw InputError(std::string("the initial configuration fails a health check, before any step: ") + e.what());
    }
    sample_ = sim_->make_sample(sim_->last_totals());
    sample_step_ = 0;
  }

  /// `Simulation.from_run(dir, config, overrides)`: `wetdem run [CONFIG] --set ... --from DIR`
  /// up to its first step (run/runner.hpp simulation_from_run).
  PySimulation(const std::string& from_dir, const std::optional<std::string>& file, const py::dict& overrides,
               int threads)
      : run_tree_(make_tree(file, overrides)), threads_(checked_threads(threads)) {
    from_dir_ = from_dir;
    config_file_given_ = file && !file->empty();
    tree_ = run_tree_;
    sim_ = simulation_from_run(from_dir, tree_, config_file_given_, threads_);
    cfg_ = sim_->config();
    sample_ = sim_->make_sample(sim_->last_totals());
    sample_step_ = 0;
  }

  static int checked_threads(int n) {
    if (n < 1 || n > 1024)
      throw InputError(fmt::format("threads = {} is out of range: allowed 1 to 1024 (as wetdem run --threads)", n));
    return n;
  }

  /// The simulation Python sees: this object's, or during run()'s callback the run's.
  Simulation& S() { return active_ ? *active_ : *sim_; }
  Simulation& sim() { return S(); }
  /// The simulation for a use that needs the rebuilt list and forces after a write.
  Simulation& ready() {
    sync();
    if (pending_) {
      S().state_changed();
      pending_ = false;
      if (shadowed_) take_shadow();  // the rebuild may have re-sorted the particles
    }
    return S();
  }

  // ---- writes through the views ----
  static constexpr const char* kWritable[5] = {"x", "y", "vx", "vy", "omega"};
  std::vector<double>& writable(int k) {
    Particles& p = S().particles();
    std::vector<double>* a[5] = {&p.x, &p.y, &p.vx, &p.vy, &p.omega};
    return *a[k];
  }
  /// Keep a copy of the writable arrays (they are being handed out).
  void take_shadow() {
    for (int k = 0; k < 5; ++k) shadow_[k] = writable(k);
    shadowed_ = true;
  }
  [[noreturn]] void refuse(const std::string& msg) {
    for (int k = 0; k < 5; ++k) std::copy(shadow_[k].begin(), shadow_[k].end(), writable(k).begin());
    throw InputError(msg + "; the write is undone");
  }
  /// Check what was written into the views since they were handed out (see the top).
  void sync() {
    if (!shadowed_) return;
    const Particles& p = S().particles();
    bool changed = false, moved = false;
    for (int k = 0; k < 5; ++k) {
      const std::vector<double>& a = writable(k);
      const std::vector<double>& s = shadow_[k];
      if (a.size() != s.size()) {  // not written through a view (a step in between)
        take_shadow();
        return;
      }
      if (std::memcmp(a.data(), s.data(), a.size() * sizeof(double)) == 0) continue;
      changed = true;
      moved = moved || k < 2;
      for (std::size_t i = 0; i < a.size(); ++i) {
        if (std::memcmp(&a[i], &s[i], sizeof(double)) == 0) continue;
        if (i >= p.n_system)
          refuse(fmt::format(
              "particles['{}'][{}] = {}: particle id {} is a {} particle, which its scenario moves; allowed: "
              "the system particles, indices [0, {})",
              kWritable[k], i, a[i], p.id[i], group_name(p.group[i]), p.n_system));
        if (!std::isfinite(a[i]))
          refuse(fmt::format("particles['{}'][{}] = {} (particle id {}): allowed a finite number", kWritable[k], i,
                             a[i], p.id[i]));
      }
    }
    if (!changed) return;
    if (moved) check_overlaps();
    try {
      S().check_health(true);
    } catch (const HealthError& e) {
      refuse(std::string("the written state fails a health check: ") + e.what());
    }
    pending_ = true;
    take_shadow();
  }
  /// The overlaps of the written positions against health.max_overlap, every pair (walls
  /// included), from a list built for them on a copy.
  void check_overlaps() {
    Particles q = S().particles();
    PairList pl;
    std::vector<std::int32_t> perm;
    NeighborBuilder nb(cfg_.skin, false);
    nb.build(q, S().domain(), 0.0, pl, perm);
    for (std::size_t k = 0; k < pl.size(); ++k) {
      const auto i = static_cast<std::size_t>(pl.i[k]), j = static_cast<std::size_t>(pl.j[k]);
      double dx = q.x[i] - q.x[j], dy = q.y[i] - q.y[j];
      S().domain().min_image(dx, dy);
      const double ov = pl.dsum_half[k] - std::sqrt(dx * dx + dy * dy);
      const double dmin = std::min(q.d[i], q.d[j]);
      if (ov > cfg_.max_overlap * dmin)
        refuse(fmt::format(
            "particles['x'], ['y']: particles id {} and id {} would overlap by {:.4g}, {:.3g} of the smaller "
            "diameter: allowed at most health.max_overlap = {}",
            q.id[i], q.id[j], ov, ov / dmin, cfg_.max_overlap));
    }
  }

  // ---- checkpoints ----
  void save(const std::string& path) {
    Simulation& s = ready();
    RunnerState rs;
    rs.config_text = config::render(tree_, resolved_extras(cfg_));
    write_checkpoint(path, s, rs);
  }
  void load(const std::string& path) {
    if (active_) throw py::value_error("load(): not inside run()'s callback");
    sync();
    RunnerState rs;
    load_checkpoint(path, *sim_, rs);
    pending_ = false;
    if (shadowed_) take_shadow();
    sample_ = S().make_sample(S().last_totals());
    sample_step_ = S().step_count();
  }
  const SimConfig& cfg() const { return cfg_; }
  const config::Tree& tree() const { return tree_; }

  /// Up to n steps (fewer when the run finishes); returns the steps done. The GIL is
  /// released while stepping; Ctrl-C is noticed every 1000 steps.
  std::int64_t step(std::int64_t n) {
    if (n < 0) throw py::value_error("step(n): n must be >= 0");
    if (active_) throw py::value_error("step(): not inside run()'s callback (run() steps)");
    ready();
    std::int64_t done = 0;
    while (done < n && !S().finished()) {
      const std::int64_t chunk = std::min<std::int64_t>(n - done, 1000);
      {
        py::gil_scoped_release nogil;
        for (std::int64_t k = 0; k < chunk && !S().finished(); ++k, ++done) {
          const StepEvents ev = run::guarded_step(*sim_, cfg_);
          if (ev.sampled) {
            sample_ = ev.sample;
            sample_step_ = S().step_count();
          }
          if (S().step_count() % cfg_.health_every == 0 || S().finished()) S().check_health();
        }
      }
      if (shadowed_) take_shadow();
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
    }
    return done;
  }

  /// Run this simulation's config from its start to the end through the run layer, with
  /// every output of `wetdem run` (checkpoints included) in out_dir; afterwards this object
  /// holds the final state (loaded from the run's last checkpoint).
  int run(const std::string& out_dir, bool quiet, const py::object& callback, std::int64_t every,
          const py::object& self) {
    if (active_) throw py::value_error("run(): not inside run()'s callback");
    if (!callback.is_none() && !PyCallable_Check(callback.ptr()))
      throw py::type_error("run(callback=...): the callback must be callable (it is called as callback(sim))");
    if (!callback.is_none() && every < 1)
      throw InputError(
          fmt::format("run(every = {}): out of range: allowed every ≥ 1 (steps between two callback calls)", every));
    if (sim_->step_count() != 0)
      throw py::value_error("run(): this Simulation has already done " + std::to_string(sim_->step_count()) +
                            " steps; run() starts from step 0 (make a new Simulation, or keep stepping with step())");
    ready();
    RunOptions opt;
    opt.out_dir = out_dir;
    opt.from_dir = from_dir_;
    opt.config_file_given = config_file_given_;
    std::exception_ptr failure;  // what the callback raised (re-raised once the run has stopped)
    if (!callback.is_none()) {
      opt.callback_every = every;
      opt.callback = [&](Simulation& running) -> bool {
        py::gil_scoped_acquire gil;
        active_ = &running;
        shadowed_ = pending_ = false;
        bool go = true;
        try {
          const py::object r = callback(self);
          ready();  // what the callback wrote, checked and applied before the next step
          go = !(py::isinstance<py::bool_>(r) && !r.cast<bool>());
        } catch (...) {
          failure = std::current_exception();
          go = false;
        }
        shadowed_ = pending_ = false;  // views of the run's simulation end with the callback
        active_ = nullptr;
        return go;
      };
    }
    opt.threads = threads_;
    opt.quiet = quiet;
    int rc = 0;
    {
      py::gil_scoped_release nogil;
      rc = run_simulation(from_dir_.empty() ? tree_ : run_tree_, opt);
    }
    if (rc == 0 || rc >= 128 || rc == kStoppedByCallback) {
      RunnerState rs;
      const std::string ck = out_dir + "/checkpoint.bin";
      if (std::filesystem::exists(ck)) {
        load_checkpoint(ck, *sim_, rs);
        if (shadowed_) take_shadow();
        sample_ = sim_->make_sample(sim_->last_totals());
        sample_step_ = sim_->step_count();
      }
    }
    if (failure) std::rethrow_exception(failure);
    if (rc == kStoppedByCallback) return rc;
    if (rc >= 128) {
      PyErr_SetNone(PyExc_KeyboardInterrupt);
      throw py::error_already_set();
    }
    if (rc != 0)
      throw RuntimeError("run() failed (exit code " + std::to_string(rc) + "); the outputs so far are in " + out_dir);
    return rc;
  }

  const Sample& last_sample() const { return sample_; }
  std::int64_t last_sample_step() const { return sample_step_; }
  int threads() const { return threads_; }
  void set_threads(int n) {
    threads_ = checked_threads(n);
    sim_->set_threads(threads_);
  }

 private:
  config::Tree run_tree_;  ///< from_run: the config as given (run_simulation completes it again)
  config::Tree tree_;
  SimConfig cfg_;
  int threads_ = 1;
  std::string from_dir_;  ///< from_run: the source run
  bool config_file_given_ = false;
  std::unique_ptr<Simulation> sim_;
  std::vector<double> shadow_[5];  ///< the writable arrays as handed out
  bool shadowed_ = false;          ///< writable views were handed out
  bool pending_ = false;           ///< an accepted write awaits state_changed()
  Simulation* active_ = nullptr;   ///< during run()'s callback: the run's simulation
  Sample sample_;
  std::int64_t sample_step_ = 0;
};

/// A str or os.PathLike as a path string.
std::string fspath(const py::object& p) {
  return py::module_::import("os").attr("fspath")(p).cast<std::string>();
}

/// A read-only 1-D view of v with `owner` (the Python Simulation) as its base: no copy.
template <class T, class Elem = T>
py::array view(const std::vector<T>& v, std::size_t n, const py::handle& owner, bool writeable = false) {
  static_assert(sizeof(T) == sizeof(Elem));
  py::array_t<Elem> a({static_cast<py::ssize_t>(n)}, {static_cast<py::ssize_t>(sizeof(T))},
                      reinterpret_cast<const Elem*>(v.data()), owner);
  // pybind11 makes an array over borrowed memory writeable; the read-only ones are cleared
  if (!writeable) a.attr("flags").attr("writeable") = false;
  return py::array(std::move(a));
}

py::dict particles_dict(PySimulation& self, const py::handle& owner) {
  self.sync();
  self.sim().before_state_write();  // the views are writable
  self.take_shadow();
  const Particles& p = self.sim().particles();
  const std::size_t n = p.size();
  py::dict d;
  d["x"] = view(p.x, n, owner, true);
  d["y"] = view(p.y, n, owner, true);
  d["vx"] = view(p.vx, n, owner, true);
  d["vy"] = view(p.vy, n, owner, true);
  d["omega"] = view(p.omega, n, owner, true);
  d["d"] = view(p.d, n, owner);
  d["m"] = view(p.m, n, owner);
  d["id"] = view(p.id, n, owner);
  d["group"] = view<Group, std::uint8_t>(p.group, n, owner);
  d["wall"] = view(p.wall, n, owner);
  d["fx"] = view(p.fx, n, owner);
  d["fy"] = view(p.fy, n, owner);
  d["torque"] = view(p.tq, n, owner);
  // output.dissipation: each particle's share of the losses (kept by id: read-only copies in
  // the views' particle order)
  const LossShares& sh = self.sim().loss_shares();
  const std::vector<double> now = sh.on ? self.sim().loss_shares_now() : std::vector<double>{};
  if (sh.on)
    for (std::size_t c = 0; c < LossShares::kChannels; ++c) {
      py::array_t<double> a(static_cast<py::ssize_t>(n));
      for (std::size_t k = 0; k < n; ++k)
        a.mutable_at(static_cast<py::ssize_t>(k)) = now[LossShares::kChannels * static_cast<std::size_t>(p.id[k]) + c];
      a.attr("flags").attr("writeable") = false;
      d[LossShares::kNames[c]] = a;
    }
  return d;
}

py::dict contacts_dict(PySimulation& self) {
  Simulation& s = self.ready();
  const auto recs = contact::contact_table(s.particles(), s.pairs(), s.domain(), s.force_params());
  const auto n = static_cast<py::ssize_t>(recs.size());
  py::array_t<std::int32_t> i(n), j(n), idi(n), idj(n);
  py::array_t<double> fn(n), ft(n), fcap(n), S(n), dx(n), dy(n);
  py::array_t<bool> contact(n), bridge(n);
  const Particles& p = s.particles();
  for (py::ssize_t k = 0; k < n; ++k) {
    const auto& r = recs[static_cast<std::size_t>(k)];
    i.mutable_at(k) = r.i;
    j.mutable_at(k) = r.j;
    idi.mutable_at(k) = p.id[static_cast<std::size_t>(r.i)];
    idj.mutable_at(k) = p.id[static_cast<std::size_t>(r.j)];
    fn.mutable_at(k) = r.fn;
    ft.mutable_at(k) = r.ft;
    fcap.mutable_at(k) = r.fcap;
    S.mutable_at(k) = -r.overlap;
    dx.mutable_at(k) = r.dx;
    dy.mutable_at(k) = r.dy;
    contact.mutable_at(k) = r.contact;
    bridge.mutable_at(k) = r.bridge;
  }
  py::dict d;
  d["i"] = i;
  d["j"] = j;
  d["id_i"] = idi;
  d["id_j"] = idj;
  d["fn"] = fn;
  d["ft"] = ft;
  d["fcap"] = fcap;
  d["S"] = S;
  d["dx"] = dx;
  d["dy"] = dy;
  d["contact"] = contact;
  d["bridge"] = bridge;
  if (s.loss_shares().on) {  // output.dissipation: each contact's own losses since it formed
    const auto own = own_loss_arrays(s.pairs());
    for (std::size_t c = 0; c < LossShares::kOwnChannels; ++c) {
      py::array_t<double> a(n);
      for (py::ssize_t k = 0; k < n; ++k)
        a.mutable_at(k) = (*own[c])[static_cast<std::size_t>(recs[static_cast<std::size_t>(k)].q)];
      a.attr("flags").attr("writeable") = false;
      d[LossShares::kNames[c]] = a;
    }
  }
  return d;
}

py::dict ledger_dict(const Ledger& l) {
  py::dict d;
  d["e_w"] = l.e_w;
  d["e_bb"] = l.e_bb;
  d["e_bf"] = l.e_bf;
  d["e_damp_n"] = l.damp_n;
  d["e_damp_t"] = l.damp_t;
  d["e_slip"] = l.slip;
  d["e_l_direct"] = l.e_l_direct();
  d["n_formed"] = l.formed;
  d["n_ruptured"] = l.ruptured;
  return d;
}

py::dict stored_dict(const Stored& s) {
  py::dict d;
  d["e_kin"] = s.e_kin();
  d["e_kin_trans"] = s.e_kin_trans;
  d["e_kin_rot"] = s.e_kin_rot;
  d["e_el_n"] = s.e_el_n;
  d["e_el_t"] = s.e_el_t;
  d["e_cap"] = s.e_cap;
  d["e_cap_overlap"] = s.e_cap_overlap;
  d["e_grav"] = s.e_grav;
  d["total"] = s.total();
  d["n_contacts"] = s.n_contacts;
  d["n_bridges"] = s.n_bridges;
  d["max_overlap"] = s.max_overlap;
  return d;
}

}  // namespace

PYBIND11_MODULE(_wetdem, m) {
  m.doc() = "wetdem: 2D DEM of sheared wet and dry granular packs (the compiled part; see docs/python.md)";
  m.attr("__version__") = WETDEM_VERSION;

  // InputError is a ValueError; HealthError a wetdem.RuntimeError (a RuntimeError)
  static py::exception<InputError> input_error(m, "InputError", PyExc_ValueError);
  static py::exception<RuntimeError> runtime_error(m, "RuntimeError", PyExc_RuntimeError);
  static py::exception<HealthError> health_error(m, "HealthError", runtime_error.ptr());
  // most derived first: HealthError is a RuntimeError
  py::register_exception_translator([](std::exception_ptr e) {
    try {
      if (e) std::rethrow_exception(e);
    } catch (const HealthError& x) {
      PyErr_SetString(health_error.ptr(), x.what());
    } catch (const InputError& x) {
      PyErr_SetString(input_error.ptr(), x.what());
    } catch (const RuntimeError& x) {
      PyErr_SetString(runtime_error.ptr(), x.what());
    }
  });

  py::class_<PySimulation>(m, "Simulation", R"doc(
A wetdem simulation, built as `wetdem run [config] --set key=value ...` builds it.

config: path of a TOML config file, or None for the built-in default (the shortened wet
shear cell). overrides: {"section.key": value}, each validated exactly as --set is (a bad
key or value raises wetdem.InputError with the CLI's message). threads: OpenMP threads
(results are bit-identical for any number).
)doc")
      .def(py::init([](const py::object& config, const py::dict& overrides, int threads) {
             std::optional<std::string> file;
             if (!config.is_none()) file = fspath(config);
             return std::make_unique<PySimulation>(file, overrides, threads);
           }),
           py::arg("config") = py::none(), py::arg("overrides") = py::dict(), py::arg("threads") = 1)
      .def_static(
          "from_run",
          [](const py::object& dir, const py::object& config, const py::dict& overrides, int threads) {
            std::optional<std::string> file;
            if (!config.is_none()) file = fspath(config);
            return std::make_unique<PySimulation>(fspath(dir), file, overrides, threads);
          },
          py::arg("dir"), py::arg("config") = py::none(), py::arg("overrides") = py::dict(), py::arg("threads") = 1,
          R"doc(A new run from the last state of the run in `dir`, as `wetdem run [CONFIG] --set ... --from DIR`
builds it: the run's final (or newest) checkpoint, its particles and pair history, at step 0 with
the new config (`config`: a TOML file; None: the source run's config; `overrides` on top).
`run(out)` then writes that new run as `wetdem run --from DIR --out OUT` does.)doc")
      .def(
          "save", [](PySimulation& s, const py::object& path) { s.save(fspath(path)); }, py::arg("path"),
          "Write the complete state to a checkpoint file (the engine's format, as checkpoint.bin); load(path) "
          "restores it bit for bit.")
      .def(
          "load", [](PySimulation& s, const py::object& path) { s.load(fspath(path)); }, py::arg("path"),
          "Overwrite the state from a checkpoint (save(path), or a run's OUT/checkpoint.bin) of a Simulation with "
          "the same particles and scenario; a bad or foreign file raises InputError and changes nothing.")
      .def(
          "sync", [](PySimulation& s) { s.ready(); },
          "Check now what was written into the views (otherwise checked at the next step() or reading): "
          "a refused write raises InputError (a ValueError) and is undone.")
      .def("step", &PySimulation::step, py::arg("n") = 1,
           "Advance up to n steps (fewer if the run finishes); returns the number of steps done. "
           "Views from .particles are invalid afterwards: take them again.")
      .def(
          "run",
          [](py::object self, const py::object& out_dir, bool quiet, const py::object& callback, std::int64_t every) {
            return self.cast<PySimulation&>().run(fspath(out_dir), quiet, callback, every, self);
          },
          py::arg("out_dir") = "out", py::arg("quiet") = true, py::arg("callback") = py::none(),
          py::arg("every") = 1000,
          R"doc(Run the config from step 0 to the end with every output of `wetdem run` (checkpoints
included) in out_dir; this object then holds the final state. Returns 0.

callback(sim), if given, is called after every `every`-th step with this Simulation showing
the running state (its views valid during the call only; writes into them are checked and
applied). Returning False stops the run as Ctrl-C does: a checkpoint and an "interrupted"
summary in out_dir (`wetdem run --resume out_dir` continues it); run() then returns 3 and
this object holds the state of the stop. An exception in the callback stops it the same
way and is raised again from run().)doc")
      .def_property_readonly(
          "time", [](PySimulation& s) { return s.sim().time(); }, "time in τc (step_count × dt)")
      .def_property_readonly(
          "dt", [](PySimulation& s) { return s.cfg().dt; }, "time step in τc")
      .def_property_readonly(
          "step_count", [](PySimulation& s) { return s.sim().step_count(); }, "steps done")
      .def_property_readonly(
          "finished", [](PySimulation& s) { return s.sim().finished(); },
          "the run has reached its end (protocol done, or time.t_end)")
      .def_property_readonly(
          "phase", [](PySimulation& s) { return std::string(phase_name(s.sim().phase())); },
          "compress, shear_servo, shear_fixed, measure, done; free for the particles scenario")
      .def_property_readonly(
          "cycle", [](PySimulation& s) { return s.sim().cycle(); },
          "shear cycle of the step just completed (1-based; 0 before shearing)")
      .def_property_readonly(
          "alpha", [](PySimulation& s) { return s.sim().alpha() * 180.0 / 3.14159265358979323846; },
          "shear angle α in degrees")
      .def_property_readonly(
          "n_system", [](PySimulation& s) { return s.sim().particles().n_system; },
          "particles [0, n_system) are the integrated ones; walls follow")
      .def_property_readonly(
          "particles", [](py::object self) { return particles_dict(self.cast<PySimulation&>(), self); },
          "dict of NumPy views over the particle arrays (x, y, vx, vy, omega writeable, d, m, id, "
          "group, wall, fx, fy, torque read-only), no copies; with output.dissipation also d_damp_n, d_damp_t, "
          "d_slip, d_bb (each particle's share of the losses; read-only copies); valid until the next step(). A write "
          "is "
          "checked at the next use (or sync()) and undone with InputError when refused")
      .def("_buffer_addresses",
           [](PySimulation& s) {
             // the addresses of the simulator's own arrays now (tests: views are not copies)
             const Particles& p = s.sim().particles();
             auto a = [](const auto& v) { return reinterpret_cast<std::uintptr_t>(v.data()); };
             py::dict d;
             d["x"] = a(p.x);
             d["y"] = a(p.y);
             d["vx"] = a(p.vx);
             d["vy"] = a(p.vy);
             d["omega"] = a(p.omega);
             d["d"] = a(p.d);
             d["m"] = a(p.m);
             d["id"] = a(p.id);
             d["group"] = a(p.group);
             d["wall"] = a(p.wall);
             d["fx"] = a(p.fx);
             d["fy"] = a(p.fy);
             d["torque"] = a(p.tq);
             return d;
           })
      .def_property_readonly(
          "contacts", &contacts_dict,
          "the touching or bridged pairs now: dict of arrays i, j (particle indices), id_i, id_j, fn, "
          "ft, fcap, S (surface separation), dx, dy, contact, bridge; with output.dissipation also d_damp_n, "
          "d_damp_t, d_slip (each contact's own losses since it formed)")
      .def_property_readonly(
          "ledger", [](PySimulation& s) { return ledger_dict(s.sim().ledger()); },
          "cumulative energy ledger (timeseries.csv names)")
      .def_property_readonly(
          "stored", [](PySimulation& s) { return stored_dict(s.ready().stored()); },
          "stored energies and counts now (timeseries.csv names)")
      .def_property_readonly(
          "pressures",
          [](PySimulation& s) {
            const Sample now = s.ready().make_sample(s.sim().last_totals());
            py::dict d;
            d["p1"] = now.p1;
            d["p2"] = now.p2;
            d["p_cf"] = now.p_cf;
            d["gap"] = now.gap;
            return d;
          },
          "wall pressures p1 (top), p2 (bottom), p_cf and the gap, now (nan without walls)")
      .def_property_readonly(
          "stress",
          [](PySimulation& s) {
            const Sample& smp = s.last_sample();
            py::dict d;
            d["sxx"] = smp.sxx;
            d["sxy"] = smp.sxy;
            d["syy"] = smp.syy;
            d["p_stress"] = smp.p_stress;
            d["step"] = s.last_sample_step();
            return d;
          },
          "stress tensor (compression positive) of the last sampled step (its number: 'step')")
      .def_property_readonly(
          "state_hash", [](PySimulation& s) { return s.ready().state_hash(); },
          "determinism hash of positions, velocities and spins in id order")
      .def_property("threads", &PySimulation::threads, &PySimulation::set_threads,
                    "OpenMP threads, 1 … 1024 (results are bit-identical for any number)")
      .def_property_readonly(
          "domain",
          [](PySimulation& s) {
            const Domain& dm = s.sim().domain();
            py::dict d;
            d["periodic_x"] = dm.periodic_x;
            d["periodic_y"] = dm.periodic_y;
            d["xlo"] = dm.xlo;
            d["xhi"] = dm.xhi;
            d["ylo"] = dm.ylo;
            d["yhi"] = dm.yhi;
            return d;
          },
          "the box: periodic_x, periodic_y, xlo, xhi, ylo, yhi")
      .def_property_readonly(
          "config_toml", [](PySimulation& s) { return config::render(s.tree(), resolved_extras(s.cfg())); },
          "the fully resolved config as TOML (what OUT/config.toml holds)")
      .def("__repr__", [](PySimulation& s) {
        return "<wetdem.Simulation step " + std::to_string(s.sim().step_count()) + ", phase " +
               phase_name(s.sim().phase()) + ", " + std::to_string(s.sim().particles().size()) + " particles>";
      });

  m.def(
      "group_names",
      []() {
        return std::vector<std::string>{group_name(Group::system), group_name(Group::fixed), group_name(Group::driven)};
      },
      "names of the particle groups by their code in particles['group']");
}

#include "run/run_files.hpp"

#include "run/output_schemas.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <utility>

#include "core/error.hpp"
#include "io/files.hpp"
#include "io/vti.hpp"

namespace wetdem::run {

RunFiles::RunFiles(const std::string& out, const SimConfig& cfg, bool cycles)
    : cycles_(cycles),
      snapshots_on_(cfg.snapshot_every > 0 || cfg.final_snapshot),
      trajectory_(cfg.h5md || cfg.gsd),
      events_on_(cfg.events),
      profiles_on_(cfg.profiles),  // with cycles, or windows (profiles.every): the simulation refuses others
      alpha_on_(cfg.profiles && cfg.profiles_alpha),
      maps_on_(cfg.profiles && cfg.profile.map),
      out_(out),
      snaps_(out, cfg.snapshot_format, cfg.vtk_encoding, cfg.h5md, cfg.gsd) {}

void check_stream_lengths(const std::string& out, const RunnerState& rs) {
  const std::pair<std::string, std::uint64_t> streams[] = {
      {timeseries_schema().file(), rs.off_timeseries}, {cycles_schema().file(), rs.off_cycles},
      {alpha_bins_schema().file(), rs.off_bins},       {events_schema().file(), rs.off_events},
      {profiles_schema().file(), rs.off_profiles},     {profiles_alpha_schema().file(), rs.off_profiles_alpha},
      {"snapshots/index.csv", rs.off_snap_index},      {"snapshots/dump.lammpstrj", rs.off_dump}};
  for (const auto& [name, offset] : streams) {
    if (offset == 0) continue;
    const std::string f = out + "/" + name, part = f + ".partial";
    std::error_code ec;
    const std::string& which = std::filesystem::exists(part, ec) ? part : f;
    const auto size = std::filesystem::file_size(which, ec);
    if (ec || size < offset)
      throw InputError(
          fmt::format("--resume '{}': its checkpoint continues '{}' at byte {}, but the file {}: it was cut, "
                      "replaced or removed since, and this checkpoint cannot be used with it (nothing was "
                      "changed); start the run again, or restore the file",
                      out, which, offset, ec ? "is missing" : fmt::format("has only {} bytes", size)));
  }
}

namespace {
/// The header line of the stream a resumed run continues (NAME.partial), split.
std::vector<std::string> stream_header(const std::string& path) {
  const std::string part = path + ".partial";
  if (!io::file_exists(part)) return {};
  const std::string text = io::read_file(part);
  return split_csv_line(text.substr(0, text.find('\n')));
}

template <class Row>
Schema<Row> run_columns(const Schema<Row>& all, unsigned caps, bool resume, const std::string& path) {
  if (resume)
    if (const auto head = stream_header(path); !head.empty()) return all.select(head);
  return all.subset(caps);
}
}  // namespace

void RunFiles::open(bool resume, const RunnerState& rs, const Simulation& sim) {
  const unsigned caps = capabilities(sim);
  const std::string ts_path = out_ + "/" + timeseries_schema().file(), cyc_path = out_ + "/" + cycles_schema().file();
  const std::string bin_path = out_ + "/" + alpha_bins_schema().file();
  ts_schema_ = run_columns(timeseries_schema(), caps, resume, ts_path);
  cyc_schema_ = run_columns(cycles_schema(), caps, resume && cycles_, cyc_path);
  bin_schema_ = run_columns(alpha_bins_schema(), caps, resume && cycles_, bin_path);
  ts_.open(ts_path, resume ? rs.off_timeseries : 0);
  if (!resume) ts_.write(ts_schema_.header());
  if (cycles_) {
    cyc_.open(cyc_path, resume ? rs.off_cycles : 0);
    bins_.open(bin_path, resume ? rs.off_bins : 0);
    if (!resume) {
      cyc_.write(cyc_schema_.header());
      bins_.write(bin_schema_.header());
    }
  }
  if (events_on_) {
    ev_.open(out_ + "/" + events_schema().file(), resume ? rs.off_events : 0);
    if (!resume) ev_.write(events_schema().header());
  }
  if (profiles_on_) {
    prof_.open(out_ + "/" + profiles_schema().file(), resume ? rs.off_profiles : 0);
    if (!resume) prof_.write(profiles_schema().header());
  }
  if (alpha_on_) {
    prof_alpha_.open(out_ + "/" + profiles_alpha_schema().file(), resume ? rs.off_profiles_alpha : 0);
    if (!resume) prof_alpha_.write(profiles_alpha_schema().header());
  }
  if (maps_on_) io::make_dirs(out_ + "/maps");
  if (snapshots_on_) snaps_.open(resume, rs.snapshot_count, rs.off_snap_index, rs.off_dump);
}

void RunFiles::events(const Simulation& sim) {
  if (!events_on_) return;
  for (const BridgeEvent& e : sim.bridge_events().fresh()) ev_.write(events_schema().row(e));
}

void RunFiles::snapshot(const Simulation& sim) {
  SnapshotFrame f = snapshot_frame(sim);
  if (trajectory_) {
    // the energy columns read only the stored energies and the ledger, not the sample
    const TimeseriesRow row(sim, sim.make_sample(sim.last_totals()));
    for (const auto& c : ts_schema_.columns())
      if (c.unit == "energy") f.observables.push_back({c.name, c.unit, cell_number(c.get(row))});
  }
  snaps_.write(f, sim.threads());
}

void RunFiles::timeseries(const Simulation& sim, const Sample& s) {
  ts_.write(ts_schema_.row(TimeseriesRow(sim, s)));
}

void RunFiles::cycle(const StepEvents& ev) {
  cyc_.write(cyc_schema_.row(ev.cycle_row));
  for (const auto& b : ev.bin_rows) bins_.write(bin_schema_.row(b));
  profiles(ev, "cycle");
}

void RunFiles::window(const StepEvents& ev) {
  profiles(ev, "window");
}

void RunFiles::profiles(const StepEvents& ev, const char* map_prefix) {
  if (profiles_on_)
    for (const auto& r : ev.profile_rows) prof_.write(profiles_schema().row(r));
  if (alpha_on_)
    for (const auto& r : ev.profile_alpha_rows) prof_alpha_.write(profiles_alpha_schema().row(r));
  if (!maps_on_ || !ev.map_ready) return;
  const ProfileMap& m = ev.profile_map;
  const io::ImageGrid g{m.nx, m.ny, m.x0, m.y0, m.dx, m.dy};
  const std::string vti = io::image_data_vti(g, {{map_prefix, m.cycle}, {"n_samples", m.n_samples}},
                                             {{"e_damp_n", {&m.e_damp_n}},
                                              {"e_damp_t", {&m.e_damp_t}},
                                              {"e_slip", {&m.e_slip}},
                                              {"e_bb", {&m.e_bb}},
                                              {"n_ruptured", {&m.n_ruptured}},
                                              {"phi", {&m.phi}},
                                              {"velocity", {&m.vx, &m.vy}}});
  io::write_atomic(fmt::format("{}/maps/{}_{:06d}.vti", out_, map_prefix, m.cycle), vti);
  // the collection lists the maps 1 ... m.cycle (cycles and windows are numbered from 1 without
  // gaps): rewritten whole, the same text after a resume
  std::vector<std::pair<std::int64_t, std::string>> entries;
  for (std::int64_t c = 1; c <= m.cycle; ++c) entries.emplace_back(c, fmt::format("maps/{}_{:06d}.vti", map_prefix, c));
  io::write_atomic(out_ + "/maps.pvd", io::collection_pvd(entries));
}

void RunFiles::flush(RunnerState& rs) {
  ts_.flush();
  if (cycles_) {
    cyc_.flush();
    bins_.flush();
  }
  rs.off_timeseries = ts_.offset();
  rs.off_cycles = cycles_ ? cyc_.offset() : 0;
  rs.off_bins = cycles_ ? bins_.offset() : 0;
  if (events_on_) ev_.flush();
  rs.off_events = events_on_ ? ev_.offset() : 0;
  if (profiles_on_) prof_.flush();
  rs.profiles = profiles_on_;
  rs.off_profiles = profiles_on_ ? prof_.offset() : 0;
  if (alpha_on_) prof_alpha_.flush();
  rs.profiles_alpha = alpha_on_;
  rs.off_profiles_alpha = alpha_on_ ? prof_alpha_.offset() : 0;
  snaps_.flush();
  rs.snapshot_count = snaps_.count();
  rs.off_snap_index = snaps_.index_offset();
  rs.off_dump = snaps_.dump_offset();
}

void RunFiles::finish() {
  ts_.finish();
  if (cycles_) {
    cyc_.finish();
    bins_.finish();
  }
  if (events_on_) ev_.finish();
  if (profiles_on_) prof_.finish();
  if (alpha_on_) prof_alpha_.finish();
  snaps_.finish();
}

}  // namespace wetdem::run

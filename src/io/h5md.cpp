// H5MD trajectory writer (see h5md.hpp). The HDF5 C API, compiled only with
// WETDEM_HAVE_HDF5; without it every call but h5md_available() throws.
#include "io/h5md.hpp"

#include <fmt/format.h>

#include <filesystem>
#include <vector>

#include "core/error.hpp"

#ifdef WETDEM_HAVE_HDF5
#include <hdf5.h>
#include <sys/stat.h>

#include "io/snapshot.hpp"
#include "wetdem_version.hpp"
#endif

namespace wetdem {

#ifdef WETDEM_HAVE_HDF5

bool h5md_available() {
  return true;
}

namespace {

void check(herr_t rc, const char* what, const std::string& path) {
  if (rc < 0) throw RuntimeError(fmt::format("cannot write {}: HDF5 failed to {}", path, what));
}
hid_t checked(hid_t id, const char* what, const std::string& path) {
  if (id < 0) throw RuntimeError(fmt::format("cannot write {}: HDF5 failed to {}", path, what));
  return id;
}

void attr_ints(hid_t obj, const char* name, const std::vector<int>& v) {
  const hsize_t n = v.size();
  const hid_t sp = H5Screate_simple(1, &n, nullptr);
  const hid_t a = H5Acreate2(obj, name, H5T_NATIVE_INT, sp, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, H5T_NATIVE_INT, v.data());
  H5Aclose(a);
  H5Sclose(sp);
}

void attr_int(hid_t obj, const char* name, int v) {
  const hid_t sp = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(obj, name, H5T_NATIVE_INT, sp, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, H5T_NATIVE_INT, &v);
  H5Aclose(a);
  H5Sclose(sp);
}

void attr_string(hid_t obj, const char* name, const std::string& s) {
  const hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, s.size() + 1);
  const hid_t sp = H5Screate(H5S_SCALAR);
  const hid_t a = H5Acreate2(obj, name, t, sp, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, t, s.c_str());
  H5Aclose(a);
  H5Sclose(sp);
  H5Tclose(t);
}

void attr_strings(hid_t obj, const char* name, const std::vector<std::string>& v) {
  std::size_t len = 1;
  for (const auto& s : v) len = std::max(len, s.size() + 1);
  std::vector<char> buf(len * v.size(), '\0');
  for (std::size_t k = 0; k < v.size(); ++k)
    std::copy(v[k].begin(), v[k].end(), buf.begin() + static_cast<std::ptrdiff_t>(k * len));
  const hid_t t = H5Tcopy(H5T_C_S1);
  H5Tset_size(t, len);
  const hsize_t n = v.size();
  const hid_t sp = H5Screate_simple(1, &n, nullptr);
  const hid_t a = H5Acreate2(obj, name, t, sp, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(a, t, buf.data());
  H5Aclose(a);
  H5Sclose(sp);
  H5Tclose(t);
}

template <class T>
void fixed_dataset(hid_t g, const char* name, hid_t type, const std::vector<T>& v, const char* unit = nullptr) {
  const hsize_t n = v.size();
  const hid_t sp = H5Screate_simple(1, &n, nullptr);
  const hid_t d = H5Dcreate2(g, name, type, sp, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Dwrite(d, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data());
  if (unit) attr_string(d, "unit", unit);
  H5Dclose(d);
  H5Sclose(sp);
}

/// A time series dataset: [0 (unlimited)] + inner dims, chunked one frame at a time, with
/// its `unit` attribute (H5MD units module) unless `unit` is null.
hid_t series(hid_t g, const char* name, hid_t type, const std::vector<hsize_t>& inner, const char* unit = nullptr) {
  std::vector<hsize_t> dims{0}, maxd{H5S_UNLIMITED}, chunk{1};
  for (auto d : inner) {
    dims.push_back(d);
    maxd.push_back(d);
    chunk.push_back(std::max<hsize_t>(d, 1));
  }
  const hid_t sp = H5Screate_simple(static_cast<int>(dims.size()), dims.data(), maxd.data());
  const hid_t pl = H5Pcreate(H5P_DATASET_CREATE);
  H5Pset_chunk(pl, static_cast<int>(chunk.size()), chunk.data());
  const hid_t d = H5Dcreate2(g, name, type, sp, H5P_DEFAULT, pl, H5P_DEFAULT);
  H5Pclose(pl);
  H5Sclose(sp);
  if (unit && d >= 0) attr_string(d, "unit", unit);
  return d;
}

// Unit strings of the H5MD units module ("symbol[power] ..."), in wetdem's unit system
// (h5md/modules/units: system = "wetdem"): d_bar the mean diameter, m_bar its mass, tau_c
// the collision time (docs/model.md §1).
constexpr const char* kLength = "d_bar";
constexpr const char* kTime = "tau_c";
constexpr const char* kVelocity = "d_bar tau_c-1";
constexpr const char* kForce = "m_bar d_bar tau_c-2";
constexpr const char* kSpin = "tau_c-1";
constexpr const char* kEnergy = "m_bar d_bar+2 tau_c-2";

/// The unit string of a timeseries.csv unit word (docs/outputs.md); empty: dimensionless.
std::string unit_string(const std::string& word) {
  if (word == "energy") return "m_bar d_bar+2 tau_c-2";
  if (word == "pressure") return "m_bar tau_c-2";
  if (word == "τc") return kTime;
  if (word == "d̄") return kLength;
  return "";
}

/// Append one frame (`data` holds the inner dims' values) to a series dataset.
void append(hid_t d, hid_t type, std::int64_t frame, const void* data, const std::string& path) {
  const hid_t sp0 = H5Dget_space(d);
  const int rank = H5Sget_simple_extent_ndims(sp0);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(sp0, dims.data(), nullptr);
  H5Sclose(sp0);
  dims[0] = static_cast<hsize_t>(frame) + 1;
  check(H5Dset_extent(d, dims.data()), "extend a dataset", path);
  const hid_t sp = H5Dget_space(d);
  std::vector<hsize_t> start(dims.size(), 0), count = dims;
  start[0] = static_cast<hsize_t>(frame);
  count[0] = 1;
  H5Sselect_hyperslab(sp, H5S_SELECT_SET, start.data(), nullptr, count.data(), nullptr);
  const hid_t mem = H5Screate_simple(rank, count.data(), nullptr);
  check(H5Dwrite(d, type, mem, sp, H5P_DEFAULT, data), "write a frame", path);
  H5Sclose(mem);
  H5Sclose(sp);
}

void cut(hid_t d, std::int64_t frames) {
  const hid_t sp = H5Dget_space(d);
  const int rank = H5Sget_simple_extent_ndims(sp);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  H5Sget_simple_extent_dims(sp, dims.data(), nullptr);
  H5Sclose(sp);
  dims[0] = static_cast<hsize_t>(frames);
  H5Dset_extent(d, dims.data());
}

}  // namespace

struct H5mdWriter::Impl {
  std::string path;
  hid_t file = -1;
  bool created = false;  ///< the layout exists (made at the first frame of a new file)
  std::int64_t frames = 0;
  hid_t step = -1, time = -1, pos = -1, vel = -1, force = -1, spin = -1, edges = -1, offset = -1;
  std::vector<hid_t> loss;  ///< output.dissipation: /particles/all/d_damp_n ... (kLossColumns), else empty
  std::vector<hid_t> obs;   ///< /observables/NAME/value, in the order of the frames' observables
  std::vector<std::string> obs_names;
  dev_t dev = 0;  ///< the file written (device, inode): it must still be the one at `path`
  ino_t ino = 0;

  void remember_file() {
    struct stat st {};
    if (::stat(path.c_str(), &st) == 0) dev = st.st_dev, ino = st.st_ino;
  }
  /// A trajectory removed or replaced while the run writes it would take its frames with it
  /// (HDF5 writes on into the removed file): a failure to write, not a complete run.
  void check_in_place() const {
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0 || st.st_dev != dev || st.st_ino != ino)
      throw RuntimeError(
          fmt::format("cannot write {}: the file was removed or replaced while the run wrote it (the frames "
                      "since went with the removed file)",
                      path));
  }

  void open_series() {
    step = H5Dopen2(file, "/particles/all/position/step", H5P_DEFAULT);
    time = H5Dopen2(file, "/particles/all/position/time", H5P_DEFAULT);
    pos = H5Dopen2(file, "/particles/all/position/value", H5P_DEFAULT);
    vel = H5Dopen2(file, "/particles/all/velocity/value", H5P_DEFAULT);
    force = H5Dopen2(file, "/particles/all/force/value", H5P_DEFAULT);
    spin = H5Dopen2(file, "/particles/all/spin/value", H5P_DEFAULT);
    edges = H5Dopen2(file, "/particles/all/box/edges/value", H5P_DEFAULT);
    offset = H5Dopen2(file, "/particles/all/box/offset/value", H5P_DEFAULT);
    if (step < 0 || time < 0 || pos < 0 || vel < 0 || force < 0 || spin < 0 || edges < 0 || offset < 0)
      throw RuntimeError(fmt::format(
          "{}: not the H5MD trajectory of this run (a dataset is missing); remove it to start it again", path));
  }

  void create_layout(const SnapshotFrame& f) {
    const Particles& p = f.p;
    const auto n = static_cast<hsize_t>(p.size());
    const hid_t h5md = H5Gcreate2(file, "h5md", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    attr_ints(h5md, "version", {1, 1});
    const hid_t modules = H5Gcreate2(h5md, "modules", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const hid_t units = H5Gcreate2(modules, "units", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    attr_ints(units, "version", {1, 0});
    attr_string(units, "system", "wetdem");
    H5Gclose(units);
    H5Gclose(modules);
    const hid_t author = H5Gcreate2(h5md, "author", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    attr_string(author, "name", "wetdem user");
    H5Gclose(author);
    const hid_t creator = H5Gcreate2(h5md, "creator", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    attr_string(creator, "name", "wetdem");
    attr_string(creator, "version", WETDEM_VERSION_FULL);
    H5Gclose(creator);
    H5Gclose(h5md);
    const hid_t parts = H5Gcreate2(file, "particles", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const hid_t all = H5Gcreate2(parts, "all", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const hid_t box = H5Gcreate2(all, "box", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    attr_int(box, "dimension", 2);
    attr_strings(box, "boundary", {f.dom.periodic_x ? "periodic" : "none", f.dom.periodic_y ? "periodic" : "none"});
    H5Gclose(box);
    std::vector<std::int32_t> id(n), species(n);
    std::vector<double> dia(n);
    for (std::size_t k = 0; k < p.size(); ++k) {
      const auto r = static_cast<std::size_t>(p.id[k]);
      id[r] = p.id[k];
      species[r] = static_cast<std::int32_t>(p.group[k]);
      dia[r] = p.d[k];
    }
    fixed_dataset(all, "id", H5T_NATIVE_INT32, id);
    fixed_dataset(all, "species", H5T_NATIVE_INT32, species);
    fixed_dataset(all, "diameter", H5T_NATIVE_DOUBLE, dia, kLength);
    const hid_t gp = H5Gcreate2(all, "position", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dclose(series(gp, "step", H5T_NATIVE_INT64, {}));
    H5Dclose(series(gp, "time", H5T_NATIVE_DOUBLE, {}, kTime));
    H5Dclose(series(gp, "value", H5T_NATIVE_DOUBLE, {n, 2}, kLength));
    H5Gclose(gp);
    // every other element shares the position's step and time (hard links)
    auto element = [&](hid_t parent, const char* name, const std::vector<hsize_t>& inner, const char* unit) {
      const hid_t gg = H5Gcreate2(parent, name, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      H5Lcreate_hard(file, "/particles/all/position/step", gg, "step", H5P_DEFAULT, H5P_DEFAULT);
      H5Lcreate_hard(file, "/particles/all/position/time", gg, "time", H5P_DEFAULT, H5P_DEFAULT);
      H5Dclose(series(gg, "value", H5T_NATIVE_DOUBLE, inner, unit));
      H5Gclose(gg);
    };
    element(all, "velocity", {n, 2}, kVelocity);
    element(all, "force", {n, 2}, kForce);
    element(all, "spin", {n}, kSpin);
    if (f.data.losses)
      for (const char* name : kLossColumns) element(all, name, {n}, kEnergy);
    // the box moves with the walls (and the Lees–Edwards servo): edges and the lower
    // corner (offset, not an H5MD element: positions are offset + [0, edges)) per frame
    const hid_t box2 = H5Gopen2(all, "box", H5P_DEFAULT);
    element(box2, "edges", {2}, kLength);
    element(box2, "offset", {2}, kLength);
    H5Gclose(box2);
    H5Gclose(all);
    H5Gclose(parts);
    // the ledger and stored energies (timeseries.csv's energy columns), one element each
    if (!f.observables.empty()) {
      const hid_t og = H5Gcreate2(file, "observables", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
      for (const auto& o : f.observables) {
        const std::string u = unit_string(o.unit);
        element(og, o.name.c_str(), {}, u.empty() ? nullptr : u.c_str());
      }
      H5Gclose(og);
    }
    open_series();
    open_losses(f);
    created = true;
  }

  /// output.dissipation: the datasets of the losses' shares (a file without them, a run
  /// without the output: none).
  void open_losses(const SnapshotFrame& f) {
    if (!f.data.losses) return;
    for (const char* name : kLossColumns) {
      const hid_t d = H5Dopen2(file, (std::string("/particles/all/") + name + "/value").c_str(), H5P_DEFAULT);
      if (d < 0)
        throw RuntimeError(fmt::format(
            "{}: not the H5MD trajectory of this run ({} is missing); remove it to start it again", path, name));
      cut(d, frames);
      loss.push_back(d);
    }
  }

  /// The observables' datasets, opened at the first frame written (a resumed file: cut
  /// back to the frames kept, as the others were at open).
  void open_observables(const SnapshotFrame& f) {
    for (const auto& o : f.observables) {
      const hid_t d = H5Dopen2(file, ("/observables/" + o.name + "/value").c_str(), H5P_DEFAULT);
      if (d < 0)
        throw RuntimeError(fmt::format(
            "{}: not the H5MD trajectory of this run (observable {} is missing); remove it to start it again", path,
            o.name));
      cut(d, frames);
      obs.push_back(d);
      obs_names.push_back(o.name);
    }
  }

  void close_series() {
    for (hid_t* d : {&step, &time, &pos, &vel, &force, &spin, &edges, &offset})
      if (*d >= 0) {
        H5Dclose(*d);
        *d = -1;
      }
    for (hid_t d : obs) H5Dclose(d);
    obs.clear();
    for (hid_t d : loss) H5Dclose(d);
    loss.clear();
    obs_names.clear();
  }
};

H5mdWriter::H5mdWriter() : impl_(std::make_unique<Impl>()) {}
H5mdWriter::~H5mdWriter() {
  try {
    close();
  } catch (...) {
  }
}

bool H5mdWriter::is_open() const {
  return impl_->file >= 0;
}

void H5mdWriter::open(const std::string& path, bool resume, std::int64_t frames) {
  Impl& m = *impl_;
  m.path = path;
  // no HDF5 clean-up at exit: a file whose close failed (a full disk) stays in HDF5's tables,
  // and closing it again at exit crashes the process (SIGSEGV in H5F__close_cb) after its
  // error was reported; every file is closed explicitly (close()), so nothing is lost
  static const bool no_atexit = H5dont_atexit() >= 0;
  (void)no_atexit;
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // errors become exceptions with the file's name, not HDF5's stack dump
  // a resumed run whose trajectory was removed starts a new one from the resumed frame
  if (resume && frames > 0 && std::filesystem::exists(path)) {
    m.file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    if (m.file < 0)
      throw RuntimeError(fmt::format(
          "cannot reopen {} to continue it (a damaged HDF5 file?); remove it or set output.h5md = false", path));
    m.open_series();
    for (hid_t d : {m.step, m.time, m.pos, m.vel, m.force, m.spin, m.edges, m.offset}) cut(d, frames);
    m.created = true;
    m.frames = frames;
    m.remember_file();
    return;
  }
  m.file = checked(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), "create the file", path);
  m.created = false;
  m.frames = 0;
  m.remember_file();
}

void H5mdWriter::write(const SnapshotFrame& f) {
  Impl& m = *impl_;
  if (m.file < 0) return;
  if (!m.created) m.create_layout(f);
  if (m.obs.size() != f.observables.size()) m.open_observables(f);
  if (f.data.losses && m.loss.empty()) m.open_losses(f);
  const Particles& p = f.p;
  const std::size_t n = p.size();
  std::vector<double> pos(2 * n), vel(2 * n), force(2 * n), spin(n);
  for (std::size_t k = 0; k < n; ++k) {
    const auto r = static_cast<std::size_t>(p.id[k]);
    if (r >= n)
      throw RuntimeError(
          fmt::format("cannot write {}: particle id {} is not below the particle count {}", m.path, p.id[k], n));
    pos[2 * r] = p.x[k];
    pos[2 * r + 1] = p.y[k];
    vel[2 * r] = p.vx[k];
    vel[2 * r + 1] = p.vy[k];
    force[2 * r] = p.fx[k];
    force[2 * r + 1] = p.fy[k];
    spin[r] = p.omega[k];
  }
  const std::int64_t step = f.step;
  const double time = f.time;
  append(m.step, H5T_NATIVE_INT64, m.frames, &step, m.path);
  append(m.time, H5T_NATIVE_DOUBLE, m.frames, &time, m.path);
  append(m.pos, H5T_NATIVE_DOUBLE, m.frames, pos.data(), m.path);
  append(m.vel, H5T_NATIVE_DOUBLE, m.frames, vel.data(), m.path);
  append(m.force, H5T_NATIVE_DOUBLE, m.frames, force.data(), m.path);
  append(m.spin, H5T_NATIVE_DOUBLE, m.frames, spin.data(), m.path);
  for (std::size_t c = 0; c < m.loss.size(); ++c) {
    std::vector<double> v(n);
    for (std::size_t k = 0; k < n; ++k) v[static_cast<std::size_t>(p.id[k])] = f.data.loss[c][k];
    append(m.loss[c], H5T_NATIVE_DOUBLE, m.frames, v.data(), m.path);
  }
  const FrameBox b = frame_box(p, f.dom);
  const double edges[2] = {b.xhi - b.xlo, b.yhi - b.ylo}, offset[2] = {b.xlo, b.ylo};
  append(m.edges, H5T_NATIVE_DOUBLE, m.frames, edges, m.path);
  append(m.offset, H5T_NATIVE_DOUBLE, m.frames, offset, m.path);
  for (std::size_t k = 0; k < m.obs.size(); ++k) {
    if (f.observables[k].name != m.obs_names[k])
      throw RuntimeError(fmt::format("cannot write {}: the frame's observable {} is not the file's {}", m.path,
                                     f.observables[k].name, m.obs_names[k]));
    append(m.obs[k], H5T_NATIVE_DOUBLE, m.frames, &f.observables[k].value, m.path);
  }
  ++m.frames;
}

void H5mdWriter::flush() {
  if (impl_->file < 0) return;
  check(H5Fflush(impl_->file, H5F_SCOPE_GLOBAL), "flush", impl_->path);
  impl_->check_in_place();
}

void H5mdWriter::close() {
  Impl& m = *impl_;
  if (m.file < 0) return;
  m.close_series();
  const herr_t rc = H5Fclose(m.file);
  m.file = -1;
  check(rc, "close the file", m.path);
  m.check_in_place();
}

#else  // no HDF5

bool h5md_available() {
  return false;
}
struct H5mdWriter::Impl {};
H5mdWriter::H5mdWriter() = default;
H5mdWriter::~H5mdWriter() = default;
bool H5mdWriter::is_open() const {
  return false;
}
void H5mdWriter::open(const std::string& path, bool, std::int64_t) {
  throw RuntimeError("cannot write " + path + ": this wetdem was built without HDF5 (install libhdf5-dev and rebuild)");
}
void H5mdWriter::write(const SnapshotFrame&) {}
void H5mdWriter::flush() {}
void H5mdWriter::close() {}

#endif

}  // namespace wetdem

// Snapshot writers (ParaView .vtp/.pvd, LAMMPS dump): see snapshot.hpp for the files,
// the fields and why they are written this way.
#include "io/snapshot.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <sstream>

#include <numbers>
#include <utility>

namespace wetdem {

SnapshotData snapshot_data(const Particles& p, std::vector<SnapshotData::Edge> edges,
                           const std::vector<double>& d2min) {
  const std::size_t n = p.size();
  SnapshotData d;
  d.fn_total.assign(n, 0.0);
  d.fn_norm.assign(n, 0.0);
  d.d2min.assign(n, std::nan(""));
  d.n_contacts.assign(n, 0);
  d.n_bridges.assign(n, 0);
  for (const SnapshotData::Edge& e : edges) {
    const auto i = static_cast<std::size_t>(e.i), j = static_cast<std::size_t>(e.j);
    if (e.contact) {
      d.fn_total[i] += std::fabs(e.fn);
      d.fn_total[j] += std::fabs(e.fn);
      ++d.n_contacts[i];
      ++d.n_contacts[j];
    }
    if (e.bridge) {
      ++d.n_bridges[i];
      ++d.n_bridges[j];
    }
  }
  d.edges = std::move(edges);
  double mean = 0.0;
  for (std::size_t k = 0; k < p.n_system; ++k) mean += d.fn_total[k];
  mean /= static_cast<double>(std::max<std::size_t>(1, p.n_system));
  for (std::size_t k = 0; k < n; ++k) d.fn_norm[k] = mean > 0 ? d.fn_total[k] / mean : 0.0;
  if (!d2min.empty())
    for (std::size_t k = 0; k < p.n_system; ++k) d.d2min[k] = d2min[k];
  return d;
}

namespace {

const char* const kBase64 = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";

/// Base64 (RFC 4648, with padding) of the bytes given to add() in pieces, as if they were
/// one string, into a sink.
class Base64Out {
 public:
  explicit Base64Out(io::Sink& s) : s_(s) {}
  void add(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (; n > 0 && held_ > 0; --n) {
      pend_[held_++] = *p++;
      if (held_ == 3) {
        group(pend_);
        held_ = 0;
      }
    }
    for (; n >= 3; n -= 3, p += 3) group(p);
    for (; n > 0; --n) pend_[held_++] = *p++;
  }
  void finish() {
    if (held_ > 0) {
      std::uint32_t b = std::uint32_t(pend_[0]) << 16;
      if (held_ > 1) b |= std::uint32_t(pend_[1]) << 8;
      out(kBase64[(b >> 18) & 63]);
      out(kBase64[(b >> 12) & 63]);
      out(held_ > 1 ? kBase64[(b >> 6) & 63] : '=');
      out('=');
      held_ = 0;
    }
    s_.put(std::string_view(line_, used_));
    used_ = 0;
  }

 private:
  void group(const unsigned char* p) {
    const std::uint32_t b = (std::uint32_t(p[0]) << 16) | (std::uint32_t(p[1]) << 8) | std::uint32_t(p[2]);
    out(kBase64[(b >> 18) & 63]);
    out(kBase64[(b >> 12) & 63]);
    out(kBase64[(b >> 6) & 63]);
    out(kBase64[b & 63]);
  }
  void out(char c) {
    line_[used_++] = c;
    if (used_ == sizeof line_) {
      s_.put(std::string_view(line_, used_));
      used_ = 0;
    }
  }
  io::Sink& s_;
  unsigned char pend_[3] = {};
  int held_ = 0;
  char line_[4096];
  std::size_t used_ = 0;
};

// One DataArray from a flat vector of ncomp-tuples. ASCII: the values as fmt's shortest
// text, tuples joined by spaces, 8 tuples a line (the text wetdem has always written).
// base64: VTK's inline binary, the little-endian values preceded by their byte count as
// UInt32 (header_type of the VTKFile element), all encoded as one base64 stream.
/// How a file's arrays are written: base64 or ascii, the ascii text on how many threads.
struct Enc {
  bool b64 = false;
  int threads = 1;
};

template <class T>
void data_array(io::Sink& s, const char* type, const char* name, int ncomp, const std::vector<T>& v, const Enc& enc,
                int group = 0) {
  // `group`: values per text item (default: one tuple); the lines' connectivity writes a
  // pair "i j" per item in a one-component array
  if (group == 0) group = ncomp;
  const std::size_t n = v.size() / static_cast<std::size_t>(group);
  if (enc.b64) {
    s.print("        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"binary\">\n          ", type,
            name, ncomp);
    const auto nbytes = static_cast<std::uint32_t>(v.size() * sizeof(T));
    Base64Out out(s);
    out.add(&nbytes, sizeof nbytes);
    out.add(v.data(), v.size() * sizeof(T));
    out.finish();
    s += "\n        </DataArray>\n";
    return;
  }
  s.print("        <DataArray type=\"{}\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"ascii\">\n          ", type,
          name, ncomp);
  io::put_rows(s, n, enc.threads, [&](std::size_t k, io::Sink& q) {
    for (int c = 0; c < group; ++c) {
      if (c) q += ' ';
      q.print("{}", v[k * static_cast<std::size_t>(group) + static_cast<std::size_t>(c)]);
    }
    q += (k + 1) % 8 == 0 ? "\n          " : " ";
  });
  s += "\n        </DataArray>\n";
}

/// The tuples get(k, v) appends for k in [0, n), in `v` (a buffer kept from one array of a
/// file to the next).
template <class T, class F>
const std::vector<T>& per(std::vector<T>& v, std::size_t n, int ncomp, F&& get) {
  v.clear();
  v.reserve(n * static_cast<std::size_t>(ncomp));
  for (std::size_t k = 0; k < n; ++k) get(k, v);
  return v;
}

std::string vtk_open(bool b64) {
  return std::string(
             "<?xml version=\"1.0\"?>\n<VTKFile type=\"PolyData\" version=\"1.0\" byte_order=\"LittleEndian\"") +
         (b64 ? " header_type=\"UInt32\"" : "") + ">\n  <PolyData>\n";
}

bool is_b64(const std::string& encoding) {
  return encoding == "base64";
}

}  // namespace

std::string base64(const std::string& in) {
  return io::text_of([&](io::Sink& s) {
    Base64Out enc(s);
    enc.add(in.data(), in.size());
    enc.finish();
  });
}

void particles_vtp(io::Sink& s, const SnapshotFrame& f, const std::string& encoding, int threads) {
  const Particles& p = f.p;
  const SnapshotData& d = f.data;
  const std::size_t n = p.size();
  const Enc b{is_b64(encoding), threads};
  using I32 = std::int32_t;
  using I64 = std::int64_t;
  std::vector<double> fd;  // the arrays' values, one array at a time
  std::vector<I32> fi;
  std::vector<I64> fl;
  s += vtk_open(b.b64);
  s += fmt::format(
      "    <FieldData>\n      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" "
      "format=\"ascii\">{}</DataArray>\n"
      "      <DataArray type=\"Float64\" Name=\"alpha_deg\" NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>\n"
      "      <DataArray type=\"Int64\" Name=\"cycle\" NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>\n"
      "      <DataArray type=\"Int64\" Name=\"step\" NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>\n"
      "    </FieldData>\n",
      f.time, f.alpha * 180.0 / std::numbers::pi, f.cycle, f.step);
  s += fmt::format(
      "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"{}\" NumberOfLines=\"0\" NumberOfStrips=\"0\" "
      "NumberOfPolys=\"0\">\n",
      n, n);
  s += "      <Points>\n";
  data_array(s, "Float64", "Points", 3,
             per(fd, n, 3,
                 [&](std::size_t k, auto& v) {
                   v.insert(v.end(), {p.x[k], p.y[k], 0.0});
                 }),
             b);
  s += "      </Points>\n      <PointData Scalars=\"fn_norm\" Vectors=\"velocity\">\n";
  const auto scalar = [&](const std::vector<double>& a) -> const std::vector<double>& {
    return per(fd, n, 1, [&](std::size_t k, auto& v) { v.push_back(a[k]); });
  };
  const auto iscalar = [&](auto&& get) -> const std::vector<I32>& {
    return per(fi, n, 1, [&](std::size_t k, auto& v) { v.push_back(static_cast<I32>(get(k))); });
  };
  data_array(s, "Int32", "id", 1, iscalar([&](std::size_t k) { return p.id[k]; }), b);
  data_array(s, "Float64", "radius", 1, per(fd, n, 1, [&](std::size_t k, auto& v) { v.push_back(0.5 * p.d[k]); }), b);
  data_array(s, "Float64", "velocity", 3,
             per(fd, n, 3,
                 [&](std::size_t k, auto& v) {
                   v.insert(v.end(), {p.vx[k], p.vy[k], 0.0});
                 }),
             b);
  data_array(s, "Float64", "omega", 1, scalar(p.omega), b);
  data_array(s, "Int32", "group", 1, iscalar([&](std::size_t k) { return static_cast<int>(p.group[k]); }), b);
  data_array(s, "Int32", "wall", 1, iscalar([&](std::size_t k) { return p.wall[k]; }), b);
  data_array(s, "Float64", "fn_total", 1, scalar(d.fn_total), b);
  data_array(s, "Float64", "fn_norm", 1, scalar(d.fn_norm), b);
  data_array(s, "Int32", "n_contacts", 1, iscalar([&](std::size_t k) { return d.n_contacts[k]; }), b);
  data_array(s, "Int32", "n_bridges", 1, iscalar([&](std::size_t k) { return d.n_bridges[k]; }), b);
  data_array(s, "Float64", "d2min", 1, scalar(d.d2min), b);
  // the force and torque of the last force pass (walls: the force of the system on them)
  data_array(s, "Float64", "force", 3,
             per(fd, n, 3,
                 [&](std::size_t k, auto& v) {
                   v.insert(v.end(), {p.fx[k], p.fy[k], 0.0});
                 }),
             b);
  data_array(s, "Float64", "torque", 1, scalar(p.tq), b);
  if (d.losses)
    for (std::size_t c = 0; c < kLossColumns.size(); ++c)
      data_array(s, "Float64", kLossColumns[c], 1, scalar(d.loss[c]), b);
  s += "      </PointData>\n      <Verts>\n";
  data_array(s, "Int64", "connectivity", 1,
             per(fl, n, 1, [&](std::size_t k, auto& v) { v.push_back(static_cast<I64>(k)); }), b);
  data_array(s, "Int64", "offsets", 1,
             per(fl, n, 1, [&](std::size_t k, auto& v) { v.push_back(static_cast<I64>(k + 1)); }), b);
  s += "      </Verts>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
}

std::string particles_vtp(const SnapshotFrame& f, const std::string& encoding) {
  return io::text_of([&](io::Sink& s) { particles_vtp(s, f, encoding); });
}

void contacts_vtp(io::Sink& s, const SnapshotFrame& f, const std::string& encoding, int threads) {
  const Particles& p = f.p;
  const SnapshotData& d = f.data;
  const std::size_t n = p.size();
  const Enc b{is_b64(encoding), threads};
  using I32 = std::int32_t;
  using I64 = std::int64_t;
  std::vector<const SnapshotData::Edge*> e;
  for (const auto& x : d.edges) {
    // a pair across a periodic boundary would draw a line through the box: leave it out
    // (it is still counted in the particles' n_contacts, n_bridges and fn_total). Only the
    // minimum image tells such a pair: a fixed distance cut would drop real contacts of
    // large particles.
    const double dx = p.x[static_cast<std::size_t>(x.i)] - p.x[static_cast<std::size_t>(x.j)];
    const double dy = p.y[static_cast<std::size_t>(x.i)] - p.y[static_cast<std::size_t>(x.j)];
    double mx = dx, my = dy;
    f.dom.min_image(mx, my);
    if (mx != dx || my != dy) continue;
    e.push_back(&x);
  }
  const std::size_t m = e.size();
  std::vector<double> fd;  // the arrays' values, one array at a time
  std::vector<I32> fi;
  std::vector<I64> fl;
  s += vtk_open(b.b64);
  s += fmt::format(
      "    <FieldData>\n      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" "
      "format=\"ascii\">{}</DataArray>\n    </FieldData>\n",
      f.time);
  s += fmt::format(
      "    <Piece NumberOfPoints=\"{}\" NumberOfVerts=\"0\" NumberOfLines=\"{}\" NumberOfStrips=\"0\" "
      "NumberOfPolys=\"0\">\n",
      n, m);
  s += "      <Points>\n";
  data_array(s, "Float64", "Points", 3,
             per(fd, n, 3,
                 [&](std::size_t k, auto& v) {
                   v.insert(v.end(), {p.x[k], p.y[k], 0.0});
                 }),
             b);
  s += "      </Points>\n      <CellData Scalars=\"fn\">\n";
  const auto edge = [&](auto&& get) -> const std::vector<double>& {
    return per(fd, m, 1, [&](std::size_t k, auto& v) { v.push_back(get(*e[k])); });
  };
  const auto iedge = [&](auto&& get) -> const std::vector<I32>& {
    return per(fi, m, 1, [&](std::size_t k, auto& v) { v.push_back(static_cast<I32>(get(*e[k]))); });
  };
  data_array(s, "Float64", "fn", 1, edge([](const auto& x) { return x.fn; }), b);
  data_array(s, "Float64", "ft", 1, edge([](const auto& x) { return x.ft; }), b);
  data_array(s, "Float64", "fcap", 1, edge([](const auto& x) { return x.fcap; }), b);
  data_array(s, "Int32", "contact", 1, iedge([](const auto& x) { return x.contact ? 1 : 0; }), b);
  data_array(s, "Int32", "bridge", 1, iedge([](const auto& x) { return x.bridge ? 1 : 0; }), b);
  data_array(s, "Int32", "id_i", 1, iedge([&](const auto& x) { return p.id[static_cast<std::size_t>(x.i)]; }), b);
  data_array(s, "Int32", "id_j", 1, iedge([&](const auto& x) { return p.id[static_cast<std::size_t>(x.j)]; }), b);
  if (d.losses)
    for (std::size_t c = 0; c < 3; ++c)
      data_array(s, "Float64", kLossColumns[c], 1, edge([c](const auto& x) { return x.loss[c]; }), b);
  s += "      </CellData>\n      <Lines>\n";
  data_array(s, "Int64", "connectivity", 1,
             per(fl, m, 2,
                 [&](std::size_t k, auto& v) {
                   v.insert(v.end(), {static_cast<I64>(e[k]->i), static_cast<I64>(e[k]->j)});
                 }),
             b, 2);
  data_array(s, "Int64", "offsets", 1,
             per(fl, m, 1, [&](std::size_t k, auto& v) { v.push_back(static_cast<I64>(2 * (k + 1))); }), b);
  s += "      </Lines>\n    </Piece>\n  </PolyData>\n</VTKFile>\n";
}

std::string contacts_vtp(const SnapshotFrame& f, const std::string& encoding) {
  return io::text_of([&](io::Sink& s) { contacts_vtp(s, f, encoding); });
}

namespace {

/// Where a contact acts and its frame: the point on the line of centres in the middle of
/// the overlap (of the gap for a bridge), n = (r_i − r_j)/r, t = perp(n) = (−n_y, n_x).
struct ContactGeom {
  double x, y, nx, ny, r;
};
ContactGeom contact_geom(const Particles& p, const SnapshotData::Edge& e) {
  const auto j = static_cast<std::size_t>(e.j);
  ContactGeom g{};
  g.r = std::sqrt(e.dx * e.dx + e.dy * e.dy);
  g.nx = g.r > 0 ? e.dx / g.r : 1.0;
  g.ny = g.r > 0 ? e.dy / g.r : 0.0;
  const double from_j = 0.5 * p.d[j] - 0.5 * e.overlap;
  g.x = p.x[j] + g.nx * from_j;
  g.y = p.y[j] + g.ny * from_j;
  return g;
}

/// The box of a LAMMPS frame: the periodic extents, or the particles' bounding box.
std::string lammps_box(const Particles& p, const Domain& dom) {
  double xlo = 1e300, xhi = -1e300, ylo = 1e300, yhi = -1e300;
  for (std::size_t k = 0; k < p.size(); ++k) {
    xlo = std::min(xlo, p.x[k] - 0.5 * p.d[k]);
    xhi = std::max(xhi, p.x[k] + 0.5 * p.d[k]);
    ylo = std::min(ylo, p.y[k] - 0.5 * p.d[k]);
    yhi = std::max(yhi, p.y[k] + 0.5 * p.d[k]);
  }
  if (dom.periodic_x) {
    xlo = dom.xlo;
    xhi = dom.xhi;
  }
  if (dom.periodic_y) {
    ylo = dom.ylo;
    yhi = dom.yhi;
  }
  return fmt::format("ITEM: BOX BOUNDS {} {} pp\n{} {}\n{} {}\n-0.5 0.5\n", dom.periodic_x ? "pp" : "ff",
                     dom.periodic_y ? "pp" : "ff", xlo, xhi, ylo, yhi);
}

}  // namespace

const char* const contacts_csv_header = "id_i,id_j,x,y,nx,ny,fn,ft,fcap,fx,fy,overlap,S,contact,bridge\n";

namespace {
/// The names of the contacts' own losses (kLossColumns but d_bb), each preceded by `sep`;
/// empty when off.
std::string loss_names(const SnapshotData& d, char sep) {
  std::string s;
  if (d.losses)
    for (std::size_t c = 0; c < 3; ++c) (s += sep) += kLossColumns[c];
  return s;
}
/// An edge's own losses, each preceded by `sep`; nothing when off.
void loss_values(io::Sink& s, const SnapshotData& d, const SnapshotData::Edge& e, char sep) {
  if (d.losses)
    for (double v : e.loss) s.print("{}{}", sep, v);
}
}  // namespace

void contacts_csv(io::Sink& out, const SnapshotFrame& f, int threads) {
  std::string head = contacts_csv_header;
  if (f.data.losses) head.insert(head.size() - 1, loss_names(f.data, ','));
  out += head;
  io::put_rows(out, f.data.edges.size(), threads, [&](std::size_t k, io::Sink& s) {
    const SnapshotData::Edge& e = f.data.edges[k];
    const ContactGeom g = contact_geom(f.p, e);
    // the total pair force on i: normal (repulsive) minus the bridge's attraction along n,
    // tangential along t
    const double fnet = e.fn - e.fcap;
    const double fx = fnet * g.nx - e.ft * g.ny, fy = fnet * g.ny + e.ft * g.nx;
    s.print("{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}", f.p.id[static_cast<std::size_t>(e.i)],
            f.p.id[static_cast<std::size_t>(e.j)], g.x, g.y, g.nx, g.ny, e.fn, e.ft, e.fcap, fx, fy, e.overlap,
            -e.overlap, e.contact ? 1 : 0, e.bridge ? 1 : 0);
    loss_values(s, f.data, e, ',');
    s += '\n';
  });
}

std::string contacts_csv(const SnapshotFrame& f) {
  return io::text_of([&](io::Sink& s) { contacts_csv(s, f); });
}

void contacts_dump_local(io::Sink& out, const SnapshotFrame& f, int threads) {
  out.print("ITEM: TIMESTEP\n{}\nITEM: NUMBER OF BONDS\n{}\n", f.step, f.data.edges.size());
  out += lammps_box(f.p, f.dom);
  // ids as in dump.lammpstrj (id + 1): map batom1/batom2 to Particle Identifiers.1/.2 in OVITO
  out += "ITEM: BONDS batom1 batom2 btype fn ft fcap overlap S contact bridge cx cy" + loss_names(f.data, ' ') + "\n";
  io::put_rows(out, f.data.edges.size(), threads, [&](std::size_t k, io::Sink& s) {
    const SnapshotData::Edge& e = f.data.edges[k];
    const ContactGeom g = contact_geom(f.p, e);
    s.print("{} {} {} {} {} {} {} {} {} {} {} {}", f.p.id[static_cast<std::size_t>(e.i)] + 1,
            f.p.id[static_cast<std::size_t>(e.j)] + 1, e.contact ? 1 : 2, e.fn, e.ft, e.fcap, e.overlap, -e.overlap,
            e.contact ? 1 : 0, e.bridge ? 1 : 0, g.x, g.y);
    loss_values(s, f.data, e, ' ');
    s += '\n';
  });
}

std::string contacts_dump_local(const SnapshotFrame& f) {
  return io::text_of([&](io::Sink& s) { contacts_dump_local(s, f); });
}

void lammps_dump(io::Sink& out, const SnapshotFrame& f, int threads) {
  const Particles& p = f.p;
  const SnapshotData& d = f.data;
  out.print("ITEM: TIMESTEP\n{}\nITEM: NUMBER OF ATOMS\n{}\n", f.step, p.size());
  out += lammps_box(p, f.dom);
  out += "ITEM: ATOMS id type x y z vx vy vz radius omegaz fn_total fn_norm n_contacts n_bridges d2min fx fy fz tqz";
  if (d.losses)
    for (const char* n : kLossColumns) (out += ' ') += n;
  out += '\n';
  io::put_rows(out, p.size(), threads, [&](std::size_t k, io::Sink& s) {
    s.print("{} {} {} {} 0 {} {} 0 {} {} {} {} {} {} ", p.id[k] + 1, static_cast<int>(p.group[k]) + 1, p.x[k], p.y[k],
            p.vx[k], p.vy[k], 0.5 * p.d[k], p.omega[k], d.fn_total[k], d.fn_norm[k], d.n_contacts[k], d.n_bridges[k]);
    s.num(d.d2min[k]);
    s.print(" {} {} 0 {}", p.fx[k], p.fy[k], p.tq[k]);
    if (d.losses)
      for (const auto& v : d.loss) s.print(" {}", v[k]);
    s += '\n';
  });
}

std::string lammps_dump(const SnapshotFrame& f) {
  return io::text_of([&](io::Sink& s) { lammps_dump(s, f); });
}

FrameBox frame_box(const Particles& p, const Domain& dom) {
  FrameBox b{1e300, -1e300, 1e300, -1e300};
  for (std::size_t k = 0; k < p.size(); ++k) {
    b.xlo = std::min(b.xlo, p.x[k] - 0.5 * p.d[k]);
    b.xhi = std::max(b.xhi, p.x[k] + 0.5 * p.d[k]);
    b.ylo = std::min(b.ylo, p.y[k] - 0.5 * p.d[k]);
    b.yhi = std::max(b.yhi, p.y[k] + 0.5 * p.d[k]);
  }
  if (dom.periodic_x) b.xlo = dom.xlo, b.xhi = dom.xhi;
  if (dom.periodic_y) b.ylo = dom.ylo, b.yhi = dom.yhi;
  return b;
}

void SnapshotWriter::open(bool resume, std::int64_t count, std::uint64_t off_index, std::uint64_t off_dump) {
  io::make_dirs(out_ + "/snapshots");
  count_ = resume ? count : 0;
  index_.open(out_ + "/snapshots/index.csv", resume ? off_index : 0);
  if (!resume) index_.write("step,t,particles,contacts\n");
  entries_.clear();
  if (resume && off_index > 0) {
    std::istringstream in(
        io::read_file(out_ + "/snapshots/index.csv.partial").substr(0, static_cast<std::size_t>(off_index)));
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      const auto a = line.find(','), b = line.find(',', a + 1), c = line.find(',', b + 1);
      if (c == std::string::npos) continue;
      entries_.push_back({std::strtod(line.substr(a + 1, b - a - 1).c_str(), nullptr), line.substr(b + 1, c - b - 1)});
    }
  }
  if (format_ == "lammps" || format_ == "both") {
    dump_.open(out_ + "/snapshots/dump.lammpstrj", resume ? off_dump : 0);
  }
  if (h5md_) h5_.open(out_ + "/trajectory.h5", resume, count_);
  if (gsd_) gsd_file_.open(out_ + "/trajectory.gsd", resume, count_);
  open_ = true;
}

void SnapshotWriter::write(const SnapshotFrame& f, int threads) {
  if (!open_) return;
  const std::string tag = fmt::format("{:06d}", count_);
  const std::string pf = "snapshots/particles_" + tag + ".vtp", cf = "snapshots/contacts_" + tag + ".vtp";
  // each file written as it is formatted: a large pack's snapshot is never held whole
  if (format_ == "vtp" || format_ == "both") {
    io::write_atomic_with(out_ + "/" + pf, [&](io::Sink& s) { particles_vtp(s, f, encoding_, threads); });
    io::write_atomic_with(out_ + "/" + cf, [&](io::Sink& s) { contacts_vtp(s, f, encoding_, threads); });
  }
  io::write_atomic_with(out_ + "/snapshots/contacts_" + tag + ".csv",
                        [&](io::Sink& s) { contacts_csv(s, f, threads); });
  if (h5_.is_open()) h5_.write(f);
  if (gsd_file_.is_open()) gsd_file_.write(f);
  if (dump_.is_open()) {
    io::Sink frame([this](std::string_view piece) { dump_.write(piece); });
    lammps_dump(frame, f, threads);
    frame.drain();
    io::write_atomic_with(out_ + "/snapshots/contacts_" + tag + ".dump",
                          [&](io::Sink& s) { contacts_dump_local(s, f, threads); });
  }
  index_.write(fmt::format("{},{},{},{}\n", f.step, f.time, pf, cf));
  entries_.push_back({f.time, pf});
  ++count_;
  if (format_ == "vtp" || format_ == "both") write_pvd();
}

void SnapshotWriter::write_pvd() {
  std::string a = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\">\n  <Collection>\n", b = a;
  for (const auto& [t, f] : entries_) {
    a += fmt::format("    <DataSet timestep=\"{}\" part=\"0\" file=\"{}\"/>\n", t, f);
    std::string c = f;
    c.replace(c.find("particles_"), 10, "contacts_");
    b += fmt::format("    <DataSet timestep=\"{}\" part=\"0\" file=\"{}\"/>\n", t, c);
  }
  a += "  </Collection>\n</VTKFile>\n";
  b += "  </Collection>\n</VTKFile>\n";
  io::write_atomic(out_ + "/particles.pvd", a);
  io::write_atomic(out_ + "/contacts.pvd", b);
}

void SnapshotWriter::flush() {
  if (index_.is_open()) index_.flush();
  if (dump_.is_open()) dump_.flush();
  h5_.flush();
  gsd_file_.flush();
}

void SnapshotWriter::finish() {
  if (index_.is_open()) index_.finish();
  if (dump_.is_open()) dump_.finish();
  h5_.close();
  gsd_file_.close();
}

}  // namespace wetdem

#pragma once
// Snapshots for ParaView and OVITO (output.snapshot_every, output.snapshot_format):
//   OUT/snapshots/particles_NNNNNN.vtp  VTK XML PolyData: one vertex per particle with
//       id, radius, velocity, omega, group, wall, fn_total (Σ |contact normal force|),
//       fn_norm (fn_total over its mean over system particles, the paper's Fig. 2
//       colour), n_contacts, n_bridges, d2min (last interval; NaN when none);
//   OUT/snapshots/contacts_NNNNNN.vtp   the contact/bridge network: a line between the
//       centres of every touching or bridged pair with fn, ft, fcap, bridge, contact;
//   OUT/particles.pvd, OUT/contacts.pvd collections (ParaView plays them in time);
//   OUT/snapshots/dump.lammpstrj        LAMMPS dump text (OVITO), format "lammps"/"both";
//   OUT/trajectory.h5                   output.h5md = true: every snapshot's particles in one
//       H5MD file (io/h5md.hpp);
//   OUT/trajectory.gsd                  output.gsd = true: every snapshot in HOOMD's GSD format
//       (io/gsd.hpp);
//   OUT/snapshots/contacts_NNNNNN.csv   the contact table (every snapshot, any format): one
//       row per touching or bridged pair with ids, contact point, normal, forces, overlap,
//       S, contact and bridge flags (contacts_csv());
//   OUT/snapshots/contacts_NNNNNN.dump  the same as a LAMMPS `dump local` file (ITEM: BONDS),
//       format "lammps"/"both": OVITO's Load trajectory modifier reads it as bonds
//       (force chains), one file per snapshot so that a resumed run never repeats a frame.
// Per-particle forces and torques (force, torque) are in the .vtp and the dump.
// output.dissipation: the particles' shares of the losses (kLossColumns) in the particles'
// .vtp, the dump, trajectory.h5 and trajectory.gsd; each contact's own losses in the
// contacts' .vtp, .csv and .dump (docs/outputs.md).
// output.vtk_encoding: "ascii" (default, the text wetdem always wrote) or "base64" (VTK inline
// binary: exact bits, about 25% smaller, much faster to read for large packs).
// Every snapshot file is written atomically; the index and the dump are streams whose
// lengths the checkpoint records, so a resumed run continues them without duplicates.
#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "io/files.hpp"
#include "io/gsd.hpp"
#include "io/h5md.hpp"
#include "neighbor/domain.hpp"
#include "state/particles.hpp"

namespace wetdem {

/// The columns of the losses (output.dissipation, diag/dissipation.hpp): per particle its
/// cumulative share of each channel, per contact its own losses since it formed (the first
/// three: a rupture ends a bridge, no current contact has one).
inline constexpr std::array<const char*, 4> kLossColumns = {"d_damp_n", "d_damp_t", "d_slip", "d_bb"};

/// Per-particle and per-contact quantities of a snapshot (also used by tests).
struct SnapshotData {
  std::vector<double> fn_total, fn_norm, d2min;
  std::vector<std::int32_t> n_contacts, n_bridges;
  struct Edge {
    std::int32_t i, j;
    double fn, ft, fcap;
    bool contact, bridge;
    double dx = 0, dy = 0, overlap = 0;  ///< r_i − r_j (minimum image), (di + dj)/2 − r
    std::array<double, 3> loss{};        ///< output.dissipation: the pair's own losses (kLossColumns[0..2])
  };
  std::vector<Edge> edges;
  /// output.dissipation: the particles' shares of the losses, loss[c][k] for particle index
  /// k (kLossColumns); `losses` false (and loss empty) when off: no such columns written.
  bool losses = false;
  std::array<std::vector<double>, 4> loss;
};
/// From the touching or bridged pairs (the contact table, contact/contact_table.hpp, as
/// edges: sim/snapshot_frame.cpp) and the last D²min per particle index (empty: none yet).
SnapshotData snapshot_data(const Particles& p, std::vector<SnapshotData::Edge> edges, const std::vector<double>& d2min);

/// A scalar of the run at the frame, for the trajectory files' observables (H5MD
/// observables/, GSD log/): name and unit as in timeseries.csv (unit words of
/// docs/outputs.md, e.g. "energy").
struct FrameObservable {
  std::string name, unit;
  double value = 0;
};

/// Everything one snapshot writes (built from a Simulation by sim/snapshot_frame.hpp).
struct SnapshotFrame {
  const Particles& p;
  const Domain& dom;
  double time = 0, alpha = 0;  ///< α in radians
  std::int64_t cycle = 0, step = 0;
  SnapshotData data;
  /// Filled by the run layer when a trajectory file is written (else empty).
  std::vector<FrameObservable> observables;
};

/// The box of a trajectory frame: the periodic extent along a periodic direction, the
/// particles' bounding box (radii included) along a walled one.
struct FrameBox {
  double xlo, xhi, ylo, yhi;
};
FrameBox frame_box(const Particles& p, const Domain& dom);

class SnapshotWriter {
 public:
  SnapshotWriter(std::string out_dir, std::string format, std::string vtk_encoding = "ascii", bool h5md = false,
                 bool gsd = false)
      : out_(std::move(out_dir)),
        format_(std::move(format)),
        encoding_(std::move(vtk_encoding)),
        h5md_(h5md),
        gsd_(gsd) {}
  void open(bool resume, std::int64_t count, std::uint64_t off_index, std::uint64_t off_dump);
  /// `threads`: the files' rows are formatted on that many threads (the same text).
  void write(const SnapshotFrame& f, int threads = 1);
  void flush();
  void finish();
  std::int64_t count() const { return count_; }
  std::uint64_t index_offset() const { return index_.is_open() ? index_.offset() : 0; }
  std::uint64_t dump_offset() const { return dump_.is_open() ? dump_.offset() : 0; }

 private:
  void write_pvd();
  std::string out_, format_, encoding_;
  bool h5md_ = false;  ///< output.h5md: also OUT/trajectory.h5 (io/h5md.hpp)
  H5mdWriter h5_;
  bool gsd_ = false;  ///< output.gsd: also OUT/trajectory.gsd (io/gsd.hpp)
  GsdWriter gsd_file_;
  bool open_ = false;
  std::int64_t count_ = 0;
  io::StreamFile index_, dump_;
  std::vector<std::pair<double, std::string>> entries_;
};

/// VTK XML PolyData text for the particles / the contact network (encoding "ascii" or
/// "base64"), LAMMPS dump text.
/// Each is written into a sink (an io::AtomicFile's, as SnapshotWriter does) or returned
/// whole as a string (the same text). `threads`: the rows of a large frame are formatted on
/// that many threads (io::put_rows; the same text).
void particles_vtp(io::Sink& s, const SnapshotFrame& f, const std::string& encoding = "ascii", int threads = 1);
void contacts_vtp(io::Sink& s, const SnapshotFrame& f, const std::string& encoding = "ascii", int threads = 1);
void lammps_dump(io::Sink& s, const SnapshotFrame& f, int threads = 1);
std::string particles_vtp(const SnapshotFrame& f, const std::string& encoding = "ascii");
std::string contacts_vtp(const SnapshotFrame& f, const std::string& encoding = "ascii");
std::string lammps_dump(const SnapshotFrame& f);
/// The contact table of the frame as CSV (header: contacts_csv_header) and as a LAMMPS
/// `dump local` frame; both in the order of the contact table (pair order).
extern const char* const contacts_csv_header;
void contacts_csv(io::Sink& s, const SnapshotFrame& f, int threads = 1);
void contacts_dump_local(io::Sink& s, const SnapshotFrame& f, int threads = 1);
std::string contacts_csv(const SnapshotFrame& f);
std::string contacts_dump_local(const SnapshotFrame& f);
/// Base64 (RFC 4648, with padding) of bytes.
std::string base64(const std::string& bytes);

}  // namespace wetdem

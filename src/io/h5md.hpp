#pragma once
// OUT/trajectory.h5 (output.h5md = true): every snapshot's particles in one HDF5 file in
// the H5MD 1.1 layout (https://www.nongnu.org/h5md/), for tools that read H5MD (h5py,
// H5MD readers that take 2D boxes; docs/visualization.md). Built only with libhdf5-dev
// (CMake option WETDEM_HDF5); without it the key is refused as bad input.
//
//   /h5md                          version = [1, 1]; author (name), creator (name, version);
//                                  modules/units (version [1, 0], system = "wetdem")
//   /particles/all/box             dimension = 2 (scalar), boundary = ["periodic"|"none"] x 2;
//                                  edges, offset: step, time, value [T][2] (the box of
//                                  each frame: its size and lower corner)
//   /particles/all/position        step [T] int64, time [T] float64, value [T][N][2] float64
//   /particles/all/velocity        step, time (hard links to position's), value [T][N][2]
//   /particles/all/force           step, time, value [T][N][2] (the last force pass)
//   /particles/all/spin            step, time, value [T][N] (ω, counter-clockwise)
//   /particles/all/id, species, diameter   fixed [N]: id, group (0 system, 1 fixed, 2 driven), d
//   /particles/all/d_damp_n, d_damp_t, d_slip, d_bb   output.dissipation: step, time, value [T][N]
//                                  (each particle's share of the losses, docs/outputs.md)
//   /observables/NAME              step, time, value [T]: the ledger and stored energies
//                                  (timeseries.csv's energy columns, same names)
// Every `value` with a dimension, every `time` and `diameter` carry a `unit` attribute
// (H5MD units module; "d_bar", "tau_c", "m_bar": the mean diameter, the collision time
// and the mass unit; e.g. "m_bar d_bar+2 tau_c-2" for an energy).
// Particles are stored in id order (row k is the particle with id k), frames in the
// order of snapshots/index.csv. The file is flushed at every checkpoint; a resumed run
// cuts the time series back to the checkpoint's snapshot count and continues them.
#include <cstdint>
#include <memory>
#include <string>

namespace wetdem {

struct SnapshotFrame;

/// Whether this build can write H5MD (linked with HDF5).
bool h5md_available();

class H5mdWriter {
 public:
  H5mdWriter();
  ~H5mdWriter();
  H5mdWriter(const H5mdWriter&) = delete;
  H5mdWriter& operator=(const H5mdWriter&) = delete;
  /// New file, or (resume) the existing one with its frames cut back to `frames`.
  void open(const std::string& path, bool resume, std::int64_t frames);
  void write(const SnapshotFrame& f);
  void flush();
  void close();
  bool is_open() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace wetdem

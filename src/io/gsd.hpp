#pragma once
// OUT/trajectory.gsd (output.gsd = true): every snapshot in HOOMD-blue's GSD format
// (file layer 2.0, schema "hoomd" 1.4; https://gsd.readthedocs.io), which OVITO, freud and
// the gsd Python package read. Written by this file from the GSD specification (no libgsd).
//
// Each frame holds, particles in id order (row k is the particle with id k):
//   configuration/step        uint64       the step
//   configuration/dimensions  uint8        2
//   configuration/box         float[6]     Lx, Ly, Lz = 0 (HOOMD's 2D box), tilts 0
//   particles/N               uint32
//   particles/types           int8[3][M]   "system", "fixed", "driven" (the groups)
//   particles/typeid          uint32[N]    the group
//   particles/mass, diameter  float[N]
//   particles/position        float[N][3]  relative to the box centre (HOOMD's box is
//                                          centred on 0), z = 0
//   particles/velocity        float[N][3]  vz = 0
//   log/wetdem/t              double       time (τc)
//   log/wetdem/box_origin     double[2]    the box centre in wetdem's coordinates: a
//                                          position in wetdem's frame is position + box_origin
//   log/wetdem/<name>         double       the frame's observables (SnapshotFrame::observables:
//                                          the ledger and stored energies, timeseries.csv's
//                                          energy columns, same names and values)
//   log/particles/d_damp_n, d_damp_t, d_slip, d_bb   double[N]   output.dissipation: each
//                                          particle's share of the losses (docs/outputs.md)
// The box is the periodic extent along a periodic direction and the particles' bounding
// box (with their radii) along a walled one, as in trajectory.h5.
//
// Streamed: a frame's data is written first, then its index entries, so a killed run's
// file reads up to its last complete frame. A resumed run cuts the file back to the
// checkpoint's snapshot count (the index entries after it are cleared and the file is
// truncated after the last kept byte) and appends from there.
#include <cstdint>
#include <string>
#include <vector>

namespace wetdem {

struct SnapshotFrame;

class GsdWriter {
 public:
  GsdWriter() = default;
  ~GsdWriter();
  GsdWriter(const GsdWriter&) = delete;
  GsdWriter& operator=(const GsdWriter&) = delete;
  /// New file, or (resume) the existing one cut back to `frames` frames.
  void open(const std::string& path, bool resume, std::int64_t frames);
  void write(const SnapshotFrame& f);
  /// fsync (at checkpoints).
  void flush();
  void close();
  bool is_open() const { return fd_ >= 0; }

  struct Entry {
    std::uint64_t frame = 0, n = 0;
    std::int64_t location = 0;
    std::uint32_t m = 0;
    std::uint16_t id = 0;
    std::uint8_t type = 0, flags = 0;
  };

 private:
  void create(const std::vector<std::string>& names);
  void write_header();
  void pwrite_all(const void* data, std::size_t n, std::uint64_t at, const char* what);
  std::string path_;
  int fd_ = -1;
  std::vector<std::string> names_;  ///< the name list (an entry's id is its position)
  std::vector<Entry> index_;        ///< the entries written so far
  std::uint64_t index_location_ = 0, index_capacity_ = 0, namelist_location_ = 0, namelist_blocks_ = 0;
  std::uint64_t end_ = 0;  ///< where the next data goes (the file's end)
  std::uint64_t frames_ = 0;
};

}  // namespace wetdem

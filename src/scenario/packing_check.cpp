#include "scenario/packing_check.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <utility>

#include "core/error.hpp"

namespace wetdem {

void check_pack_crowding(const std::vector<ParticleSpec>& specs, double max_overlap, const std::string& what,
                         double box_area, const std::string& box_what) {
  std::vector<std::uint32_t> sys;
  sys.reserve(specs.size());
  double xlo = INFINITY, xhi = -INFINITY, ylo = INFINITY, yhi = -INFINITY, dmax = 0, disk_area = 0;
  for (std::size_t k = 0; k < specs.size(); ++k) {
    const ParticleSpec& q = specs[k];
    if (q.group != Group::system) continue;
    sys.push_back(static_cast<std::uint32_t>(k));
    const double r = 0.5 * q.d;
    xlo = std::min(xlo, q.x - r), xhi = std::max(xhi, q.x + r);
    ylo = std::min(ylo, q.y - r), yhi = std::max(yhi, q.y + r);
    dmax = std::max(dmax, q.d);
    disk_area += std::numbers::pi * r * r;
  }
  if (sys.size() < 2 || !(dmax > 0)) return;

  // 1. the area of the disks, shrunk so that those passing the overlap test are disjoint
  const double shrink = 1.0 - max_overlap;
  const double bbox = (xhi - xlo) * (yhi - ylo);
  const bool in_box = box_area > 0 && box_area < bbox;
  const double area = in_box ? box_area : bbox;
  if (shrink > 0 && area > 0 && std::isfinite(area) && shrink * shrink * disk_area > area)
    throw InputError(fmt::format(
        "{}: its {} disks cover an area of {:.6g}, {:.4g} times the area they lie in ({} = {:.6g}); even shrunk by "
        "1 − health.max_overlap = {} (the most two disks may overlap) they would cover {:.4g} of it, so they overlap "
        "far beyond health.max_overlap: is the file in units of the mean diameter d̄ (about 1)?",
        what, sys.size(), disk_area, disk_area / area,
        in_box ? box_what : fmt::format("the bounding box of the disks, {:.6g} × {:.6g}", xhi - xlo, yhi - ylo), area,
        shrink, shrink * shrink * disk_area / area));

  // 2. the overlaps, on a grid of cells at least dmax wide, sorted by cell (no array sized
  // by the extent): neighbours are in the 3 × 3 cells around a disk's
  const double w = xhi - xlo, h = yhi - ylo;
  const double cell =
      std::max({dmax, w / 1e9, h / 1e9, std::sqrt(std::max(0.0, w * h) / static_cast<double>(sys.size()))});
  auto cell_of = [&](const ParticleSpec& q) {
    return std::pair<std::int64_t, std::int64_t>{static_cast<std::int64_t>(std::floor((q.x - xlo) / cell)),
                                                 static_cast<std::int64_t>(std::floor((q.y - ylo) / cell))};
  };
  std::vector<std::pair<std::pair<std::int64_t, std::int64_t>, std::uint32_t>> grid;
  grid.reserve(sys.size());
  for (const std::uint32_t k : sys) grid.push_back({cell_of(specs[k]), k});
  std::sort(grid.begin(), grid.end());
  std::size_t count = 0;
  std::uint32_t fa = 0, fb = 0;
  double fov = 0;
  for (const std::uint32_t a : sys) {
    const ParticleSpec& p = specs[a];
    const auto [cx, cy] = cell_of(p);
    // the cells (ix, cy − 1 .. cy + 1) are one run of the sorted grid: one search per column
    for (std::int64_t ix = cx - 1; ix <= cx + 1; ++ix) {
      auto it = std::lower_bound(grid.begin(), grid.end(), std::pair{std::pair{ix, cy - 1}, std::uint32_t{0}});
      for (; it != grid.end() && it->first.first == ix && it->first.second <= cy + 1; ++it) {
        const std::uint32_t b = it->second;
        if (b <= a) continue;
        const ParticleSpec& q = specs[b];
        const double dx = p.x - q.x, dy = p.y - q.y, dmin = std::min(p.d, q.d);
        const double ov = 0.5 * (p.d + q.d) - std::sqrt(dx * dx + dy * dy);
        if (!(ov > max_overlap * dmin)) continue;
        if (count++ == 0) fa = a, fb = b, fov = ov / dmin;
        if (count >= kOverlapCountCap) goto counted;
      }
    }
  }
counted:
  if (count == 0) return;
  const ParticleSpec &p = specs[fa], &q = specs[fb];
  throw InputError(fmt::format(
      "{}: {}{} {} of disks overlap by more than health.max_overlap = {} of the smaller diameter (the initial health "
      "check's limit); the first: particle {} (data row {}) at ({}, {}) with d = {} and particle {} (data row {}) at "
      "({}, "
      "{}) with d = {}, an overlap of {:.4g} of the smaller diameter. Move them apart, check the file's units "
      "(diameters "
      "in d̄, about 1), or raise health.max_overlap",
      what, count >= kOverlapCountCap ? "at least " : "", count, count == 1 ? "pair" : "pairs", max_overlap, fa, fa + 1,
      p.x, p.y, p.d, fb, fb + 1, q.x, q.y, q.d, fov));
}

}  // namespace wetdem

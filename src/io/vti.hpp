#pragma once
// VTK XML ImageData (.vti, ASCII) of cell data on a 2D grid, and a .pvd collection of such
// files, written by hand (no VTK library), for the profiles' maps (profiles.map;
// docs/outputs.md). ParaView opens both; python/wetdem reads them (Run.maps()).
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace wetdem::io {

/// A grid of nx × ny cells from (x0, y0) with spacing (dx, dy); cell (ix, iy) at iy × nx + ix.
struct ImageGrid {
  std::int64_t nx = 0, ny = 0;
  double x0 = 0, y0 = 0, dx = 1, dy = 1;
};

/// One cell array: one component (a scalar) or two (a vector, written with z = 0).
/// Non-finite values are written as 0 (VTK's ASCII reader takes no "nan").
struct CellArray {
  std::string name;
  std::vector<const std::vector<double>*> components;
};

/// The .vti text: the grid, FieldData of the (name, integer) pairs, and the cell arrays.
std::string image_data_vti(const ImageGrid& g, const std::vector<std::pair<std::string, std::int64_t>>& fields,
                           const std::vector<CellArray>& arrays);

/// A .pvd collection of (timestep, file relative to the .pvd) entries.
std::string collection_pvd(const std::vector<std::pair<std::int64_t, std::string>>& entries);

}  // namespace wetdem::io

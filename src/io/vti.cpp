#include "io/vti.hpp"

#include <fmt/format.h>

#include <cmath>

#include "io/files.hpp"

namespace wetdem::io {

namespace {
std::string value(double v) {
  return num(std::isfinite(v) ? v : 0.0);
}
}  // namespace

std::string image_data_vti(const ImageGrid& g, const std::vector<std::pair<std::string, std::int64_t>>& fields,
                           const std::vector<CellArray>& arrays) {
  const std::string extent = fmt::format("0 {} 0 {} 0 0", g.nx, g.ny);
  std::string s = "<?xml version=\"1.0\"?>\n<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\">\n";
  s += fmt::format("  <ImageData WholeExtent=\"{}\" Origin=\"{} {} 0\" Spacing=\"{} {} 1\">\n", extent, num(g.x0),
                   num(g.y0), num(g.dx), num(g.dy));
  s += "    <FieldData>\n";
  for (const auto& [name, v] : fields)
    s += fmt::format(
        "      <DataArray type=\"Int64\" Name=\"{}\" NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>\n", name, v);
  s += "    </FieldData>\n";
  s += fmt::format("    <Piece Extent=\"{}\">\n      <PointData/>\n      <CellData>\n", extent);
  const auto n = static_cast<std::size_t>(g.nx * g.ny);
  for (const CellArray& a : arrays) {
    const bool vec = a.components.size() > 1;
    s += fmt::format("        <DataArray type=\"Float64\" Name=\"{}\" NumberOfComponents=\"{}\" format=\"ascii\">\n",
                     a.name, vec ? 3 : 1);
    for (std::size_t c = 0; c < n; ++c) {
      s += "          ";
      for (std::size_t k = 0; k < a.components.size(); ++k) {
        const std::vector<double>& v = *a.components[k];
        s += (k ? " " : "") + value(c < v.size() ? v[c] : 0.0);
      }
      if (vec && a.components.size() == 2) s += " 0";
      s += '\n';
    }
    s += "        </DataArray>\n";
  }
  s += "      </CellData>\n    </Piece>\n  </ImageData>\n</VTKFile>\n";
  return s;
}

std::string collection_pvd(const std::vector<std::pair<std::int64_t, std::string>>& entries) {
  std::string s = "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\">\n  <Collection>\n";
  for (const auto& [t, f] : entries) s += fmt::format("    <DataSet timestep=\"{}\" part=\"0\" file=\"{}\"/>\n", t, f);
  s += "  </Collection>\n</VTKFile>\n";
  return s;
}

}  // namespace wetdem::io

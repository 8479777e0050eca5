#pragma once
// The simulation domain: open (the cell grid follows the particles) or periodic in x
// and/or y (minimum image; used by the benchmark pack and gas tests).
#include <cmath>

namespace wetdem {

struct Domain {
  bool periodic_x = false, periodic_y = false;
  double xlo = 0, xhi = 0, ylo = 0, yhi = 0;  ///< box (only periodic directions use it)

  double lx() const { return xhi - xlo; }
  double ly() const { return yhi - ylo; }
  bool periodic() const { return periodic_x || periodic_y; }

  /// Minimum-image separation.
  void min_image(double& dx, double& dy) const {
    if (periodic_x) dx -= lx() * std::nearbyint(dx / lx());
    if (periodic_y) dy -= ly() * std::nearbyint(dy / ly());
  }
  /// Wrap a coordinate into [lo, hi) for periodic directions.
  double wrap_x(double x) const {
    if (!periodic_x) return x;
    double r = x - lx() * std::floor((x - xlo) / lx());
    return r >= xhi ? r - lx() : r;
  }
  double wrap_y(double y) const {
    if (!periodic_y) return y;
    double r = y - ly() * std::floor((y - ylo) / ly());
    return r >= yhi ? r - ly() : r;
  }
};

}  // namespace wetdem

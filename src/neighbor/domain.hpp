#pragma once
// The simulation domain: open (the cell grid follows the particles) or periodic in x
// and/or y (minimum image), optionally with Lees–Edwards boundaries.
//
// Lees–Edwards (scenario.type = "lees_edwards", docs/experiments/lees_edwards.md): periodic
// in x and y, and the image of the box above it (y + ly) is shifted by `le_shift` in x and
// moves at (le_vx, le_vy) relative to the box (le_vy: the rate of change of ly when the
// box height is servo-controlled). For a pair (i, j) with raw separation (dx, dy), the
// image of j nearest to i is k = round(dy/ly) boxes up: dy −= k ly, dx −= k le_shift, then
// the x minimum image; the relative velocity loses k (le_vx, le_vy). This is the only place
// the shift is written: image() below, over the number type, is what the pair loops, the
// neighbour build, the stored energies and the snapshots call.
#include <cmath>

#include "core/simd.hpp"

namespace wetdem {

struct Domain {
  bool periodic_x = false, periodic_y = false;
  double xlo = 0, xhi = 0, ylo = 0, yhi = 0;  ///< box (only periodic directions use it)
  bool lees_edwards = false;                  ///< sliding images across y (periodic_x and periodic_y set)
  double le_shift = 0;                        ///< x offset of the image above, in [0, lx)
  double le_vx = 0, le_vy = 0;                ///< velocity of the image above relative to the box
  double le_travel = 0;                       ///< Σ |Δ le_shift| + |Δ ly| so far (the neighbour rebuild test)

  double lx() const { return xhi - xlo; }
  double ly() const { return yhi - ylo; }
  bool periodic() const { return periodic_x || periodic_y; }

  /// Minimum-image separation.
  void min_image(double& dx, double& dy) const;
  /// Wrap a coordinate into [lo, hi) for periodic directions (x only under Lees–Edwards:
  /// a particle crossing y is moved by its scenario, which also changes its velocity).
  double wrap_x(double x) const {
    if (!periodic_x) return x;
    double r = x - lx() * std::floor((x - xlo) / lx());
    return r >= xhi ? r - lx() : r;
  }
  double wrap_y(double y) const {
    if (!periodic_y || lees_edwards) return y;
    double r = y - ly() * std::floor((y - ylo) / ly());
    return r >= yhi ? r - ly() : r;
  }
};

inline namespace WETDEM_ARCH_NS {

/// The nearest periodic image of a separation d in a box of length L, for |d| < 1.5 L (a
/// listed pair between rebuilds: both positions are wrapped at a build and move less than a
/// skin after it). Two compares and selects instead of d − L·round(d/L): the same numbers
/// (d − L, d + L or d), without a division; the two can differ only within an ulp of
/// |d| = L/2, where both images are equally near.
template <class T>
WETDEM_INLINE T nearest_image(const T& d, double L) {
  const T half(0.5 * L);
  return simd::select(d > half, d - T(L), simd::select(d < -half, d + T(L), d));
}

/// The nearest image under Lees–Edwards boundaries (the domain must have lees_edwards set):
/// separation (dx, dy) and relative velocity (dvx, dvy) of i and j's nearest image; k the
/// number of boxes that image lies above j (a whole number, as T).
template <class T>
inline void lees_edwards_image(T& dx, T& dy, T& dvx, T& dvy, T& k, double lx, double ly, double shift, double vx,
                               double vy) {
  k = simd::round_nearest(dy / T(ly));
  dy = dy - T(ly) * k;
  dx = dx - T(shift) * k;
  dx = dx - T(lx) * simd::round_nearest(dx / T(lx));
  dvx = dvx - T(vx) * k;
  dvy = dvy - T(vy) * k;
}

}  // namespace WETDEM_ARCH_NS

inline void Domain::min_image(double& dx, double& dy) const {
  if (lees_edwards) {
    double dvx = 0, dvy = 0, k = 0;
    lees_edwards_image(dx, dy, dvx, dvy, k, lx(), ly(), le_shift, le_vx, le_vy);
    return;
  }
  if (periodic_x) dx -= lx() * std::nearbyint(dx / lx());
  if (periodic_y) dy -= ly() * std::nearbyint(dy / ly());
}

}  // namespace wetdem

#include "diag/d2min.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace wetdem {

std::vector<double> d2min(const std::vector<double>& x0, const std::vector<double>& y0, const std::vector<double>& x1,
                          const std::vector<double>& y1, double radius) {
  const std::size_t n = x0.size();
  std::vector<double> out(n, std::numeric_limits<double>::quiet_NaN());
  if (n == 0) return out;
  double xmin = x0[0], xmax = x0[0], ymin = y0[0], ymax = y0[0];
  for (std::size_t k = 0; k < n; ++k) {
    xmin = std::min(xmin, x0[k]);
    xmax = std::max(xmax, x0[k]);
    ymin = std::min(ymin, y0[k]);
    ymax = std::max(ymax, y0[k]);
  }
  const double c = radius;
  const auto ncx = std::max<long>(1, static_cast<long>((xmax - xmin) / c) + 1);
  const auto ncy = std::max<long>(1, static_cast<long>((ymax - ymin) / c) + 1);
  std::vector<long> head(static_cast<std::size_t>(ncx * ncy), -1), next(n, -1);
  auto cell = [&](std::size_t k, long& cx, long& cy) {
    cx = std::min(ncx - 1, static_cast<long>((x0[k] - xmin) / c));
    cy = std::min(ncy - 1, static_cast<long>((y0[k] - ymin) / c));
  };
  // insert in reverse so each cell list runs in increasing index order (fixed sum order)
  for (std::size_t kk = n; kk-- > 0;) {
    long cx, cy;
    cell(kk, cx, cy);
    const auto ci = static_cast<std::size_t>(cy * ncx + cx);
    next[kk] = head[ci];
    head[ci] = static_cast<long>(kk);
  }
  const double r2 = radius * radius;
  std::vector<std::size_t> nb;
  for (std::size_t p = 0; p < n; ++p) {
    long cx, cy;
    cell(p, cx, cy);
    nb.clear();
    for (long oy = -1; oy <= 1; ++oy)
      for (long ox = -1; ox <= 1; ++ox) {
        const long xx = cx + ox, yy = cy + oy;
        if (xx < 0 || yy < 0 || xx >= ncx || yy >= ncy) continue;
        for (long q = head[static_cast<std::size_t>(yy * ncx + xx)]; q >= 0; q = next[static_cast<std::size_t>(q)]) {
          const auto qq = static_cast<std::size_t>(q);
          if (qq == p) continue;
          const double dx = x0[qq] - x0[p], dy = y0[qq] - y0[p];
          if (dx * dx + dy * dy < r2) nb.push_back(qq);
        }
      }
    std::sort(nb.begin(), nb.end());
    double X00 = 0, X01 = 0, X10 = 0, X11 = 0, Y00 = 0, Y01 = 0, Y11 = 0;
    for (std::size_t q : nb) {
      const double a0 = x0[q] - x0[p], a1 = y0[q] - y0[p];  // r_np(t)
      const double b0 = x1[q] - x1[p], b1 = y1[q] - y1[p];  // r_np(t+Δt)
      X00 += b0 * a0;
      X01 += b0 * a1;
      X10 += b1 * a0;
      X11 += b1 * a1;
      Y00 += a0 * a0;
      Y01 += a0 * a1;
      Y11 += a1 * a1;
    }
    const double det = Y00 * Y11 - Y01 * Y01;
    if (nb.size() < 2 || !(std::fabs(det) > 1e-12 * (Y00 * Y11 + 1e-300))) continue;
    // J = X Y⁻¹, Y⁻¹ = [[Y11, −Y01], [−Y01, Y00]] / det
    const double J00 = (X00 * Y11 - X01 * Y01) / det, J01 = (X01 * Y00 - X00 * Y01) / det;
    const double J10 = (X10 * Y11 - X11 * Y01) / det, J11 = (X11 * Y00 - X10 * Y01) / det;
    double s = 0.0;
    for (std::size_t q : nb) {
      const double a0 = x0[q] - x0[p], a1 = y0[q] - y0[p];
      const double b0 = x1[q] - x1[p], b1 = y1[q] - y1[p];
      const double e0 = b0 - (J00 * a0 + J01 * a1), e1 = b1 - (J10 * a0 + J11 * a1);
      s += e0 * e0 + e1 * e1;
    }
    out[p] = s;
  }
  return out;
}

double finite_mean(const std::vector<double>& v) {
  double s = 0.0;
  std::size_t n = 0;
  for (double x : v)
    if (std::isfinite(x)) {
      s += x;
      ++n;
    }
  return n ? s / static_cast<double>(n) : std::numeric_limits<double>::quiet_NaN();
}

}  // namespace wetdem

// D²min (Falk & Langer): zero for any affine map, and a hand-computed value for a small
// configuration with one displaced particle.
#include <gtest/gtest.h>

#include <cmath>

#include "core/rng.hpp"
#include "diag/d2min.hpp"

using namespace wetdem;

TEST(D2min, ZeroForAffineMaps) {
  Rng rng(3);
  std::vector<double> x0(400), y0(400);
  for (std::size_t k = 0; k < x0.size(); ++k) {
    x0[k] = rng.uniform(0, 20);
    y0[k] = rng.uniform(0, 20);
  }
  const double maps[][6] = {
      {1, 0, 0, 1, 0, 0}, {1.1, 0.05, -0.02, 0.95, 3.0, -1.0}, {0.8, 0.6, -0.6, 0.8, 0, 0}, {1, 0.3, 0, 1, 0.5, 0.5}};
  for (const auto& M : maps) {
    std::vector<double> x1(x0.size()), y1(y0.size());
    for (std::size_t k = 0; k < x0.size(); ++k) {
      x1[k] = M[0] * x0[k] + M[1] * y0[k] + M[4];
      y1[k] = M[2] * x0[k] + M[3] * y0[k] + M[5];
    }
    const auto d = d2min(x0, y0, x1, y1, 2.5);
    std::size_t finite = 0;
    for (double v : d)
      if (std::isfinite(v)) {
        EXPECT_LT(v, 1e-20);
        ++finite;
      }
    EXPECT_GT(finite, 390u);
  }
}

TEST(D2min, HandComputedSquareWithOneDisplacedCorner) {
  // p at the origin with neighbours (1,0), (0,1), (1,1) (radius 1.5); after the interval
  // the corner (1,1) moves to (1+δ, 1). With a = r(t), b = r(t+Δt):
  //   Y = Σ a⊗a = [[2,1],[1,2]], X = Σ b⊗a = [[2+δ, 1+δ],[1, 2]],
  //   J = X Y⁻¹ = [[1 + δ/3, δ/3], [0, 1]], residuals: (−δ/3, 0), (−δ/3, 0), (δ/3, 0),
  //   D²min(p) = 3 (δ/3)² = δ²/3.
  const double delta = 0.3;
  std::vector<double> x0 = {0, 1, 0, 1}, y0 = {0, 0, 1, 1};
  std::vector<double> x1 = {0, 1, 0, 1 + delta}, y1 = {0, 0, 1, 1};
  const auto d = d2min(x0, y0, x1, y1, 1.5);
  EXPECT_NEAR(d[0], delta * delta / 3.0, 1e-15);
  // the displaced particle itself: neighbours (−1,0)->(−1−δ,0), (0,−1)->(−δ,−1), (−1,−1)->(−1−δ,−1):
  // the relative motion is a pure translation by (−δ, 0) plus zero strain -> J fits only
  // the linear part: residual δ²·(something) computed by the formula below
  {
    // direct evaluation of the minimisation for particle 3
    double Y00 = 0, Y01 = 0, Y11 = 0, X00 = 0, X01 = 0, X10 = 0, X11 = 0;
    for (int n = 0; n < 3; ++n) {
      const double a0 = x0[n] - x0[3], a1 = y0[n] - y0[3], b0 = x1[n] - x1[3], b1 = y1[n] - y1[3];
      Y00 += a0 * a0;
      Y01 += a0 * a1;
      Y11 += a1 * a1;
      X00 += b0 * a0;
      X01 += b0 * a1;
      X10 += b1 * a0;
      X11 += b1 * a1;
    }
    const double det = Y00 * Y11 - Y01 * Y01;
    const double J00 = (X00 * Y11 - X01 * Y01) / det, J01 = (X01 * Y00 - X00 * Y01) / det;
    const double J10 = (X10 * Y11 - X11 * Y01) / det, J11 = (X11 * Y00 - X10 * Y01) / det;
    double s = 0;
    for (int n = 0; n < 3; ++n) {
      const double a0 = x0[n] - x0[3], a1 = y0[n] - y0[3], b0 = x1[n] - x1[3], b1 = y1[n] - y1[3];
      const double e0 = b0 - J00 * a0 - J01 * a1, e1 = b1 - J10 * a0 - J11 * a1;
      s += e0 * e0 + e1 * e1;
    }
    EXPECT_NEAR(d[3], s, 1e-15);
    EXPECT_NEAR(d[3], delta * delta / 3.0, 1e-15);  // by symmetry the same value
  }
}

TEST(D2min, IsolatedParticleIsNaNAndLeftOutOfTheMean) {
  std::vector<double> x0 = {0, 10}, y0 = {0, 0};
  const auto d = d2min(x0, y0, x0, y0, 2.5);
  EXPECT_TRUE(std::isnan(d[0]));
  EXPECT_TRUE(std::isnan(finite_mean(d)));
  EXPECT_EQ(finite_mean({1.0, std::nan(""), 3.0}), 2.0);
}

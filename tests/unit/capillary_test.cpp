// Capillary kernel: closed-form energy against adaptive quadrature of the force, the
// force as the derivative of the energy, the four rupture distances against the hand
// values of docs/model.md §3, and ε = 10 − δ² (the paper's 8.8795 fails the quadrature).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>

#include "contact/laws/capillary.hpp"
#include "core/units.hpp"

using namespace wetdem;

namespace {

capillary::Params params(capillary::Rupture r = capillary::Rupture::willett) {
  capillary::Params p;
  p.sigma = units::sigma_sim(0.072, 5e-4, 2500, 9.81, 4000);
  p.theta = 12.0 * std::numbers::pi / 180.0;
  p.cos_theta = std::cos(p.theta);
  p.volume = 7.4e-3;
  p.rupture = r;
  return p;
}

// adaptive Simpson quadrature to a relative tolerance
double simpson(const std::function<double(double)>& f, double a, double b, double fa, double fm, double fb,
               double whole, double tol, int depth) {
  const double m = 0.5 * (a + b), lm = 0.5 * (a + m), rm = 0.5 * (m + b);
  const double flm = f(lm), frm = f(rm);
  const double left = (m - a) / 6.0 * (fa + 4 * flm + fm), right = (b - m) / 6.0 * (fm + 4 * frm + fb);
  if (depth <= 0 || std::fabs(left + right - whole) <= 15.0 * tol) return left + right + (left + right - whole) / 15.0;
  return simpson(f, a, m, fa, flm, fm, left, 0.5 * tol, depth - 1) +
         simpson(f, m, b, fm, frm, fb, right, 0.5 * tol, depth - 1);
}
double integrate(const std::function<double(double)>& f, double a, double b, double tol) {
  const double fa = f(a), fb = f(b), fm = f(0.5 * (a + b));
  return simpson(f, a, b, fa, fm, fb, (b - a) / 6.0 * (fa + 4 * fm + fb), tol, 50);
}

}  // namespace

TEST(Capillary, EpsilonIsTenMinusDeltaSquared) {
  EXPECT_DOUBLE_EQ(capillary::epsilon, 8.8975);
}

TEST(Capillary, ClosedFormEnergyEqualsQuadrature) {
  const auto p = params();
  for (double d : {0.8, 0.9, 1.0, 1.09, 1.2, 2.0 * 0.8 * 1.2 / 2.0}) {
    const double smax = capillary::s_max(d, p);
    for (double S : {0.25 * smax, 0.5 * smax, smax}) {
      const double exact = integrate([&](double s) { return capillary::force(s, d, p); }, 0.0, S, 1e-15);
      const double closed = capillary::energy(S, d, p);
      EXPECT_NEAR(closed / exact, 1.0, 1e-10) << "d = " << d << ", S = " << S;
    }
  }
}

TEST(Capillary, PrintedEpsilonWouldFailTheQuadrature) {
  // the same closed form with the paper's ε = 8.8795 is off by far more than 1e-10
  const auto p = params();
  const double d = 1.0, S = capillary::s_max(d, p), eps = 8.8795, delta = 1.05;
  const double pre = 4.0 * std::numbers::pi * p.sigma * p.cos_theta * std::sqrt(d * p.volume / (2.0 * eps));
  const double a = 5.0 * std::sqrt(d / (2.0 * p.volume * eps));
  const double wrong = pre * (std::atan(a * S + delta / std::sqrt(eps)) - std::atan(delta / std::sqrt(eps)));
  const double exact = integrate([&](double s) { return capillary::force(s, d, p); }, 0.0, S, 1e-15);
  EXPECT_GT(std::fabs(wrong / exact - 1.0), 1e-5);
}

TEST(Capillary, ForceIsDerivativeOfEnergy) {
  const auto p = params();
  for (double d : {0.8, 1.0, 1.2}) {
    const double smax = capillary::s_max(d, p);
    for (double S : {0.05 * smax, 0.3 * smax, 0.7 * smax, 0.99 * smax}) {
      const double h = 1e-6 * smax;
      const double fd = (capillary::energy(S + h, d, p) - capillary::energy(S - h, d, p)) / (2 * h);
      EXPECT_NEAR(fd / capillary::force(S, d, p), 1.0, 1e-8) << "d = " << d << ", S = " << S;
    }
  }
}

TEST(Capillary, ForceAtContactAndOverlap) {
  const auto p = params();
  EXPECT_NEAR(capillary::force(0.0, 1.0, p), std::numbers::pi * p.sigma * p.cos_theta, 1e-15);
  EXPECT_EQ(capillary::force(-0.05, 1.0, p), capillary::force(0.0, 1.0, p));  // S < 0 is taken as 0
  EXPECT_NEAR(capillary::force_at_contact(1.0, p), 0.085, 0.001);  // docs/model.md §8: F_c(0) ≈ 0.085 at d̄ = 0.5 mm
  EXPECT_EQ(capillary::energy(-0.1, 1.0, p), 0.0);
}

TEST(Capillary, RuptureDistancesMatchHandValues) {
  // docs/model.md §3, d = 1, θ = 12°, V = 7.4e-3
  EXPECT_NEAR(capillary::s_max(1.0, params(capillary::Rupture::willett)), 0.2237, 5e-5);
  EXPECT_NEAR(capillary::s_max(1.0, params(capillary::Rupture::paper_printed)), 0.5984, 5e-5);
  EXPECT_NEAR(capillary::s_max(1.0, params(capillary::Rupture::paper_corrected)), 0.4473, 5e-5);
  EXPECT_NEAR(capillary::s_max(1.0, params(capillary::Rupture::lian)), 0.2153, 5e-5);
}

TEST(Capillary, RuptureDistancesForAnUnequalPair) {
  // di = 0.8, dj = 1.2: reduced diameter 2·0.96/2.0 = 0.96; values computed by hand
  // from the formulas of docs/model.md §3 (θ = 0.20944 rad, V = 7.4e-3, V^{1/3} = 0.194870)
  const double d = capillary::reduced_diameter(0.8, 1.2);
  EXPECT_NEAR(d, 0.96, 1e-15);
  const double th = 12.0 * std::numbers::pi / 180.0, v13 = std::cbrt(7.4e-3);
  const double r = 0.48, vs13 = std::cbrt(7.4e-3 / (r * r * r));
  EXPECT_NEAR(capillary::s_max(d, params(capillary::Rupture::willett)), r * (1 + th / 2) * (vs13 + 0.1 * vs13 * vs13),
              1e-14);
  EXPECT_NEAR(capillary::s_max(d, params(capillary::Rupture::willett)), 0.22402, 5e-5);
  EXPECT_NEAR(capillary::s_max(d, params(capillary::Rupture::paper_printed)),
              (2 + th) * (v13 / d + 2 * v13 * v13 / (d * d)), 1e-14);
  EXPECT_NEAR(capillary::s_max(d, params(capillary::Rupture::paper_printed)), 0.63057, 5e-5);
  EXPECT_NEAR(capillary::s_max(d, params(capillary::Rupture::paper_corrected)), 0.46670, 5e-5);
  EXPECT_NEAR(capillary::s_max(d, params(capillary::Rupture::lian)), 0.2153, 5e-5);  // independent of d
}

TEST(Capillary, StoredEnergyFromThePairConstantsEqualsTheClosedForm) {
  // capillary::stored_energy (over T, used by the pair loops for e_bf) against energy()
  capillary::Params p;
  p.sigma = 2.767e-2;
  p.cos_theta = std::cos(12.0 * std::numbers::pi / 180.0);
  for (double d : {0.8, 0.96, 1.0, 1.2}) {
    const double f0 = capillary::force_at_contact(d, p), k = capillary::separation_scale(d, p);
    for (double S : {0.0, 1e-6, 0.01, 0.1, 0.2237, 0.6, 3.0}) {
      const double a = capillary::stored_energy(S, f0, k), b = capillary::energy(S, d, p);
      EXPECT_NEAR(a, b, 1e-14 * std::max(1e-3, b)) << "d " << d << " S " << S;
    }
  }
}

TEST(Simd, AtanIsCorrectToAFewUlp) {
  // simd::atan (written over T from the vocabulary so that packs give the reference's
  // bits) against the C library, over the reduction ranges and their edges
  double worst = 0.0;
  for (int k = -20000; k <= 20000; ++k) {
    const double x = std::sinh(k * 1e-3);  // |x| up to ≈ 2.4e8, dense near 0
    const double a = simd::atan(x), b = std::atan(x);
    worst = std::max(worst, std::fabs(a - b) / std::max(std::fabs(b), 1e-300));
  }
  for (double x : {0.66, std::nextafter(0.66, 1.0), 2.41421356237309504880, 1.0, 1e-300, 0.0, -0.0, 1e300}) {
    EXPECT_NEAR(simd::atan(x), std::atan(x), 4.5e-16 * std::fabs(std::atan(x))) << x;
  }
  EXPECT_LT(worst, 4.5e-16);  // 2 ulp
  EXPECT_TRUE(std::signbit(simd::atan(-0.0)));
}

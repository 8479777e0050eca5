#include "diag/coarse_kernel.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace wetdem {

CoarseKernel::CoarseKernel(ProfileKernel kernel, double width) : kernel_(kernel), width_(width) {
  // the Gaussian's integral at kCdfPoints + 1 points over [−3σ, 3σ], interpolated linearly
  // (a density constant on each interval): a table look-up per bin edge instead of erf
  if (kernel_ == ProfileKernel::gaussian) {
    const double s = support(), inv = 1.0 / (width_ * std::numbers::sqrt2);
    cdf_.resize(kCdfPoints + 1);
    for (std::size_t i = 0; i <= kCdfPoints; ++i)
      cdf_[i] = 0.5 * std::erf((-s + 2.0 * s * static_cast<double>(i) / static_cast<double>(kCdfPoints)) * inv);
  }
}

double CoarseKernel::support() const {
  return kernel_ == ProfileKernel::gaussian ? 3.0 * width_ : width_;
}

double CoarseKernel::cdf(double t) const {
  const double s = support();
  t = std::clamp(t, -s, s);
  if (kernel_ == ProfileKernel::box) return 0.5 * t / s;
  const double x = (t + s) / (2.0 * s) * static_cast<double>(kCdfPoints);
  const std::size_t i = std::min(static_cast<std::size_t>(x), kCdfPoints - 1);
  const double f = x - static_cast<double>(i);
  return cdf_[i] + f * (cdf_[i + 1] - cdf_[i]);
}

void CoarseKernel::weights(const KernelAxis& a, double v, std::vector<BinWeight>& out) const {
  out.clear();
  const std::int64_t nb = a.bins;
  const double h = a.len / static_cast<double>(nb), s = support();
  double u = v - a.lo;
  std::int64_t k0 = 0, k1 = 0;
  if (a.periodic) {
    u -= a.len * std::floor(u / a.len);
    k0 = static_cast<std::int64_t>(std::floor((u - s) / h));
    k1 = static_cast<std::int64_t>(std::floor((u + s) / h));
  } else {
    u = std::clamp(u, 0.0, a.len);  // outside the range: at its nearest edge
    k0 = std::max<std::int64_t>(0, static_cast<std::int64_t>(std::floor((u - s) / h)));
    k1 = std::min<std::int64_t>(nb - 1, static_cast<std::int64_t>(std::floor((u + s) / h)));
  }
  double sum = 0, lo = cdf(static_cast<double>(k0) * h - u);
  for (std::int64_t k = k0; k <= k1; ++k) {
    const double hi = cdf(static_cast<double>(k + 1) * h - u), w = hi - lo;
    lo = hi;
    if (!(w > 0)) continue;
    std::int64_t b = k;  // the periodic image's bin (k lies within one range of it)
    while (b < 0) b += nb;
    while (b >= nb) b -= nb;
    out.emplace_back(static_cast<std::int32_t>(b), w);  // (a range narrower than the kernel: a bin twice)
    sum += w;
  }
  if (!(sum > 0)) {  // cannot happen for a finite v (the kernel has mass on either side); NaN: the nearest bin
    out.assign(1, {static_cast<std::int32_t>(
                       std::clamp<std::int64_t>(std::isfinite(u) ? static_cast<std::int64_t>(u / h) : 0, 0, nb - 1)),
                   1.0});
    return;
  }
  const double inv = 1.0 / sum;
  for (auto& [b, w] : out) w *= inv;
}

void KernelTable::build(const CoarseKernel& k, const KernelAxis& a) {
  const std::int64_t cells = a.bins * kSub;
  const double delta = a.len / static_cast<double>(cells);
  begin_.assign(static_cast<std::size_t>(cells) + 1, 0);
  tab_.clear();
  for (std::int64_t c = 0; c < cells; ++c) {
    k.weights(a, a.lo + (static_cast<double>(c) + 0.5) * delta, w_);
    tab_.insert(tab_.end(), w_.begin(), w_.end());
    begin_[static_cast<std::size_t>(c) + 1] = tab_.size();
  }
  key_ = a;
  inv_delta_ = 1.0 / delta;
  inv_len_ = 1.0 / a.len;
  cells_ = static_cast<double>(cells);
  last_ = static_cast<std::size_t>(cells) - 1;
}

}  // namespace wetdem

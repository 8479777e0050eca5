#pragma once
// The coarse-graining kernel of the profiles and maps (docs/dissipation.md "Fields") along one
// axis: equal bins over a range [lo, lo + len), open (a deposit outside is placed at the
// nearest edge, what the edges cut off is given back to the bins inside) or periodic (the
// kernel wraps). A deposit's weights are the kernel's integrals over the bins, renormalised
// to sum to one, so each deposit is conserved exactly (to rounding).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <utility>
#include <vector>

namespace wetdem {

enum class ProfileKernel : std::int32_t { gaussian = 0, box = 1 };

/// The bins of one axis.
struct KernelAxis {
  double lo = 0, len = 1;
  std::int64_t bins = 1;
  bool periodic = false;
  bool operator==(const KernelAxis&) const = default;
};

using BinWeight = std::pair<std::int32_t, double>;

class CoarseKernel {
 public:
  /// `width` in d̄: the Gaussian's σ (truncated at 3σ) or the box's half width.
  CoarseKernel(ProfileKernel kernel, double width);
  /// The weights of a deposit at v: (bin, weight) pairs, weights summing to one.
  void weights(const KernelAxis& a, double v, std::vector<BinWeight>& out) const;
  double support() const;  ///< half the kernel's support

 private:
  double cdf(double t) const;
  static constexpr std::size_t kCdfPoints = 4096;
  ProfileKernel kernel_;
  double width_;
  std::vector<double> cdf_;
};

/// The weights of the deposits in each of kSub sub-cells per bin of an axis (those at the
/// sub-cell's centre), built when first needed for the axis: a deposit is a look-up.
class KernelTable {
 public:
  static constexpr std::int64_t kSub = 64;
  /// The weights of a deposit at v on axis `a` (its table built on the first use of `a`):
  /// `n` (bin, weight) pairs. Inline: the profiles look up every particle and contact of a
  /// sample and every pair of a deposit.
  const BinWeight* lookup(const CoarseKernel& k, const KernelAxis& a, double v, std::size_t& n) {
    if (!(key_ == a)) build(k, a);
    double u = v - a.lo;
    if (a.periodic)
      u -= a.len * std::floor(u * inv_len_);
    else
      u = std::clamp(u, 0.0, a.len);  // outside the range: at its nearest edge
    // the sub-cell; the last one for u = len (or rounding past it), the first for a NaN
    const double c = u * inv_delta_;
    const std::size_t cell = c >= 0.0 && c < cells_ ? static_cast<std::size_t>(c) : c >= cells_ ? last_ : 0;
    n = begin_[cell + 1] - begin_[cell];
    return tab_.data() + begin_[cell];
  }

 private:
  void build(const CoarseKernel& k, const KernelAxis& a);
  KernelAxis key_{0, -1, 0, false};
  double inv_delta_ = 0, inv_len_ = 0, cells_ = 0;
  std::size_t last_ = 0;
  std::vector<std::size_t> begin_;
  std::vector<BinWeight> tab_;
  std::vector<BinWeight> w_;
};

}  // namespace wetdem

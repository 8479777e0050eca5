#pragma once
// Profiles across the cell's height, per cycle (output.profiles; docs/dissipation.md
// "Fields"): the losses of each channel and the bridge ruptures, deposited where they
// happened (each pair's contact point), and the sampled packing fraction and mass-weighted
// velocity, coarse-grained over equal bins in y with a kernel whose weights for one
// deposit sum to one, so that each loss profile summed over the bins is its channel's
// total of the cycle (cycles.csv) to rounding. The bins span a y range fixed at the
// cycle's start: the extent of all disks (walls included), or the periodic box height.
// Reads state only; the accumulators are state between cycle boundaries (checkpointed).
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "contact/contact_table.hpp"
#include "contact/force_pass.hpp"
#include "diag/phase.hpp"
#include "neighbor/domain.hpp"
#include "neighbor/pair_list.hpp"
#include "state/particles.hpp"

namespace wetdem {

enum class ProfileKernel : std::int32_t { gaussian = 0, box = 1 };

/// The keys profiles.bins, profiles.kernel, profiles.width (in d̄: the Gaussian's σ,
/// truncated at 3σ, or the box's half width).
struct ProfileParams {
  std::int64_t bins = 24;
  ProfileKernel kernel = ProfileKernel::gaussian;
  double width = 0.5;
};

/// One row of profiles.csv: one bin of one cycle. Energies are the bin's share of the
/// cycle's channel total (sum over the bins: the total); divide by `area` for a density.
struct ProfileRow {
  std::int64_t cycle = 0;
  Phase phase = Phase::compress;
  std::int64_t bin = 0;
  double y_lo = 0, y_hi = 0, y = 0, area = 0;
  double e_damp_n = 0, e_damp_t = 0, e_slip = 0, e_bb = 0, n_ruptured = 0;
  double phi = 0, vx = 0, vy = 0, shear_rate = 0, sxy = 0, syy = 0;
  std::int64_t n_samples = 0;
};

class Profiles {
 public:
  explicit Profiles(const ProfileParams& p = {});
  /// A cycle begins: fix the bins from the particles and the domain now, clear the sums.
  void begin_cycle(const Particles& p, const Domain& dom);
  /// The losses of the last force pass, each pair's at its contact point (on the line of
  /// centres, halfway across the gap or overlap; minimum image), in pair order.
  void add_losses(const Particles& p, const PairList& pl, const Domain& dom, const PairRecord& rec);
  /// A sample: the system disks' areas, masses, momenta and their products at their
  /// centres, and each pair's virial ℓ ⊗ F at its contact point (`contacts`: the forces of
  /// the last pass, contact::contact_table; ℓ as in the pass's virial: r_i − r_j, or from
  /// the contact point to the system disk's centre for a wall pair).
  void add_sample(const Particles& p, const std::vector<contact::ContactRecord>& contacts);
  /// The rows of the cycle (one per bin).
  void end_cycle(std::int64_t cycle, Phase phase, std::vector<ProfileRow>& rows) const;

  /// The weights of a deposit at height y: (bin, weight) pairs, weights summing to one.
  /// A deposit outside a non-periodic range is placed at its nearest edge.
  void weights(double y, std::vector<std::pair<std::int32_t, double>>& out) const;

  // state (checkpointed)
  struct State {
    bool active = false;
    bool periodic = false;                              ///< the bins wrap (periodic y)
    double y0 = 0, ly = 0;                              ///< the bins' range [y0, y0 + ly)
    double lx = 0;                                      ///< the cell's width (the bins' area is lx × ly / bins)
    std::vector<double> e_dn, e_dt, e_sl, e_bb, n_rup;  ///< per bin
    std::vector<double> area, mass, mvx, mvy;           ///< per bin, summed over samples
    std::vector<double> mvxvy, mvyvy;                   ///< Σ w m vx vy, Σ w m vy² (kinetic stress)
    std::vector<double> vir_xy, vir_yy;                 ///< Σ w (ℓx Fy + ℓy Fx)/2, Σ w ℓy Fy
    std::int64_t n_samples = 0;
  };
  State& state() { return st_; }
  const State& state() const { return st_; }
  const ProfileParams& params() const { return par_; }

 private:
  /// The kernel's integral from −∞ to t (t relative to the deposit), truncated at its
  /// support; the Gaussian's from the table cdf_.
  double cdf(double t) const;
  static constexpr std::size_t kCdfPoints = 4096;
  /// The weights of the deposits in each of kSub sub-cells per bin (those at its centre,
  /// weights()), built for the bins of the cycle when first needed: a deposit is a look-up.
  static constexpr std::int64_t kSub = 64;
  const std::pair<std::int32_t, double>* lookup(double y, std::size_t& n);
  std::vector<std::size_t> tab_begin_;
  std::vector<std::pair<std::int32_t, double>> tab_;
  double tab_y0_ = 0, tab_ly_ = -1;
  bool tab_periodic_ = false;
  ProfileParams par_;
  std::vector<double> cdf_;
  State st_;
  mutable std::vector<std::pair<std::int32_t, double>> w_;  ///< scratch of weights()
};

}  // namespace wetdem

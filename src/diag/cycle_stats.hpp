#pragma once
// Per-cycle and per-α-bin statistics of a shear run (paper §III; docs/model.md §7):
// ledger increments summed step by step within a cycle (so α-bin sums equal cycle
// totals), stored energies at the cycle boundaries, and means of sampled pressures,
// counts and D²min. Rows are what cycles.csv and alpha_bins.csv contain.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "contact/step_totals.hpp"
#include "diag/energy.hpp"
#include "diag/phase.hpp"

namespace wetdem {

/// One sample of the pressures and counts.
struct Sample {
  double p1 = 0, p2 = 0, p_cf = 0, p_stress = 0, sxx = 0, sxy = 0, syy = 0, gap = 0;
  std::int64_t n_contacts = 0, n_bridges = 0;
};

struct CycleRow {
  std::int64_t cycle = 0;
  Phase phase = Phase::compress;
  std::int64_t start_step = 0, end_step = 0;
  double p1 = 0, p2 = 0, p_cf = 0, p_stress = 0, sxx = 0, sxy = 0, syy = 0, gap = 0;
  double e_w = 0, de_kin = 0, de_el = 0, de_cap = 0, de_grav = 0, e_bb = 0, e_bf = 0;
  double e_l_paper = 0, e_l_balance = 0, e_l_direct = 0, e_diss = 0, residual = 0;
  double e_damp_n = 0, e_damp_t = 0, e_slip = 0;
  double de_el_n = 0, de_el_t = 0, de_kin_rot = 0;
  std::int64_t n_formed = 0, n_ruptured = 0;
  double mean_bridges = 0, mean_contacts = 0, d2min_mean = 0;
  /// The paper's estimate of e_bb: E_c(S_max) of two disks of the mean diameter times the
  /// decreases of N_b between consecutive samples (the cycle's start and end included).
  double e_bb_count = 0;
  /// A sheared periodic box's observables (the run layer fills them; NaN otherwise).
  double strain = std::numeric_limits<double>::quiet_NaN(), shear_rate = std::numeric_limits<double>::quiet_NaN();
  double mu_eff = std::numeric_limits<double>::quiet_NaN(), inertial_number = std::numeric_limits<double>::quiet_NaN();
  double cohesion_number = std::numeric_limits<double>::quiet_NaN();
};

struct BinRow {
  std::int64_t cycle = 0;
  Phase phase = Phase::compress;
  std::string branch;  ///< "up", "down" or "all"
  std::int64_t bin = 0;
  double alpha_lo = 0, alpha_hi = 0;  ///< degrees
  double e_bb = 0, e_w = 0, e_l_direct = 0;
  std::int64_t n_ruptured = 0, n_formed = 0, steps = 0;
  double d2min_mean = 0, p_cf = 0;
  std::int64_t d2min_n = 0, n_samples = 0;
};

class CycleStats {
 public:
  /// `ec_ref`: E_c(S_max) of two disks of the mean diameter (0 dry), for e_bb_count.
  void configure(int nbins, double alpha_max_rad, double ec_ref = 0.0);
  void begin_cycle(std::int64_t cycle, Phase phase, std::int64_t step, const Stored& s);
  bool active() const { return st_.active; }
  void add_step(const StepTotals& t, double ew, double alpha, bool rising);
  void add_sample(const Sample& s, double alpha, bool rising);
  void add_d2min(double mean, double alpha, bool rising);
  /// Close the cycle; returns its row and fills `bins` (up, down, all per bin).
  CycleRow end_cycle(std::int64_t step, const Stored& s, std::vector<BinRow>& bins);

  struct Acc {
    double e_bb = 0, e_w = 0, e_l_direct = 0;
    std::int64_t n_ruptured = 0, n_formed = 0, steps = 0;
    double d2_sum = 0;
    std::int64_t d2_n = 0;
    double pcf_sum = 0;
    std::int64_t n_samples = 0;
  };
  // state (checkpointed)
  struct State {
    bool active = false;
    std::int64_t cycle = 0, start_step = 0;
    Phase phase = Phase::compress;
    Stored start;
    double e_w = 0, e_bb = 0, e_bf = 0, damp_n = 0, damp_t = 0, slip = 0;
    std::int64_t formed = 0, ruptured = 0;
    Sample sum;
    double nc_sum = 0, nb_sum = 0;
    std::int64_t n_samples = 0;
    double d2_sum = 0;
    std::int64_t d2_n = 0;
    std::int64_t nb_last = 0;   ///< N_b at the last sample (at the cycle's start: its bridges)
    std::int64_t nb_drops = 0;  ///< Σ max(0, decrease of N_b) between consecutive samples
  };
  State& state() { return st_; }
  const State& state() const { return st_; }
  std::vector<Acc>& bins() { return bins_; }
  const std::vector<Acc>& bins() const { return bins_; }
  int bin_of(double alpha) const;

 private:
  int nbins_ = 9;
  double alpha_m_ = 0;
  double ec_ref_ = 0;
  State st_;
  std::vector<Acc> bins_;  ///< [branch * nbins + bin], branch 0 = up, 1 = down
};

}  // namespace wetdem

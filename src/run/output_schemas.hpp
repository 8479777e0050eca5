#pragma once
// The columns of timeseries.csv, cycles.csv, alpha_bins.csv, final_state.csv and events.csv, one
// table per file (see schema.hpp). Names, order and number formatting are a contract
// (docs/outputs.md): tests and the plot scripts rely on them.
#include <cstddef>
#include <string>

#include "diag/bridge_events.hpp"
#include "diag/cycle_stats.hpp"
#include "diag/dissipation.hpp"
#include "diag/energy.hpp"
#include "diag/phase.hpp"
#include "diag/profiles.hpp"
#include "io/files.hpp"
#include "run/schema.hpp"
#include "scenario/shear_protocol.hpp"
#include "state/particles.hpp"

namespace wetdem {
class Simulation;
struct ShearBoxState;
}  // namespace wetdem

namespace wetdem::run {

/// What one timeseries.csv row is computed from.
struct TimeseriesRow {
  const Simulation& sim;
  const Sample& sample;
  Stored stored;                   ///< stored energies now
  double e_l_balance = 0;          ///< e_w + e_bf − Δ(stored) − e_bb
  const WallState* top = nullptr;  ///< null without walls (the columns are nan)
  const WallState* bottom = nullptr;
  TimeseriesRow(const Simulation& s, const Sample& smp);
};

/// One particle of final_state.csv: slot k of p (`shares`: output.dissipation, the
/// particles' shares as LossShares::share_now gives them, else null).
struct ParticleRow {
  const Particles* p = nullptr;
  std::size_t k = 0;
  const std::vector<double>* shares = nullptr;
};

/// What a run has that some columns need (Column::needs): its files have only the
/// columns of its capabilities, none that is NaN by construction.
enum Capability : unsigned {
  kWalls = 1u << 0,        ///< walls (p1, p2, p_cf, gap, the wall columns)
  kShearBox = 1u << 1,     ///< a sheared periodic box (strain, shear_rate, mu_eff, ...)
  kStressArea = 1u << 2,   ///< an area for the stress tensor (p_stress, sxx, sxy, syy)
  kDrivenWork = 1u << 3,   ///< the work of the driven particles is measured (driven_work)
  kD2min = 1u << 4,        ///< D²min, measured in open coordinates only (cycles.csv d2min_mean)
  kDissipation = 1u << 5,  ///< output.dissipation: the losses' shares (final_state.csv d_damp_n ...)
  kAllCapabilities = kWalls | kShearBox | kStressArea | kDrivenWork | kD2min | kDissipation,
};
/// The capabilities of the run's scenario (fixed for the run: its state does not change them).
unsigned capabilities(const Simulation& sim);
/// A cycle's Lees–Edwards observables (cycles.csv strain ... cohesion_number) from its
/// means and the box at the cycle's end.
void add_box_observables(CycleRow& r, const ShearBoxState& b);

/// Every column a file can have; a run writes timeseries_schema().subset(capabilities(sim)).
const Schema<TimeseriesRow>& timeseries_schema();
const Schema<CycleRow>& cycles_schema();
const Schema<BinRow>& alpha_bins_schema();
const Schema<ProfileRow>& profiles_schema();             ///< profiles.csv (output.profiles)
const Schema<ProfileAlphaRow>& profiles_alpha_schema();  ///< profiles_alpha.csv (profiles.alpha)
const Schema<ParticleRow>& final_state_schema();
/// events.csv (output.events): one row per bridge formation and rupture.
const Schema<BridgeEvent>& events_schema();

/// final_state.csv: every particle, rows sorted by id; with the losses' shares when
/// `shares` is given (output.dissipation). Into a sink (an io::AtomicFile's; the rows
/// formatted on `threads` threads), or whole.
void final_state_csv(io::Sink& out, const Particles& p, const std::vector<double>* shares = nullptr, int threads = 1);
std::string final_state_csv(const Particles& p, const std::vector<double>* shares = nullptr);

/// The column tables of docs/outputs.md, each between its marker comments
/// (`<!-- BEGIN GENERATED COLUMNS: FILE -->` ... `<!-- END GENERATED COLUMNS: FILE -->`);
/// scripts/gen_outputs_doc.sh splices them into the document.
std::string outputs_markdown();

}  // namespace wetdem::run

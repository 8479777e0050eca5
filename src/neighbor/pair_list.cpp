#include "neighbor/pair_list.hpp"

#include "core/parallel.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <numeric>
#include <tuple>

#include <fmt/format.h>

#include "core/error.hpp"

namespace wetdem {

std::array<std::vector<double>*, 3> own_loss_arrays(PairList& pl) {
  return {&pl.own_damp_n, &pl.own_damp_t, &pl.own_slip};
}
std::array<const std::vector<double>*, 3> own_loss_arrays(const PairList& pl) {
  return {&pl.own_damp_n, &pl.own_damp_t, &pl.own_slip};
}

void PairList::clear() {
  for (auto* v : {&i, &j}) v->clear();
  for (auto* v : {&dsum_half, &m_red, &cap_d, &cap_f0, &cap_k, &s_max, &ec_smax, &xi, &fdn, &fdt}) v->clear();
  flags.clear();
  for (auto* v : {&own_damp_n, &own_damp_t, &own_slip}) v->clear();
  block_pair_begin.clear();
  spill_slot.clear();
  spill_order.clear();
  spill_target.clear();
  spill_pair.clear();
  spill_block_begin.clear();
  n_spill = 0;
}

namespace {

// branch-free and restrict-qualified so the loop vectorises
std::size_t count_far_rows(const double* __restrict x, const double* __restrict y, const double* __restrict rx,
                           const double* __restrict ry, double lim, std::size_t lo, std::size_t hi) {
  std::size_t far = 0;
#pragma omp simd reduction(+ : far)
  for (std::size_t k = lo; k < hi; ++k) {
    const double dx = x[k] - rx[k], dy = y[k] - ry[k];
    far += !(dx * dx + dy * dy <= lim) ? 1 : 0;
  }
  return far;
}

}  // namespace

std::size_t count_far(const double* x, const double* y, const DriftCheck& c, std::size_t lo, std::size_t hi) {
  return count_far_rows(x, y, c.rx, c.ry, c.lim, lo, hi);
}

DriftCheck NeighborBuilder::drift_check(std::size_t n, const Domain* dom) const {
  DriftCheck c;
  if (ref_x_.size() != n) return c;
  // a pair across a Lees–Edwards boundary also moves by the images' travel: the two
  // particles together may move skin minus that
  const double room = dom && dom->lees_edwards ? 0.5 * (skin_ - (dom->le_travel - travel_)) : 0.5 * skin_;
  if (room <= 0.0) return c;
  c.rx = ref_x_.data();
  c.ry = ref_y_.data();
  c.lim = room * room;
  c.always = false;
  return c;
}

bool NeighborBuilder::needs_rebuild(const Particles& p, const Domain* dom) const {
  const DriftCheck c = drift_check(p.size(), dom);
  return c.always || count_far(p.x.data(), p.y.data(), c, 0, p.size()) != 0;
}

void build_blocks(PairList& pl, std::size_t n_particles) {
  const std::size_t nb = par::n_blocks(n_particles);
  pl.block_rows = static_cast<std::int32_t>(par::block_rows(n_particles));
  const std::int32_t B = pl.block_rows;
  pl.block_pair_begin.assign(nb + 1, 0);
  const std::size_t np = pl.size();
  // pairs are sorted by i: block b owns pairs with i in [b B, (b+1) B)
  std::size_t p = 0;
  for (std::size_t b = 0; b < nb; ++b) {
    pl.block_pair_begin[b] = static_cast<std::int32_t>(p);
    const std::int64_t hi = static_cast<std::int64_t>(b + 1) * B;
    while (p < np && pl.i[p] < hi) ++p;
  }
  pl.block_pair_begin[nb] = static_cast<std::int32_t>(np);
  pl.spill_slot.assign(np, -1);
  pl.spill_target.clear();
  pl.spill_pair.clear();
  std::int32_t ns = 0;
  for (std::size_t q = 0; q < np; ++q) {
    if (pl.i[q] / B != pl.j[q] / B) {
      pl.spill_slot[q] = ns++;
      pl.spill_target.push_back(pl.j[q]);
      pl.spill_pair.push_back(static_cast<std::int32_t>(q));
    }
  }
  pl.n_spill = ns;
  pl.spill_order.resize(static_cast<std::size_t>(ns));
  std::iota(pl.spill_order.begin(), pl.spill_order.end(), 0);
  std::stable_sort(pl.spill_order.begin(), pl.spill_order.end(),
                   [&](std::int32_t a, std::int32_t b) { return pl.spill_target[a] < pl.spill_target[b]; });
  pl.spill_block_begin.assign(nb + 1, 0);
  std::size_t s = 0;
  for (std::size_t b = 0; b < nb; ++b) {
    pl.spill_block_begin[b] = static_cast<std::int32_t>(s);
    const std::int64_t hi = static_cast<std::int64_t>(b + 1) * B;
    while (s < pl.spill_order.size() && pl.spill_target[pl.spill_order[s]] < hi) ++s;
  }
  pl.spill_block_begin[nb] = ns;
}

namespace {

struct OldState {
  std::int64_t key;
  double xi, fdn, fdt;
  std::uint8_t flags;
};
/// PairList::own_* of a touching or bridged pair (only when own_losses: off, the rebuild
/// does nothing more)
struct OldOwn {
  std::int64_t key;
  double own[3];
};

inline std::int64_t pair_key(std::int32_t a, std::int32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::int64_t>(a) << 32) | static_cast<std::uint32_t>(b);
}

// 1. the history of touching / bridged pairs, keyed by the particles' stable ids
std::vector<OldState> remember_history(const Particles& p, const PairList& pl) {
  std::vector<OldState> carried;
  for (std::size_t q = 0; q < pl.size(); ++q) {
    const std::uint8_t f = pl.flags[q];
    if (!(f & (pairflag::contact | pairflag::bridge))) continue;
    carried.push_back({pair_key(p.id[pl.i[q]], p.id[pl.j[q]]), pl.xi[q], pl.fdn[q], pl.fdt[q],
                       static_cast<std::uint8_t>(f & (pairflag::contact | pairflag::bridge))});
  }
  return carried;
}

// 1b. their own losses (PairList::own_losses), keyed alike
std::vector<OldOwn> remember_own(const Particles& p, const PairList& pl) {
  std::vector<OldOwn> carried;
  if (!pl.own_losses) return carried;
  for (std::size_t q = 0; q < pl.size(); ++q)
    if (pl.flags[q] & (pairflag::contact | pairflag::bridge))
      carried.push_back({pair_key(p.id[pl.i[q]], p.id[pl.j[q]]), {pl.own_damp_n[q], pl.own_damp_t[q], pl.own_slip[q]}});
  return carried;
}

// 3. the cell grid over the particles (cells at least `cell` wide; the box when periodic)
struct CellGrid {
  double x0 = 0, y0 = 0, cwx = 1, cwy = 1;
  std::int64_t ncx = 1, ncy = 1;
  std::int64_t cell_of(double x, double y) const {
    const std::int64_t cx = std::clamp<std::int64_t>(static_cast<std::int64_t>((x - x0) / cwx), 0, ncx - 1);
    const std::int64_t cy = std::clamp<std::int64_t>(static_cast<std::int64_t>((y - y0) / cwy), 0, ncy - 1);
    return cy * ncx + cx;
  }
};

[[noreturn]] void escaped(double xmin, double xmax, double ymin, double ymax) {
  throw RuntimeError(
      fmt::format("neighbour build: particles spread over [{:.4g}, {:.4g}] x [{:.4g}, {:.4g}], "
                  "far larger than the pack: a particle has escaped (see the health checks)",
                  xmin, xmax, ymin, ymax));
}

CellGrid make_grid(const Particles& p, const Domain& dom, double extra) {
  const std::size_t n = p.size();
  double dmax = 0.0;
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  for (std::size_t k = 0; k < n; ++k) {
    dmax = std::max(dmax, p.d[k]);
    xmin = std::min(xmin, p.x[k]);
    xmax = std::max(xmax, p.x[k]);
    ymin = std::min(ymin, p.y[k]);
    ymax = std::max(ymax, p.y[k]);
  }
  // std::min/max skip NaN: test every position (a NaN would otherwise pass unnoticed)
  for (std::size_t k = 0; k < n; ++k)
    if (!std::isfinite(p.x[k]) || !std::isfinite(p.y[k]))
      throw RuntimeError(
          fmt::format("neighbour build: particle id {} has a non-finite position ({}, {}): the "
                      "integration blew up; reduce time.dt",
                      p.id[k], p.x[k], p.y[k]));
  const double cell = dmax + extra;  // ≥ the largest list cutoff (di+dj)/2 + reach + skin
  CellGrid g;
  g.x0 = xmin;
  g.y0 = ymin;
  double lx = xmax - xmin, ly = ymax - ymin;
  if (dom.periodic_x) {
    g.x0 = dom.xlo;
    lx = dom.lx();
  }
  if (dom.periodic_y) {
    g.y0 = dom.ylo;
    ly = dom.ly();
  }
  // bound the extent before any cast to an integer (a runaway particle could be at 1e300)
  const double cells_x = std::floor(lx / cell), cells_y = std::floor(ly / cell);
  if (!(cells_x * cells_y <= 64.0 * static_cast<double>(n) + 1e6)) escaped(xmin, xmax, ymin, ymax);
  g.ncx = std::max<std::int64_t>(1, static_cast<std::int64_t>(cells_x));
  g.ncy = std::max<std::int64_t>(1, static_cast<std::int64_t>(cells_y));
  if (static_cast<double>(g.ncx) * static_cast<double>(g.ncy) > 64.0 * static_cast<double>(n) + 1e6)
    escaped(xmin, xmax, ymin, ymax);
  g.cwx = (dom.periodic_x ? lx / static_cast<double>(g.ncx) : std::max(lx / static_cast<double>(g.ncx), cell));
  g.cwy = (dom.periodic_y ? ly / static_cast<double>(g.ncy) : std::max(ly / static_cast<double>(g.ncy), cell));
  return g;
}

// 5. + 6. counting sort of all particles into cells, then the rows: for each system
//    particle i, the j > i within (di+dj)/2 + reach + skin, sorted by j. The rows are
//    independent: with several threads each lists a contiguous range of them into lists
//    of its own, joined in row order afterwards (the same list as one thread's).
struct Cells {
  std::vector<std::int32_t> start, items;  ///< the particles of cell c: items[start[c] .. start[c + 1])
};

Cells sort_into_cells(const CellGrid& g, const std::vector<std::int64_t>& cell_id) {
  const std::size_t n = cell_id.size(), ncell = static_cast<std::size_t>(g.ncx * g.ncy);
  Cells c;
  c.start.assign(ncell + 1, 0);
  c.items.resize(n);
  for (std::size_t k = 0; k < n; ++k) ++c.start[static_cast<std::size_t>(cell_id[k]) + 1];
  for (std::size_t k = 0; k < ncell; ++k) c.start[k + 1] += c.start[k];
  std::vector<std::int32_t> fill(c.start.begin(), c.start.end() - 1);
  for (std::size_t k = 0; k < n; ++k)
    c.items[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_id[k])]++)] = static_cast<std::int32_t>(k);
  return c;
}

/// The rows of system particles [lo, hi), appended to (li, lj).
void list_row_range(const Particles& p, const Domain& dom, const CellGrid& g, const Cells& cells,
                    const std::vector<std::int64_t>& cell_id, double extra, std::size_t lo, std::size_t hi,
                    std::vector<std::int32_t>& li, std::vector<std::int32_t>& lj) {
  std::vector<std::int32_t> row;
  for (std::size_t ii = lo; ii < hi; ++ii) {
    const std::int32_t i = static_cast<std::int32_t>(ii);
    row.clear();
    const std::int64_t c = cell_id[ii];
    const std::int64_t cx = c % g.ncx, cy = c / g.ncx;
    for (std::int64_t oy = -1; oy <= 1; ++oy) {
      std::int64_t yy = cy + oy;
      bool across = false;
      if (yy < 0 || yy >= g.ncy) {
        if (!dom.periodic_y) continue;
        yy = (yy + g.ncy) % g.ncy;
        across = true;
      }
      // across a Lees–Edwards boundary the images are shifted: the whole row of cells
      const bool whole_row = across && dom.lees_edwards && g.ncx > 3;
      for (std::int64_t ox = whole_row ? -cx : -1; ox <= (whole_row ? g.ncx - 1 - cx : 1); ++ox) {
        std::int64_t xx = cx + ox;
        if (xx < 0 || xx >= g.ncx) {
          if (!dom.periodic_x) continue;
          xx = (xx + g.ncx) % g.ncx;
        }
        const std::size_t cc = static_cast<std::size_t>(yy * g.ncx + xx);
        for (std::int32_t q = cells.start[cc]; q < cells.start[cc + 1]; ++q) {
          const std::int32_t jj = cells.items[static_cast<std::size_t>(q)];
          if (jj <= i) continue;
          double dx = p.x[ii] - p.x[jj], dy = p.y[ii] - p.y[jj];
          dom.min_image(dx, dy);
          const double cut = 0.5 * (p.d[ii] + p.d[jj]) + extra;
          if (dx * dx + dy * dy < cut * cut) row.push_back(jj);
        }
      }
    }
    std::sort(row.begin(), row.end());
    row.erase(std::unique(row.begin(), row.end()), row.end());
    for (std::int32_t jj : row) {
      li.push_back(i);
      lj.push_back(jj);
    }
  }
}

/// The rows below which one thread lists them all (the threads' start costs more).
constexpr std::size_t kParallelRows = 4096;

void list_rows(const Particles& p, const Domain& dom, const CellGrid& g, const std::vector<std::int64_t>& cell_id,
               double extra, int threads, PairList& nl) {
  const std::size_t ns = p.n_system;
  const Cells cells = sort_into_cells(g, cell_id);
  const int nt = threads > 1 && ns >= kParallelRows ? threads : 1;
  if (nt == 1) {
    nl.i.reserve(ns * 4);
    nl.j.reserve(ns * 4);
    list_row_range(p, dom, g, cells, cell_id, extra, 0, ns, nl.i, nl.j);
    return;
  }
  std::vector<std::vector<std::int32_t>> li(static_cast<std::size_t>(nt)), lj(li.size());
#pragma omp parallel for num_threads(nt) schedule(static, 1)
  for (int t = 0; t < nt; ++t) {
    const std::size_t lo = ns * static_cast<std::size_t>(t) / static_cast<std::size_t>(nt);
    const std::size_t hi = ns * static_cast<std::size_t>(t + 1) / static_cast<std::size_t>(nt);
    auto& ti = li[static_cast<std::size_t>(t)];
    auto& tj = lj[static_cast<std::size_t>(t)];
    ti.reserve((hi - lo) * 4);
    tj.reserve((hi - lo) * 4);
    list_row_range(p, dom, g, cells, cell_id, extra, lo, hi, ti, tj);
  }
  std::size_t np = 0;
  for (const auto& v : li) np += v.size();
  nl.i.reserve(np);
  nl.j.reserve(np);
  for (std::size_t t = 0; t < li.size(); ++t) {
    nl.i.insert(nl.i.end(), li[t].begin(), li[t].end());
    nl.j.insert(nl.j.end(), lj[t].begin(), lj[t].end());
  }
}

// 7. per-pair constants of geometry and inertia, zero history (the capillary constants
//    are the contact layer's: contact::setup_bridges)
void set_pair_constants(const Particles& p, PairList& nl) {
  const std::size_t np = nl.i.size();
  nl.dsum_half.resize(np);
  nl.m_red.resize(np);
  for (auto* v : {&nl.cap_d, &nl.cap_f0, &nl.cap_k, &nl.s_max, &nl.ec_smax, &nl.xi, &nl.fdn, &nl.fdt})
    v->assign(np, 0.0);
  nl.flags.assign(np, 0);
  if (nl.own_losses)
    for (auto* v : own_loss_arrays(nl)) v->assign(np, 0.0);
  for (std::size_t q = 0; q < np; ++q) {
    const std::int32_t a = nl.i[q], b = nl.j[q];
    nl.dsum_half[q] = 0.5 * (p.d[a] + p.d[b]);
    nl.m_red[q] = p.m[a] * p.m[b] / (p.m[a] + p.m[b]);
    if (p.group[b] != Group::system) nl.flags[q] = pairflag::wall;
  }
}

/// The keys of `carried` from particle ids to the new indices, sorted.
template <class Old>
void keys_to_indices(const Particles& p, std::vector<Old>& carried) {
  const std::size_t n = p.size();
  std::int32_t maxid = 0;
  for (std::size_t k = 0; k < n; ++k) maxid = std::max(maxid, p.id[k]);
  std::vector<std::int32_t> index_of_id(static_cast<std::size_t>(maxid) + 1, -1);
  for (std::size_t k = 0; k < n; ++k) index_of_id[static_cast<std::size_t>(p.id[k])] = static_cast<std::int32_t>(k);
  for (auto& c : carried) {
    const auto ida = static_cast<std::int32_t>(c.key >> 32);
    const auto idb = static_cast<std::int32_t>(c.key & 0xffffffff);
    c.key = pair_key(index_of_id[static_cast<std::size_t>(ida)], index_of_id[static_cast<std::size_t>(idb)]);
  }
  std::sort(carried.begin(), carried.end(), [](const Old& a, const Old& b) { return a.key < b.key; });
}

// 8. carry the history: ids -> new indices, then merge with the (sorted) new list
void carry_history(const Particles& p, std::vector<OldState>& carried, PairList& nl) {
  if (carried.empty()) return;
  const std::size_t np = nl.size();
  keys_to_indices(p, carried);
  std::size_t q = 0, lost = 0;
  for (const auto& c : carried) {
    while (q < np && pair_key(nl.i[q], nl.j[q]) < c.key) ++q;
    if (q < np && pair_key(nl.i[q], nl.j[q]) == c.key) {
      nl.xi[q] = c.xi;
      nl.fdn[q] = c.fdn;
      nl.fdt[q] = c.fdt;
      nl.flags[q] |= c.flags;
    } else {
      ++lost;
    }
  }
  if (lost)
    throw RuntimeError("neighbour rebuild lost the history of " + std::to_string(lost) +
                       " touching or bridged pair(s): a particle moved more than the skin in one step "
                       "(reduce time.dt or raise neighbor.skin)");
}

// 8b. and their own losses (a pair not found was counted as lost by carry_history)
void carry_own(const Particles& p, std::vector<OldOwn>& carried, PairList& nl) {
  if (carried.empty()) return;
  const std::size_t np = nl.size();
  keys_to_indices(p, carried);
  std::size_t q = 0;
  for (const auto& c : carried) {
    while (q < np && pair_key(nl.i[q], nl.j[q]) < c.key) ++q;
    if (q < np && pair_key(nl.i[q], nl.j[q]) == c.key) {
      nl.own_damp_n[q] = c.own[0];
      nl.own_damp_t[q] = c.own[1];
      nl.own_slip[q] = c.own[2];
    }
  }
}

}  // namespace

// 4. spatial sort of system particles by cell (stable): neighbours in memory are
//    neighbours in space, and blocks of rows are compact bands of the domain.
void NeighborBuilder::sort_by_cell(Particles& p, std::vector<std::int64_t>& cell_id, std::vector<std::int32_t>& perm) {
  const std::size_t n = p.size(), ns = p.n_system;
  if (!sort_ || ns <= 1) return;
  std::vector<std::int32_t> order(ns);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](std::int32_t a, std::int32_t b) { return cell_id[a] < cell_id[b]; });
  bool identity = true;
  for (std::size_t k = 0; k < ns; ++k) identity &= (order[k] == static_cast<std::int32_t>(k));
  if (identity) return;
  perm.resize(n);
  for (std::size_t k = 0; k < ns; ++k) perm[k] = order[k];
  for (std::size_t k = ns; k < n; ++k) perm[k] = static_cast<std::int32_t>(k);
  p.permute(perm);
  std::vector<std::int64_t> c2(n);
  for (std::size_t k = 0; k < n; ++k) c2[k] = cell_id[perm[k]];
  cell_id.swap(c2);
  ++stats_.sorts;
}

void NeighborBuilder::build(Particles& p, const Domain& dom, double reach, PairList& pl,
                            std::vector<std::int32_t>& perm, int threads) {
  const std::size_t n = p.size();
  perm.clear();
  std::vector<OldState> carried = remember_history(p, pl);
  std::vector<OldOwn> carried_own = remember_own(p, pl);
  // 2. wrap periodic coordinates
  if (dom.periodic()) {
    for (std::size_t k = 0; k < n; ++k) {
      p.x[k] = dom.wrap_x(p.x[k]);
      p.y[k] = dom.wrap_y(p.y[k]);
    }
  }
  if (n == 0) {
    pl.clear();
    build_blocks(pl, 0);
    return;
  }
  const double extra = reach + skin_;
  const CellGrid grid = make_grid(p, dom, extra);
  std::vector<std::int64_t> cell_id(n);
  for (std::size_t k = 0; k < n; ++k) cell_id[k] = grid.cell_of(p.x[k], p.y[k]);
  sort_by_cell(p, cell_id, perm);
  PairList nl;
  nl.own_losses = pl.own_losses;
  list_rows(p, dom, grid, cell_id, extra, threads, nl);
  set_pair_constants(p, nl);
  carry_history(p, carried, nl);
  carry_own(p, carried_own, nl);
  build_blocks(nl, n);
  pl = std::move(nl);
  ref_x_ = p.x;
  ref_y_ = p.y;
  travel_ = dom.le_travel;
  ++stats_.builds;
}

}  // namespace wetdem

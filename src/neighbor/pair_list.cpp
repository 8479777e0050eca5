#include "neighbor/pair_list.hpp"

#include "core/buffers.hpp"
#include "core/parallel.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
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

using buf::resize_for_overwrite;  // the arrays a build leaves are reused by the next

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

namespace {

/// Each range's own vector, on cache lines of its own (par::Padded).
template <class T>
using Parts = std::vector<par::Padded<std::vector<T>>>;

/// Into `out`, the items f(lo, hi, part) appends for the ranges [lo, hi) of [0, n), joined
/// in range order: the same vector whatever the number of threads. `parts`: the ranges' own
/// vectors, kept with their capacity for the next call, as `out` is.
template <class T, class F>
void gather(std::size_t n, int threads, std::vector<T>& out, Parts<T>& parts, F&& f) {
  out.clear();
  const int nt = par::range_count(n, threads);
  if (nt == 1) {
    if (n > 0) f(std::size_t{0}, n, out);
    return;
  }
  const auto unt = static_cast<std::size_t>(nt);
  if (parts.size() < unt) parts.resize(unt);
  for (std::size_t t = 0; t < unt; ++t) parts[t].value.clear();
  par::for_ranges(n, threads,
                  [&](std::size_t lo, std::size_t hi, int t) { f(lo, hi, parts[static_cast<std::size_t>(t)].value); });
  std::size_t total = 0;
  for (std::size_t t = 0; t < unt; ++t) total += parts[t].value.size();
  buf::reserve_with_room(out, total);
  for (std::size_t t = 0; t < unt; ++t) out.insert(out.end(), parts[t].value.begin(), parts[t].value.end());
}

}  // namespace

void build_blocks(PairList& pl, std::size_t n_particles, int threads) {
  const std::size_t nb = par::n_blocks(n_particles);
  pl.block_rows = static_cast<std::int32_t>(par::block_rows(n_particles));
  const std::int32_t B = pl.block_rows;
  const std::size_t np = pl.size();
  // pairs are sorted by i: block b owns pairs with i in [b B, (b+1) B)
  pl.block_pair_begin.assign(nb + 1, 0);
  for (std::size_t b = 0; b < nb; ++b) {
    const std::int64_t first_row = static_cast<std::int64_t>(b) * B;
    const auto at = std::partition_point(pl.i.begin(), pl.i.end(), [&](std::int32_t i) { return i < first_row; });
    pl.block_pair_begin[b] = static_cast<std::int32_t>(at - pl.i.begin());
  }
  pl.block_pair_begin[nb] = static_cast<std::int32_t>(np);
  // the pairs whose j is in another block than i get spill slots, numbered in pair order
  const auto crosses = [&](std::size_t q) { return pl.i[q] / B != pl.j[q] / B; };
  const int nt = par::range_count(np, threads);
  std::vector<std::int32_t> first_slot(static_cast<std::size_t>(nt) + 1, 0);
  par::for_ranges(np, threads, [&](std::size_t lo, std::size_t hi, int t) {
    std::int32_t c = 0;
    for (std::size_t q = lo; q < hi; ++q) c += crosses(q) ? 1 : 0;
    first_slot[static_cast<std::size_t>(t) + 1] = c;
  });
  for (std::size_t t = 0; t < static_cast<std::size_t>(nt); ++t) first_slot[t + 1] += first_slot[t];
  const std::int32_t ns = first_slot.back();
  resize_for_overwrite(pl.spill_slot, np);
  resize_for_overwrite(pl.spill_target, static_cast<std::size_t>(ns));
  resize_for_overwrite(pl.spill_pair, static_cast<std::size_t>(ns));
  par::for_ranges(np, threads, [&](std::size_t lo, std::size_t hi, int t) {
    std::int32_t slot = first_slot[static_cast<std::size_t>(t)];
    for (std::size_t q = lo; q < hi; ++q) {
      if (!crosses(q)) {
        pl.spill_slot[q] = -1;
        continue;
      }
      pl.spill_slot[q] = slot;
      pl.spill_target[static_cast<std::size_t>(slot)] = pl.j[q];
      pl.spill_pair[static_cast<std::size_t>(slot)] = static_cast<std::int32_t>(q);
      ++slot;
    }
  });
  pl.n_spill = ns;
  // the slots by (target particle, slot): a counting sort over the targets
  std::vector<std::int32_t> start(n_particles + 1, 0);
  for (std::int32_t s = 0; s < ns; ++s)
    ++start[static_cast<std::size_t>(pl.spill_target[static_cast<std::size_t>(s)]) + 1];
  for (std::size_t k = 0; k < n_particles; ++k) start[k + 1] += start[k];
  pl.spill_block_begin.assign(nb + 1, 0);
  for (std::size_t b = 0; b < nb; ++b)
    pl.spill_block_begin[b] = start[std::min(b * static_cast<std::size_t>(B), n_particles)];
  pl.spill_block_begin[nb] = ns;
  resize_for_overwrite(pl.spill_order, static_cast<std::size_t>(ns));
  for (std::int32_t s = 0; s < ns; ++s)
    pl.spill_order[static_cast<std::size_t>(
        start[static_cast<std::size_t>(pl.spill_target[static_cast<std::size_t>(s)])]++)] = s;
}

namespace {

struct OldState {
  std::int32_t id_a, id_b;  ///< the particles' stable ids
  double xi, fdn, fdt;
  std::uint8_t flags;
};
/// PairList::own_* of a touching or bridged pair (only when own_losses: off, the rebuild
/// does nothing more)
struct OldOwn {
  std::int32_t id_a, id_b;
  double own[3];
};

constexpr std::uint8_t kCarried = pairflag::contact | pairflag::bridge;

// 1. the history of touching / bridged pairs, by the particles' stable ids
void remember_history(const Particles& p, const PairList& pl, int threads, std::vector<OldState>& carried,
                      Parts<OldState>& parts) {
  gather(pl.size(), threads, carried, parts, [&](std::size_t lo, std::size_t hi, std::vector<OldState>& out) {
    for (std::size_t q = lo; q < hi; ++q) {
      const std::uint8_t f = pl.flags[q];
      if (!(f & kCarried)) continue;
      out.push_back(
          {p.id[pl.i[q]], p.id[pl.j[q]], pl.xi[q], pl.fdn[q], pl.fdt[q], static_cast<std::uint8_t>(f & kCarried)});
    }
  });
}

// 1b. their own losses (PairList::own_losses), alike
void remember_own(const Particles& p, const PairList& pl, int threads, std::vector<OldOwn>& carried,
                  Parts<OldOwn>& parts) {
  if (!pl.own_losses) {
    carried.clear();
    return;
  }
  gather(pl.size(), threads, carried, parts, [&](std::size_t lo, std::size_t hi, std::vector<OldOwn>& out) {
    for (std::size_t q = lo; q < hi; ++q)
      if (pl.flags[q] & kCarried)
        out.push_back({p.id[pl.i[q]], p.id[pl.j[q]], {pl.own_damp_n[q], pl.own_damp_t[q], pl.own_slip[q]}});
  });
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
  std::size_t cells() const { return static_cast<std::size_t>(ncx * ncy); }
};

[[noreturn]] void escaped(double xmin, double xmax, double ymin, double ymax) {
  throw RuntimeError(
      fmt::format("neighbour build: particles spread over [{:.4g}, {:.4g}] x [{:.4g}, {:.4g}], "
                  "far larger than the pack: a particle has escaped (see the health checks)",
                  xmin, xmax, ymin, ymax));
}

/// The particles' extent and largest diameter (min and max are exact in any order, so the
/// ranges' results combine to the one-thread result).
struct Extent {
  double dmax = 0.0;
  double xmin = std::numeric_limits<double>::infinity(), xmax = -xmin, ymin = xmin, ymax = -xmin;
  bool finite = true;
  void add(const Extent& o) {
    dmax = std::max(dmax, o.dmax);
    xmin = std::min(xmin, o.xmin);
    xmax = std::max(xmax, o.xmax);
    ymin = std::min(ymin, o.ymin);
    ymax = std::max(ymax, o.ymax);
    finite = finite && o.finite;
  }
};

Extent extent_of(const Particles& p, int threads) {
  const std::size_t n = p.size();
  std::vector<Extent> part(static_cast<std::size_t>(par::range_count(n, threads)));
  par::for_ranges(n, threads, [&](std::size_t lo, std::size_t hi, int t) {
    Extent e;
    for (std::size_t k = lo; k < hi; ++k) {
      e.dmax = std::max(e.dmax, p.d[k]);
      e.xmin = std::min(e.xmin, p.x[k]);
      e.xmax = std::max(e.xmax, p.x[k]);
      e.ymin = std::min(e.ymin, p.y[k]);
      e.ymax = std::max(e.ymax, p.y[k]);
      // std::min/max skip NaN: test every position (a NaN would otherwise pass unnoticed)
      e.finite = e.finite && std::isfinite(p.x[k]) && std::isfinite(p.y[k]);
    }
    part[static_cast<std::size_t>(t)] = e;
  });
  Extent all;
  for (const auto& e : part) all.add(e);
  if (!all.finite)
    for (std::size_t k = 0; k < n; ++k)
      if (!std::isfinite(p.x[k]) || !std::isfinite(p.y[k]))
        throw RuntimeError(
            fmt::format("neighbour build: particle id {} has a non-finite position ({}, {}): the "
                        "integration blew up; reduce time.dt",
                        p.id[k], p.x[k], p.y[k]));
  return all;
}

CellGrid make_grid(const Extent& e, std::size_t n, const Domain& dom, double extra) {
  const double cell = e.dmax + extra;  // ≥ the largest list cutoff (di+dj)/2 + reach + skin
  CellGrid g;
  g.x0 = e.xmin;
  g.y0 = e.ymin;
  double lx = e.xmax - e.xmin, ly = e.ymax - e.ymin;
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
  if (!(cells_x * cells_y <= 64.0 * static_cast<double>(n) + 1e6)) escaped(e.xmin, e.xmax, e.ymin, e.ymax);
  g.ncx = std::max<std::int64_t>(1, static_cast<std::int64_t>(cells_x));
  g.ncy = std::max<std::int64_t>(1, static_cast<std::int64_t>(cells_y));
  if (static_cast<double>(g.ncx) * static_cast<double>(g.ncy) > 64.0 * static_cast<double>(n) + 1e6)
    escaped(e.xmin, e.xmax, e.ymin, e.ymax);
  g.cwx = (dom.periodic_x ? lx / static_cast<double>(g.ncx) : std::max(lx / static_cast<double>(g.ncx), cell));
  g.cwy = (dom.periodic_y ? ly / static_cast<double>(g.ncy) : std::max(ly / static_cast<double>(g.ncy), cell));
  return g;
}

/// The particles [0, n) by cell, each cell's in index order (a counting sort: what a stable
/// sort by cell gives): the particles of cell c are items[start[c] .. start[c + 1]).
struct Cells {
  std::vector<std::int32_t> start, items;
};

/// `fill`: scratch of ncell items.
void sort_into_cells(std::size_t ncell, const std::vector<std::int64_t>& cell_id, std::size_t n, Cells& c,
                     std::vector<std::int32_t>& fill) {
  c.start.assign(ncell + 1, 0);
  c.items.resize(n);
  for (std::size_t k = 0; k < n; ++k) ++c.start[static_cast<std::size_t>(cell_id[k]) + 1];
  for (std::size_t k = 0; k < ncell; ++k) c.start[k + 1] += c.start[k];
  fill.assign(c.start.begin(), c.start.end() - 1);
  for (std::size_t k = 0; k < n; ++k)
    c.items[static_cast<std::size_t>(fill[static_cast<std::size_t>(cell_id[k])]++)] = static_cast<std::int32_t>(k);
}

// 6. the rows: for each system particle i, the j > i within (di+dj)/2 + reach + skin,
//    sorted by j. The rows are independent: with several threads each lists a contiguous
//    range of them into lists of its own, joined in row order afterwards (the same list as
//    one thread's).

/// A cell of a row's stencil; `image`: a pair through it needs the minimum image.
struct StencilCell {
  std::size_t cell;
  bool image;
};

/// The cells whose particles can be within a cut of a particle in cell c (the 3×3 block; the
/// whole row of cells across a Lees–Edwards boundary, whose images are shifted), each once,
/// in increasing index. A cell reached without crossing a periodic boundary needs no minimum
/// image when the direction has 3 cells or more: a cell is at least a cut wide, so a pair
/// within the cut is less than L/3 apart, where the nearest image is the separation itself
/// (min_image returns it unchanged), and a pair farther apart is farther than a cut in every
/// image.
void stencil_of(const Domain& dom, const CellGrid& g, std::int64_t c, std::vector<StencilCell>& out) {
  out.clear();
  const std::int64_t cx = c % g.ncx, cy = c / g.ncx;
  const bool small = (dom.periodic_x && g.ncx < 3) || (dom.periodic_y && g.ncy < 3);
  for (std::int64_t oy = -1; oy <= 1; ++oy) {
    std::int64_t yy = cy + oy;
    bool across = false;
    if (yy < 0 || yy >= g.ncy) {
      if (!dom.periodic_y) continue;
      yy = (yy + g.ncy) % g.ncy;
      across = true;
    }
    const bool whole_row = across && dom.lees_edwards && g.ncx > 3;
    for (std::int64_t ox = whole_row ? -cx : -1; ox <= (whole_row ? g.ncx - 1 - cx : 1); ++ox) {
      std::int64_t xx = cx + ox;
      bool wrapped = across;
      if (xx < 0 || xx >= g.ncx) {
        if (!dom.periodic_x) continue;
        xx = (xx + g.ncx) % g.ncx;
        wrapped = true;
      }
      out.push_back({static_cast<std::size_t>(yy * g.ncx + xx), small || wrapped});
    }
  }
  // nearly in order already: an insertion sort, then one entry per cell (a small periodic
  // direction reaches a cell twice)
  for (std::size_t a = 1; a < out.size(); ++a)
    for (std::size_t b = a; b > 0 && out[b - 1].cell > out[b].cell; --b) std::swap(out[b - 1], out[b]);
  std::size_t n = 0;
  for (const StencilCell& s : out) {
    if (n > 0 && out[n - 1].cell == s.cell)
      out[n - 1].image = out[n - 1].image || s.image;
    else
      out[n++] = s;
  }
  out.resize(n);
}

/// The j of [first, end) within the cut of i, written from row[n] on (branch-free: every
/// candidate is written, the count advances for those within); returns the new count.
template <bool Image>
std::size_t within_cut(const Particles& p, const Domain& dom, std::size_t ii, double extra, const std::int32_t* first,
                       const std::int32_t* end, std::int32_t* row, std::size_t n) {
  const double xi = p.x[ii], yi = p.y[ii], di = p.d[ii];
  for (const std::int32_t* q = first; q < end; ++q) {
    const auto jj = static_cast<std::size_t>(*q);
    double dx = xi - p.x[jj], dy = yi - p.y[jj];
    if constexpr (Image) dom.min_image(dx, dy);
    const double cut = 0.5 * (di + p.d[jj]) + extra;
    row[n] = *q;
    n += dx * dx + dy * dy < cut * cut ? 1 : 0;
  }
  return n;
}

/// The rows of system particles [lo, hi), appended to (li, lj); row_n[i]: row i's length.
/// A cell's particles are in index order, so its j > i are a suffix of them; the stencil's
/// cells are in index order, so with the particles sorted by cell a row comes out sorted but
/// for the non-system particles (indices after every system particle's) it meets.
void list_row_range(const Particles& p, const Domain& dom, const CellGrid& g, const Cells& cells,
                    const std::vector<std::int64_t>& cell_id, double extra, std::size_t lo, std::size_t hi,
                    std::vector<std::int32_t>& li, std::vector<std::int32_t>& lj, std::vector<std::int32_t>& row_n) {
  std::vector<StencilCell> stencil;
  std::int64_t stencil_cell = -1;
  std::vector<std::int32_t> row;
  for (std::size_t ii = lo; ii < hi; ++ii) {
    const std::int32_t i = static_cast<std::int32_t>(ii);
    if (cell_id[ii] != stencil_cell) {
      stencil_cell = cell_id[ii];
      stencil_of(dom, g, stencil_cell, stencil);
      std::size_t most = 0;
      for (const StencilCell& s : stencil)
        most += static_cast<std::size_t>(cells.start[s.cell + 1] - cells.start[s.cell]);
      if (row.size() < most) row.resize(most);
    }
    std::size_t n = 0;
    for (const StencilCell& s : stencil) {
      const std::int32_t* first = cells.items.data() + cells.start[s.cell];
      const std::int32_t* end = cells.items.data() + cells.start[s.cell + 1];
      if (first == end || end[-1] <= i) continue;
      if (*first <= i) first = std::upper_bound(first, end, i);
      n = s.image ? within_cut<true>(p, dom, ii, extra, first, end, row.data(), n)
                  : within_cut<false>(p, dom, ii, extra, first, end, row.data(), n);
    }
    const auto row_end = row.begin() + static_cast<std::ptrdiff_t>(n);
    if (!std::is_sorted(row.begin(), row_end)) std::sort(row.begin(), row_end);
    li.insert(li.end(), n, i);  // whole rows: the vectors' ends are updated once a row
    lj.insert(lj.end(), row.begin(), row_end);
    row_n[ii] = static_cast<std::int32_t>(n);
  }
}

/// Buffers a build leaves to the next (none of their contents outlives a build): fresh
/// arrays of a large pack would page-fault in again at every rebuild.
struct BuildScratch {
  std::vector<OldState> carried;
  Parts<OldState> carried_parts;
  std::vector<OldOwn> carried_own;
  Parts<OldOwn> own_parts;
  std::vector<std::int64_t> cell_id, cell_id_sorted;
  Cells cells;
  std::vector<std::int32_t> fill, row_begin, index_of_id;
  Parts<std::int32_t> li, lj;  ///< each thread's rows
};

/// The list's rows into nl.i, nl.j (the old list's arrays), and where each row begins into
/// sc.row_begin (size n_system + 1).
void list_rows(const Particles& p, const Domain& dom, const CellGrid& g, const std::vector<std::int64_t>& cell_id,
               double extra, int threads, PairList& nl, BuildScratch& sc) {
  const std::size_t ns = p.n_system;
  sort_into_cells(g.cells(), cell_id, p.size(), sc.cells, sc.fill);
  const Cells& cells = sc.cells;
  std::vector<std::int32_t>& row_begin = sc.row_begin;
  row_begin.assign(ns + 1, 0);
  const int nt = par::range_count(ns, threads);
  if (nt == 1) {
    nl.i.clear();
    nl.j.clear();
    nl.i.reserve(ns * 4);
    nl.j.reserve(ns * 4);
    list_row_range(p, dom, g, cells, cell_id, extra, 0, ns, nl.i, nl.j, row_begin);
  } else {
    const auto unt = static_cast<std::size_t>(nt);
    auto& li = sc.li;
    auto& lj = sc.lj;
    if (li.size() < unt) {
      li.resize(unt);
      lj.resize(unt);
    }
    par::for_ranges(ns, threads, [&](std::size_t lo, std::size_t hi, int t) {
      auto& ti = li[static_cast<std::size_t>(t)].value;
      auto& tj = lj[static_cast<std::size_t>(t)].value;
      ti.clear();
      tj.clear();
      ti.reserve((hi - lo) * 4);
      tj.reserve((hi - lo) * 4);
      list_row_range(p, dom, g, cells, cell_id, extra, lo, hi, ti, tj, row_begin);
    });
    // joined in row order, each range copied by its thread
    std::vector<std::size_t> at(unt + 1, 0);
    for (std::size_t t = 0; t < unt; ++t) at[t + 1] = at[t] + li[t].value.size();
    resize_for_overwrite(nl.i, at[unt]);
    resize_for_overwrite(nl.j, at[unt]);
    par::for_ranges(ns, threads, [&](std::size_t, std::size_t, int t) {
      const auto ut = static_cast<std::size_t>(t);
      std::copy(li[ut].value.begin(), li[ut].value.end(), nl.i.begin() + static_cast<std::ptrdiff_t>(at[ut]));
      std::copy(lj[ut].value.begin(), lj[ut].value.end(), nl.j.begin() + static_cast<std::ptrdiff_t>(at[ut]));
    });
  }
  // the row lengths to where each row begins
  std::int32_t sum = 0;
  for (std::size_t k = 0; k < ns; ++k) {
    const std::int32_t len = row_begin[k];
    row_begin[k] = sum;
    sum += len;
  }
  row_begin[ns] = sum;
}

// 7. per-pair constants of geometry and inertia, zero history (the capillary constants
//    are the contact layer's: contact::setup_bridges). The arrays are the old list's, of
//    any length: each is resized (resize_for_overwrite) and every element written here, on
//    the threads.
void set_pair_constants(const Particles& p, PairList& nl, int threads) {
  const std::size_t np = nl.i.size();
  resize_for_overwrite(nl.dsum_half, np);
  resize_for_overwrite(nl.m_red, np);
  resize_for_overwrite(nl.flags, np);
  std::vector<std::vector<double>*> zeroed{&nl.cap_d,   &nl.cap_f0, &nl.cap_k, &nl.s_max,
                                           &nl.ec_smax, &nl.xi,     &nl.fdn,   &nl.fdt};
  for (auto* v : own_loss_arrays(nl))
    if (nl.own_losses)
      zeroed.push_back(v);
    else
      v->clear();
  for (auto* v : zeroed) resize_for_overwrite(*v, np);
  par::for_ranges(np, threads, [&](std::size_t lo, std::size_t hi, int) {
    const auto first = static_cast<std::ptrdiff_t>(lo), last = static_cast<std::ptrdiff_t>(hi);
    for (auto* v : zeroed) std::fill(v->begin() + first, v->begin() + last, 0.0);
    for (std::size_t q = lo; q < hi; ++q) {
      const std::int32_t a = nl.i[q], b = nl.j[q];
      nl.dsum_half[q] = 0.5 * (p.d[a] + p.d[b]);
      nl.m_red[q] = p.m[a] * p.m[b] / (p.m[a] + p.m[b]);
      nl.flags[q] = p.group[b] != Group::system ? pairflag::wall : std::uint8_t{0};
    }
  });
}

/// The new index of each particle id.
void index_of_ids(const Particles& p, std::vector<std::int32_t>& index_of_id) {
  const std::size_t n = p.size();
  std::int32_t maxid = 0;
  for (std::size_t k = 0; k < n; ++k) maxid = std::max(maxid, p.id[k]);
  index_of_id.assign(static_cast<std::size_t>(maxid) + 1, -1);
  for (std::size_t k = 0; k < n; ++k) index_of_id[static_cast<std::size_t>(p.id[k])] = static_cast<std::int32_t>(k);
}

/// The new list's pair of the particles with ids (id_a, id_b), or -1 if it is not listed:
/// the lower index is the row (only system particles have rows), whose j are sorted.
std::ptrdiff_t find_pair(const PairList& nl, const std::vector<std::int32_t>& row_begin,
                         const std::vector<std::int32_t>& index_of_id, std::int32_t id_a, std::int32_t id_b) {
  const auto index = [&](std::int32_t id) {
    return id >= 0 && static_cast<std::size_t>(id) < index_of_id.size() ? index_of_id[static_cast<std::size_t>(id)]
                                                                        : -1;
  };
  std::int32_t a = index(id_a), b = index(id_b);
  if (a < 0 || b < 0) return -1;
  if (a > b) std::swap(a, b);
  if (static_cast<std::size_t>(a) + 1 >= row_begin.size()) return -1;
  const auto first = nl.j.begin() + row_begin[static_cast<std::size_t>(a)];
  const auto last = nl.j.begin() + row_begin[static_cast<std::size_t>(a) + 1];
  const auto it = std::lower_bound(first, last, b);
  return it != last && *it == b ? it - nl.j.begin() : -1;
}

/// f(c, q) for each carried pair c and its new pair q (each to its own slot: in parallel);
/// returns how many were not found.
template <class Old, class F>
std::size_t carry(const std::vector<Old>& carried, const std::vector<std::int32_t>& row_begin,
                  const std::vector<std::int32_t>& index_of_id, int threads, const PairList& nl, F&& f) {
  std::vector<std::size_t> lost(static_cast<std::size_t>(par::range_count(carried.size(), threads)), 0);
  par::for_ranges(carried.size(), threads, [&](std::size_t lo, std::size_t hi, int t) {
    for (std::size_t k = lo; k < hi; ++k) {
      const std::ptrdiff_t q = find_pair(nl, row_begin, index_of_id, carried[k].id_a, carried[k].id_b);
      if (q < 0)
        ++lost[static_cast<std::size_t>(t)];
      else
        f(carried[k], static_cast<std::size_t>(q));
    }
  });
  return std::accumulate(lost.begin(), lost.end(), std::size_t{0});
}

// 8. carry the history to the new list
void carry_history(const std::vector<OldState>& carried, const std::vector<std::int32_t>& row_begin,
                   const std::vector<std::int32_t>& index_of_id, int threads, PairList& nl) {
  const std::size_t n_lost = carry(carried, row_begin, index_of_id, threads, nl, [&](const OldState& c, std::size_t q) {
    nl.xi[q] = c.xi;
    nl.fdn[q] = c.fdn;
    nl.fdt[q] = c.fdt;
    nl.flags[q] |= c.flags;
  });
  if (n_lost)
    throw RuntimeError("neighbour rebuild lost the history of " + std::to_string(n_lost) +
                       " touching or bridged pair(s): a particle moved more than the skin in one step "
                       "(reduce time.dt or raise neighbor.skin)");
}

// 8b. and their own losses (a pair not found was counted as lost by carry_history)
void carry_own(const std::vector<OldOwn>& carried, const std::vector<std::int32_t>& row_begin,
               const std::vector<std::int32_t>& index_of_id, int threads, PairList& nl) {
  carry(carried, row_begin, index_of_id, threads, nl, [&](const OldOwn& c, std::size_t q) {
    nl.own_damp_n[q] = c.own[0];
    nl.own_damp_t[q] = c.own[1];
    nl.own_slip[q] = c.own[2];
  });
}

}  // namespace

struct NeighborBuilder::Scratch : BuildScratch {};
NeighborBuilder::ScratchHolder::ScratchHolder() = default;
NeighborBuilder::ScratchHolder::ScratchHolder(const ScratchHolder&) {}
NeighborBuilder::ScratchHolder& NeighborBuilder::ScratchHolder::operator=(const ScratchHolder&) {
  return *this;
}
NeighborBuilder::ScratchHolder::ScratchHolder(ScratchHolder&&) noexcept = default;
NeighborBuilder::ScratchHolder& NeighborBuilder::ScratchHolder::operator=(ScratchHolder&&) noexcept = default;
NeighborBuilder::ScratchHolder::~ScratchHolder() = default;
NeighborBuilder::Scratch& NeighborBuilder::ScratchHolder::get() {
  if (!s) s = std::make_unique<Scratch>();
  return *s;
}

// 4. spatial sort of system particles by cell (a counting sort, stable): neighbours in
//    memory are neighbours in space, and blocks of rows are compact bands of the domain.
void NeighborBuilder::sort_by_cell(Particles& p, std::size_t ncell, std::vector<std::int64_t>& cell_id,
                                   std::vector<std::int32_t>& perm, int threads) {
  const std::size_t n = p.size(), ns = p.n_system;
  if (!sort_ || ns <= 1) return;
  BuildScratch& sc = scratch_.get();
  sort_into_cells(ncell, cell_id, ns, sc.cells, sc.fill);
  const std::vector<std::int32_t>& order = sc.cells.items;
  bool identity = true;
  for (std::size_t k = 0; k < ns && identity; ++k) identity = order[k] == static_cast<std::int32_t>(k);
  if (identity) return;
  perm.resize(n);
  std::copy(order.begin(), order.end(), perm.begin());
  for (std::size_t k = ns; k < n; ++k) perm[k] = static_cast<std::int32_t>(k);
  p.permute(perm, threads);
  std::vector<std::int64_t>& sorted = sc.cell_id_sorted;
  sorted.resize(n);
  par::for_ranges(n, threads, [&](std::size_t lo, std::size_t hi, int) {
    for (std::size_t k = lo; k < hi; ++k) sorted[k] = cell_id[static_cast<std::size_t>(perm[k])];
  });
  cell_id.swap(sorted);
  ++stats_.sorts;
}

void NeighborBuilder::build(Particles& p, const Domain& dom, double reach, PairList& pl,
                            std::vector<std::int32_t>& perm, int threads) {
  const std::size_t n = p.size();
  perm.clear();
  BuildScratch& sc = scratch_.get();
  remember_history(p, pl, threads, sc.carried, sc.carried_parts);
  remember_own(p, pl, threads, sc.carried_own, sc.own_parts);
  const std::vector<OldState>& carried = sc.carried;
  const std::vector<OldOwn>& carried_own = sc.carried_own;
  // 2. wrap periodic coordinates
  if (dom.periodic())
    par::for_ranges(n, threads, [&](std::size_t lo, std::size_t hi, int) {
      for (std::size_t k = lo; k < hi; ++k) {
        p.x[k] = dom.wrap_x(p.x[k]);
        p.y[k] = dom.wrap_y(p.y[k]);
      }
    });
  if (n == 0) {
    pl.clear();
    build_blocks(pl, 0);
    return;
  }
  const double extra = reach + skin_;
  const CellGrid grid = make_grid(extent_of(p, threads), n, dom, extra);
  std::vector<std::int64_t>& cell_id = sc.cell_id;
  cell_id.resize(n);
  par::for_ranges(n, threads, [&](std::size_t lo, std::size_t hi, int) {
    for (std::size_t k = lo; k < hi; ++k) cell_id[k] = grid.cell_of(p.x[k], p.y[k]);
  });
  sort_by_cell(p, grid.cells(), cell_id, perm, threads);
  // the new list reuses the old one's arrays (its history is in `carried`): fresh arrays of
  // a 10^6-particle list would cost hundreds of MB of page faults every rebuild. Its arrays
  // keep their stale contents: list_rows, set_pair_constants and build_blocks rewrite each
  // whole.
  PairList nl = std::move(pl);
  list_rows(p, dom, grid, cell_id, extra, threads, nl, sc);
  const std::vector<std::int32_t>& row_begin = sc.row_begin;
  set_pair_constants(p, nl, threads);
  if (!carried.empty() || !carried_own.empty()) {
    std::vector<std::int32_t>& index_of_id = sc.index_of_id;
    index_of_ids(p, index_of_id);
    carry_history(carried, row_begin, index_of_id, threads, nl);
    carry_own(carried_own, row_begin, index_of_id, threads, nl);
  }
  build_blocks(nl, n, threads);
  pl = std::move(nl);
  ref_x_ = p.x;
  ref_y_ = p.y;
  travel_ = dom.le_travel;
  ++stats_.builds;
}

}  // namespace wetdem

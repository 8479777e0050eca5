#pragma once
// Threading by fixed blocks of particles.
//
// Every per-particle stage of a step (zeroing and packing before the force pass, the
// pair kernel and its scatter, the kicks, the drift, the rebuild check) cuts the
// particles into the same blocks of consecutive indices (block_rows) and hands them out with
// a static schedule. Thread t therefore touches the same particles in every stage of
// every step, and their data stay in t's caches; with a dynamic schedule (or serial
// integration between parallel force passes) the arrays would bounce between the
// cores' caches every step, which made 2 threads slower than 1 on 2 cores. The blocks
// are also the unit of the deterministic scatter (neighbor/pair_list.hpp): results do
// not depend on the number of threads.
#include <algorithm>
#include <cstddef>

namespace wetdem::par {

inline constexpr std::size_t kBlock = 2048;  ///< the largest block

/// The blocks of n particles: one block up to kBlock particles; above, ceil(n / kBlock)
/// blocks rounded up to a multiple of 2, 4 or 8 (so 2, 4 and 8 threads get equal
/// shares) of equal size. A function of n only, never of the thread count: the block
/// boundaries fix the order of the force sums, and so the trajectory.
inline std::size_t n_blocks(std::size_t n) {
  std::size_t nb = (n + kBlock - 1) / kBlock;
  if (nb <= 1) return nb;
  const std::size_t m = nb < 4 ? 2 : (nb < 8 ? 4 : 8);
  return (nb + m - 1) / m * m;
}
/// Particles per block (the last block may be shorter).
inline std::size_t block_rows(std::size_t n) {
  const std::size_t nb = n_blocks(n);
  return nb <= 1 ? kBlock : (n + nb - 1) / nb;
}

/// f(lo, hi) for every block [lo, hi) of [0, n_work), the blocks laid out over
/// [0, n_total) (n_work ≤ n_total; blocks beyond n_work are skipped), so a loop over the
/// system particles maps blocks to threads as a loop over all particles does.
template <class F>
void for_blocks(std::size_t n_total, std::size_t n_work, int threads, F&& f) {
  const auto nb = static_cast<std::ptrdiff_t>(n_blocks(n_total));
  const std::size_t rows = block_rows(n_total);
  if (threads <= 1 || nb <= 1) {  // no parallel region at all: even an if(false) one costs ~µs
    if (n_work > 0) f(std::size_t{0}, n_work);
    return;
  }
#pragma omp parallel for schedule(static) num_threads(threads)
  for (std::ptrdiff_t b = 0; b < nb; ++b) {
    const std::size_t lo = static_cast<std::size_t>(b) * rows;
    const std::size_t hi = std::min(lo + rows, n_work);
    if (lo < hi) f(lo, hi);
  }
}

/// One thread's object on cache lines of its own. Per-thread vectors kept side by side in a
/// std::vector share the lines of their headers: every push_back of one thread then takes
/// the line from the other thread's core (false sharing; docs/performance.md). 128 bytes:
/// the pair of lines that the adjacent-line prefetchers of x86 cores fetch together.
template <class T>
struct alignas(128) Padded {
  T value;
};

/// Below this many items for_ranges runs one range on the calling thread: starting the
/// threads would cost more than they save.
inline constexpr std::size_t kRangeMin = 4096;

/// How many ranges for_ranges cuts n items into: `threads`, or 1 below kRangeMin.
inline int range_count(std::size_t n, int threads) {
  return threads > 1 && n >= kRangeMin ? threads : 1;
}

/// f(lo, hi, t) for the t-th of range_count(n, threads) equal ranges [lo, hi) of [0, n),
/// one range per thread. For the loops of the neighbour build, whose result does not depend
/// on the cut: element-wise, or per-range results joined in range order. (The stages of a
/// step use for_blocks: the same particles on the same thread every step.)
template <class F>
void for_ranges(std::size_t n, int threads, F&& f) {
  const int nt = range_count(n, threads);
  if (nt == 1) {
    if (n > 0) f(std::size_t{0}, n, 0);
    return;
  }
  const auto un = static_cast<std::size_t>(nt);
#pragma omp parallel for num_threads(nt) schedule(static, 1)
  for (int t = 0; t < nt; ++t) {
    const auto ut = static_cast<std::size_t>(t);
    f(n * ut / un, n * (ut + 1) / un, t);
  }
}

}  // namespace wetdem::par

#pragma once
// The cheap checks of a pack read from a file (shear_cell.packing, particles.file), made
// before anything is built from it: a file in the wrong units (disks ten times too large,
// say) would otherwise reach the neighbour list, whose pairs grow with the square of the
// overlap, and only the initial health check would refuse it, after minutes and gigabytes.
#include <string>
#include <vector>

#include "state/particles.hpp"

namespace wetdem {

/// At most this many overlapping pairs are counted (the message says "at least" then).
inline constexpr std::size_t kOverlapCountCap = 1000;

/// Refuse (InputError) a pack whose system disks would fail the initial health check's
/// overlap test (an overlap beyond `max_overlap` × the smaller diameter of a pair):
///  1. their area: shrunk by the factor 1 − max_overlap, disks that pass that test do not
///     overlap at all, so their total area cannot exceed the area they lie in — the
///     bounding box of the disks, or `box_area` when it is > 0 (a box periodic in both
///     directions; `box_what` describes it);
///  2. their overlaps, found with a sorted grid (memory and time O(N log N), whatever the
///     extent of the pack) and counted up to kOverlapCountCap.
/// `what` names the file ("particles.file 'p.csv'"). Only system–system pairs count: the
/// test never refuses a pack that the health check would pass.
void check_pack_crowding(const std::vector<ParticleSpec>& specs, double max_overlap, const std::string& what,
                         double box_area = 0, const std::string& box_what = "");

}  // namespace wetdem

#pragma once
// The diameters (in units of d̄) a pack may have: their masses (∝ d² or d³) and moments of
// inertia (∝ d⁴ or d⁵), and the products of those with forces, stay normal doubles with a
// wide margin. A particle CSV refuses others row by row; the Simulation any that reach it.

namespace wetdem {

inline constexpr double kMinDiameter = 1e-50;
inline constexpr double kMaxDiameter = 1e50;

}  // namespace wetdem

// Initial shapes of a line: an inextensible catenary between two points in
// their vertical plane, lying on a flat seabed where it reaches it. Used as
// the starting guess of the static solve (which then adds stretch, bending
// and seabed compliance).
#pragma once
#include <vector>

#include "engine/math.hpp"

namespace offdyn {

// Positions of the N + 1 nodes at arc lengths k L / N from `first` to `last`.
// z_bed: the seabed height (-infinity: none). A line shorter than the chord
// is laid straight. Empty when no such catenary exists: a line lying on the
// bed that is longer than the horizontal span plus the drop, or a hanging
// catenary that would pass below the seabed.
std::vector<Vec3> catenary_nodes(const Vec3& first, const Vec3& last, double L, int N, double z_bed);

}  // namespace offdyn

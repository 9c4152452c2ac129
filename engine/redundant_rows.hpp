// Redundant joint rows: the rows of the constraint Jacobian G at (t, y) that
// depend linearly on the others (a closed loop or two hinges on one axis
// written with more rows than they need), for the implicit solvers, whose
// iteration matrices are singular with them (idas, generalized_alpha,
// static), and for the degrees of freedom the run reports (summary.json).
#pragma once
#include <vector>

#include "engine/system.hpp"

namespace offdyn {

// 1 per dependent row: found by a rank-revealing sparse QR (COLAMD) of G^T,
// its columns scaled to unit length, in velocity coordinates (omega in body
// axes); a pivot below 1e-9 of a unit column counts as dependent (the
// round-off of the joint geometry). The others hold those rows.
std::vector<char> dependent_rows(System& sys, double t, const double* y);

// The model's degrees of freedom at (t, y): velocity coordinates less the
// independent constraint rows (switched-off rows count as none).
struct FreedomCount {
  int coordinates = 0, rows = 0, independent_rows = 0, planar_rows = 0;
  int dof() const { return coordinates - independent_rows; }
};
FreedomCount count_freedoms(System& sys, double t, const double* y);

}  // namespace offdyn

// Planar models (the scene's `planar` key, issue 17): every dynamic body is
// held in the plane through the world origin with the given normal n. Its
// out-of-plane freedoms -- translation along n and rotation about the two
// in-plane axes -- are removed by exact holonomic constraints (one row per
// point mass, three per rigid body), not by springs: n . r = 0 and
// t_i . (R n_b) = 0 for the in-plane axes t_1, t_2 and the plane normal in
// body axes n_b = R_0^T n at the start (it stays constant: the body turns
// about n only). As rows of the constraint system they hold in every solver
// the way joints do: the explicit solvers' projected accelerations and
// position projection, generalized_alpha's and idas's index-3 and
// stabilised forms, and the static solver's Newton. A joint's own
// out-of-plane rows (a revolute about n, a spherical joint's row along n)
// then duplicate them: the implicit solvers take such rows out as redundant
// at the start (engine/redundant_rows.hpp), the explicit ones pick the
// least-norm multipliers. Kinematic bodies are not held: their motion is the
// scene's (a vessel's surge, heave and pitch keep a planar model planar).
#pragma once
#include <string>

#include "engine/diagnostics.hpp"
#include "engine/model.hpp"

namespace offdyn {

// Adds the constraints `planar.BODY` for every dynamic body of m. A body that
// starts off the plane or moving out of it is an error at its pointer.
void add_planar_constraints(Model& m, const Vec3& normal, const std::string& pointer, Diagnostics& diag);
// The plane's unit normal of a planar model, zero for a 3-D one.
Vec3 planar_normal(const Model& m);

}  // namespace offdyn

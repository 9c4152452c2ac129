// Time-step advice for explicit solvers: the fastest eigenvalue each spring
// of an element gives its bodies, |lambda| = max(omega, c/m) with
// omega = sqrt(k/m) and m the reduced mass (or the smallest principal
// inertia for rotational springs). A body held by a joint or another body
// only gets heavier, so the estimate errs on the safe side.
#pragma once
#include <string>
#include <vector>

#include "engine/model.hpp"

namespace offdyn {

struct StabilityLimit {
  std::string element;  // name of the force element
  double lambda = 0;    // fastest eigenvalue magnitude, 1/s
  double k = 0, mass = 0;
};

// Sorted from the fastest; elements between bodies that cannot move are left out.
std::vector<StabilityLimit> stability_limits(const Model& model);

}  // namespace offdyn

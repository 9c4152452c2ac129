// Time-step advice for explicit solvers: the fastest eigenvalue each spring
// of an element gives its bodies, |lambda| = max(omega, c/m) with
// omega = sqrt(k/m) and m the reduced mass (or the smallest principal
// inertia for rotational springs). A body held by a joint or another body
// only gets heavier, so the estimate errs on the safe side.
#pragma once
#include <optional>
#include <string>
#include <vector>

#include "engine/model.hpp"

namespace offdyn {

class System;

struct StabilityLimit {
  std::string element;  // name of the force element
  double lambda = 0;    // fastest eigenvalue magnitude, 1/s
  double k = 0, mass = 0;
};

// Sorted from the fastest; elements between bodies that cannot move are left out.
std::vector<StabilityLimit> stability_limits(const Model& model);

// The same advice during a run (ForceElement::stiffness_at): a fixed-step
// explicit solver asks every `every` steps whether an element's stiffness has
// grown past what its step h allows (|lambda| h > bound), e.g. a rope hauled
// in (EA/L). The masses are taken once; a check costs one stiffness_at call
// per element. Where the step was already above the bound at the start (a
// run under --force) the watch stops only when |lambda| h grows beyond its
// start value.
class StabilityWatch {
 public:
  static constexpr long every = 100;
  StabilityWatch(const Model& model, double bound);
  // At the first check of a stage (t0, y0), with its step h.
  void start(System& sys, double t, const double* y, double h);
  // Empty, or why the step h is no longer stable at (t, y).
  std::string check(System& sys, double t, const double* y, double h);
  // What start() set, for checkpoints: a resumed run watches as the first did.
  double allowed() const { return allowed_; }
  void resume(double allowed) { allowed_ = allowed; }

 private:
  std::optional<StabilityLimit> fastest(System& sys, double t, const double* y);
  const Model& model_;
  double bound_;
  double allowed_ = 0;  // |lambda| h above which the watch stops the run
  std::vector<double> mass_, inertia_;
};

}  // namespace offdyn

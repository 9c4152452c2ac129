// The assembled equations of motion over a Model: M(q) u' = f(t, q, u).
// Owns the Workspace (allocated once); rhs() does not allocate.
#pragma once
#include <string>
#include <vector>

#include "engine/model.hpp"

namespace offdyn {

struct Workspace {
  std::vector<BodyKin> kin;
  std::vector<BodyLoad> loads;
  std::vector<double> outputs;  // element channels of the last evaluation
};

class System {
 public:
  explicit System(const Model& model);

  int size() const { return model_.state_size; }
  std::vector<double> initial_state() const;
  // ydot = f(t, y). Leaves the kinematics, loads and element outputs of this
  // evaluation in the workspace.
  void rhs(double t, const double* y, double* ydot);
  // Removes quaternion norm drift after a step.
  void project(double* y) const;
  // Empty if the state is finite and within the divergence limit; otherwise
  // says which body went bad and how.
  std::string check(const double* y) const;
  // Evaluates rhs at (t, y) and writes every column of `channels` into `row`.
  void sample(double t, const double* y, const std::vector<const Channel*>& channels,
              double* row);

  const Model& model() const { return model_; }
  const Workspace& workspace() const { return ws_; }
  long rhs_count() const { return rhs_count_; }

 private:
  void kinematics(double t, const double* y);
  const Model& model_;
  Workspace ws_;
  std::vector<double> ydot_scratch_;
  long rhs_count_ = 0;
};

}  // namespace offdyn

// Sparse Jacobian df/dy of the System's right-hand side by coloured finite
// differences. The sparsity comes from the element-body graph: a body's
// derivatives depend on its own state, on the bodies its force elements
// touch and on every body of its constraint group (the Schur complement
// couples a closed group of joints). Columns of bodies that share no row are
// perturbed together (greedy colouring of the distance-2 graph), so a chain
// of N bodies needs a few colours, not N.
#pragma once
#include <Eigen/Sparse>
#include <set>
#include <vector>

#include "engine/system.hpp"

namespace offdyn {

// Per body, the bodies whose loads depend on its state through the force
// elements (itself included; ForceElement::coupled_bodies), the start of
// every implicit solver's sparsity; link_bodies() adds a group (a joint's two
// bodies, a constraint group) to it.
// skip_analytic: without the elements that have analytic Jacobians (the
// couplings finite differences must still find).
std::vector<std::set<int>> force_adjacency(const Model& model, bool skip_analytic = false);
void link_bodies(std::vector<std::set<int>>& adj, const std::vector<int>& bodies);

class FdJacobian {
 public:
  explicit FdJacobian(System& sys);
  // J = df/dy at (t, y); f0 = f(t, y). Fills the fixed pattern of matrix().
  void evaluate(double t, const double* y, const double* f0);
  const Eigen::SparseMatrix<double>& matrix() const { return J_; }  // column-major (CSC)
  int colours() const { return int(groups_.size()); }
  long evaluations() const { return evaluations_; }

 private:
  System& sys_;
  int n_;
  Eigen::SparseMatrix<double> J_;
  std::vector<std::vector<int>> groups_;        // columns perturbed together
  std::vector<std::vector<int>> column_rows_;   // rows of each column (pattern)
  std::vector<std::vector<int>> column_index_;  // value index of each (column, row)
  std::vector<double> yp_, fp_;
  long evaluations_ = 0;
};

}  // namespace offdyn

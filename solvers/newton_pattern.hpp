// The sparsity of the Newton matrices of the implicit solvers (static,
// generalized_alpha): unknowns are the velocity coordinates dq of the
// dynamic bodies followed by the constraint multipliers; rows are the force
// balance of each coordinate followed by the constraint rows. A body's dq
// reaches the force rows of the bodies its elements and joints touch and the
// rows of its joints; a multiplier reaches the force rows of its joint's
// bodies. Bodies whose columns share no row are perturbed together in one
// finite difference (greedy colouring), so a line of N elements needs a few
// colours per coordinate, not N.
//
// With analytic Jacobians (System::load_jacobian) the elements that provide
// them are left out of the differences: the colouring and the rows that
// the differences fill (col_rows) follow the other elements only, while the
// pattern A still holds every coupling, the analytic ones included
// (PatternSink adds them). A line, whose SDEs, Morison and seabed elements
// are analytic, leaves only its joints and the inertia terms to the
// differences: one colour per coordinate. With Differenced::Nothing there are no groups and the dq
// columns fill no rows by differences (col_rows empty): the solver loads
// every block itself.
#pragma once
#include <Eigen/Sparse>
#include <vector>

#include "engine/system.hpp"

namespace offdyn {

// What a solver takes by differences of its own residual (its `jacobian` setting).
enum class Differenced {
  Everything,   // "fd": coloured differences of the whole residual
  NonAnalytic,  // "analytic": all but the elements with analytic Jacobians (System::load_jacobian)
  Nothing,      // "elements": every element and joint gives its blocks (System::load_all_jacobians)
};

struct NewtonPattern {
  NewtonPattern(System& sys, Differenced what = Differenced::Everything);
  int nu = 0, m = 0, n = 0;
  bool analytic = false;                   // analytic element Jacobians in use (NonAnalytic and some element has one)
  Differenced what = Differenced::Everything;
  std::vector<std::vector<int>> groups;    // dq columns perturbed together
  std::vector<std::vector<int>> col_rows;  // rows the differences of each column fill (sorted)
  std::vector<std::vector<int>> index;     // value index in A of (column, col_rows[column][k])
  std::vector<int> diag;                   // value index of the diagonal entry of each column
  std::vector<int> uoff, ncoord;           // per body: first velocity coordinate (-1: not dynamic), count
  std::vector<std::pair<int, int>> row_bodies;  // per constraint row: its joint's body1, body2
  Eigen::SparseMatrix<double> A;           // the pattern (compressed, column-major), diagonal included
  int value_index(int row, int col) const;
};

// Adds the analytic load Jacobians (System::load_jacobian) into the force
// rows of the values A of a NewtonPattern: cK K D_j + cC C, where D_j is
// the identity or, with `rot`, diag(I, rot[j]) on rigid body j's columns
// (generalized_alpha: the tangent map of its rotation increment).
// The blocks of one element must stay within its coupled_bodies() groups
// (they are in the pattern); a block outside it throws std::logic_error.
class PatternSink : public JacobianSink {
 public:
  PatternSink(const std::vector<int>& uoff, const std::vector<int>& ncoord, Eigen::SparseMatrix<double>& A,
              double cK, double cC, const std::vector<Mat3>* rot = nullptr)
      : uoff_(uoff), ncoord_(ncoord), A_(A), cK_(cK), cC_(cC), rot_(rot) {}
  PatternSink(NewtonPattern& p, double cK, double cC) : PatternSink(p.uoff, p.ncoord, p.A, cK, cC) {}
  void add(int i, int j, const Mat6& K, const Mat6& C) override;

 private:
  const std::vector<int>& uoff_;
  const std::vector<int>& ncoord_;
  Eigen::SparseMatrix<double>& A_;
  double cK_, cC_;
  const std::vector<Mat3>* rot_;
};

}  // namespace offdyn

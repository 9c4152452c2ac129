// The sparsity of the Newton matrices of the implicit solvers (static,
// generalized_alpha): unknowns are the velocity coordinates dq of the
// dynamic bodies followed by the constraint multipliers; rows are the force
// balance of each coordinate followed by the constraint rows. A body's dq
// reaches the force rows of the bodies its elements and joints touch and the
// rows of its joints; a multiplier reaches the force rows of its joint's
// bodies. Bodies whose columns share no row are perturbed together in one
// finite difference (greedy colouring), so a line of N elements needs a few
// colours per coordinate, not N.
#pragma once
#include <Eigen/Sparse>
#include <vector>

#include "engine/system.hpp"

namespace offdyn {

struct NewtonPattern {
  explicit NewtonPattern(System& sys);
  int nu = 0, m = 0, n = 0;
  std::vector<std::vector<int>> groups;    // dq columns perturbed together
  std::vector<std::vector<int>> col_rows;  // rows each column reaches (sorted)
  std::vector<std::vector<int>> index;     // value index in A of (column, col_rows[column][k])
  std::vector<int> diag;                   // value index of the diagonal entry of each column
  Eigen::SparseMatrix<double> A;           // the pattern (compressed, column-major), diagonal included
  int value_index(int row, int col) const;
};

}  // namespace offdyn

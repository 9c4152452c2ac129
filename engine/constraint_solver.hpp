// The constraint equations of the explicit solvers: G M^-1 G^T lambda =
// G M^-1 f - gamma~ (the Schur complement of the block-diagonal mass matrix),
// with Baumgarte terms, and the projection of positions and velocities back
// onto Phi = 0, Phi' = 0 after a step. Velocities u are per dynamic body:
// (v world, omega body) for rigid bodies, v for point masses.
// S is assembled into a fixed pattern: dense LLT (no allocation) up to
// kDenseRows rows, CHOLMOD (symbolic factorisation done once) above.
#pragma once
#include <Eigen/CholmodSupport>
#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <memory>
#include <vector>

#include "engine/constraint.hpp"
#include "engine/model.hpp"

namespace offdyn {

class ConstraintSolver {
 public:
  static constexpr int kDenseRows = 150;
  explicit ConstraintSolver(const Model& model);
  bool active() const { return m_ > 0; }
  int rows() const { return m_; }

  // Evaluates every constraint at the kinematics of ctx (rows(), with the
  // motion of kinematic bodies moved into rate and gamma).
  void evaluate(const EvalContext& ctx);
  // acc holds M^-1 f per velocity coordinate; on return M^-1 (f - G^T lambda).
  // u: velocities; alpha, beta: Baumgarte terms gamma - 2 alpha Phi' - beta^2 Phi.
  bool accelerations(const double* u, double* acc, double alpha, double beta);
  // du = -M^-1 G^T S^-1 r for a residual r (size rows()), at the last evaluation.
  bool correction(const double* r, double* du);
  // out = G^T mu in velocity coordinates (no mass matrix), at the last evaluation.
  void transpose_times(const double* mu, double* out) const;
  // Phi' = G u + rate for the last evaluation.
  void velocity_residual(const double* u, double* out) const;

  // Switching constraints off and on (a stage's `release` and `engage`, a
  // guide letting an element go): the rows of a disabled constraint are all
  // zero, S gets a unit diagonal there, so its multipliers are zero. Solvers
  // that assemble their own matrices ask row_enabled() and write lambda_k = 0.
  void set_enabled(int constraint, bool on) { enabled_[constraint] = on; }
  bool enabled(int constraint) const { return enabled_[constraint]; }
  bool row_enabled(int row) const { return row_on_[row]; }
  int constraint_count() const { return int(row_offset_.size()); }
  int row_offset(int constraint) const { return row_offset_[constraint]; }
  // Closing a joint in steps (a static stage's `engage`): each row's phi is
  // reported as phi - offset. capture_offsets takes the current phi of the
  // listed constraints; scale_offsets(s) makes the offsets s times that
  // (s = 1 - i/N over the load steps; 0 clears them).
  void capture_offsets(const std::vector<int>& constraints);
  // For the listed constraints that hold where engaged (locks): their phi at
  // the last evaluation becomes their zero, and is reported as 0 at once.
  void hold(const std::vector<int>& constraints);
  // Holds each constraint's own enabled(ctx) at its value now until unlatch():
  // a solver that stops at the constraints' switches (idas) changes the
  // equations only there, not inside a step.
  void latch(const EvalContext& ctx);
  void unlatch() { latched_ = false; }
  void scale_offsets(double s);

  const std::vector<ConstraintRow>& row_data() const { return rows_; }
  const Eigen::VectorXd& lambda() const { return lambda_; }
  double max_abs_phi() const;
  int velocity_size() const { return nu_; }
  int velocity_offset(int body) const { return uoff_[body]; }
  // Bodies with fluid added mass: per body the inverse of M + Ma in velocity
  // coordinates, used where used[b] is set (owned by the System).
  void set_mass_inverse(const Mat6* minv, const char* used) { minv_ = minv, minv_used_ = used; }

 private:
  struct Entry {     // one row's Jacobian block on one dynamic body
    int row;
    const double* J;  // 6 values (v, omega) world axes, inside rows_
    int body;
  };
  bool factorize();
  bool solve(const Eigen::VectorXd& b, Eigen::VectorXd& x);
  void apply_GT(const Eigen::VectorXd& mu, double* du) const;  // du = M^-1 G^T mu
  void body_row(const Entry& e, double g[6]) const;            // G row block in u coordinates
  void minv_times(int b, const double* g, double* out) const;  // out = M_b^-1 g
  const Mat6* minv_ = nullptr;
  const char* minv_used_ = nullptr;

  const Model& model_;
  int m_ = 0, nu_ = 0;
  std::vector<int> uoff_;                  // velocity offset per body, -1 if not dynamic
  std::vector<int> row_offset_;            // first row of each constraint
  std::vector<ConstraintRow> rows_;
  std::vector<char> enabled_, row_on_;           // per constraint (stage switch), per row (at the last evaluation)
  std::vector<char> held_;                       // enabled(ctx) at latch()
  bool latched_ = false;
  std::vector<double> offset0_, offset_;         // captured phi and the part of it still subtracted
  std::vector<double> held_at_;                  // a lock's phi where a stage engaged it, always subtracted
  std::vector<std::vector<Entry>> per_body_;
  std::vector<std::pair<int, int>> pairs_;  // (i, j), i >= j, in assembly order
  std::vector<int> sparse_index_;           // value index in S_ per pair
  std::vector<int> diag_index_;
  std::vector<Mat3> R_;                    // rotation of each body at the last evaluation
  Eigen::MatrixXd Sd_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::SparseMatrix<double> Ss_;
  std::unique_ptr<Eigen::CholmodSimplicialLDLT<Eigen::SparseMatrix<double>>> chol_;
  Eigen::VectorXd rhs_, lambda_, mu_;
};

}  // namespace offdyn

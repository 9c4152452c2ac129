#include "engine/constraint_solver.hpp"

#include <algorithm>
#include <cmath>

namespace offdyn {

ConstraintSolver::ConstraintSolver(const Model& model) : model_(model) {
  const auto& bodies = model.bodies;
  uoff_.assign(bodies.size(), -1);
  for (std::size_t b = 0; b < bodies.size(); ++b)
    if (bodies[b].dynamic()) uoff_[b] = nu_, nu_ += bodies[b].kind == BodyKind::Rigid ? 6 : 3;
  for (const auto& c : model.constraints) row_offset_.push_back(m_), m_ += c->rows();
  rows_.resize(m_);
  for (const auto& c : model.constraints) enabled_.push_back(c->starts_enabled);
  row_on_.assign(m_, 1);
  offset0_.assign(m_, 0.0);
  offset_.assign(m_, 0.0);
  held_at_.assign(m_, 0.0);
  R_.assign(bodies.size(), Mat3::Identity());
  per_body_.resize(bodies.size());
  if (m_ == 0) return;
  for (std::size_t k = 0; k < model.constraints.size(); ++k) {
    const Constraint& c = *model.constraints[k];
    for (int r = 0; r < c.rows(); ++r) {
      const int row = row_offset_[k] + r;
      if (uoff_[c.body1] >= 0) per_body_[c.body1].push_back({row, rows_[row].J1, c.body1});
      if (uoff_[c.body2] >= 0) per_body_[c.body2].push_back({row, rows_[row].J2, c.body2});
    }
  }
  // Pattern of S = G M^-1 G^T: rows i, j couple where they share a dynamic body.
  std::vector<Eigen::Triplet<double>> trip;
  for (const auto& list : per_body_)
    for (const auto& a : list)
      for (const auto& b : list)
        if (a.row >= b.row) pairs_.push_back({a.row, b.row}), trip.emplace_back(a.row, b.row, 1.0);
  for (int i = 0; i < m_; ++i) trip.emplace_back(i, i, 1.0);  // keeps a row with no dynamic body regular
  if (m_ <= kDenseRows) {
    Sd_.setZero(m_, m_);
    // Sizes the factor's storage once. Not llt_ = LLT(m_): that constructor
    // leaves its info unset, and moving it reads an invalid enum (UBSan).
    llt_.compute(Eigen::MatrixXd::Identity(m_, m_));
  } else {
    Ss_.resize(m_, m_);
    Ss_.setFromTriplets(trip.begin(), trip.end());
    Ss_.makeCompressed();
    auto index_of = [&](int i, int j) {
      const int* inner = Ss_.innerIndexPtr();
      const int begin = Ss_.outerIndexPtr()[j], end = Ss_.outerIndexPtr()[j + 1];
      return int(std::lower_bound(inner + begin, inner + end, i) - inner);
    };
    for (const auto& [i, j] : pairs_) sparse_index_.push_back(index_of(i, j));
    for (int i = 0; i < m_; ++i) diag_index_.push_back(index_of(i, i));
    chol_ = std::make_unique<Eigen::CholmodSimplicialLDLT<Eigen::SparseMatrix<double>>>();
    chol_->analyzePattern(Ss_);  // symbolic factorisation once, reused every evaluation
  }
  rhs_.setZero(m_);
  lambda_.setZero(m_);
  mu_.setZero(m_);
}

void ConstraintSolver::evaluate(const EvalContext& ctx) {
  for (std::size_t k = 0; k < model_.constraints.size(); ++k) {
    const Constraint& c = *model_.constraints[k];
    ConstraintRow* rows = rows_.data() + row_offset_[k];
    const bool on = enabled_[k] && (latched_ ? held_[k] != 0 : c.enabled(ctx));
    for (int r = 0; r < c.rows(); ++r) row_on_[row_offset_[k] + r] = on;
    if (!on) {
      for (int r = 0; r < c.rows(); ++r) rows[r] = ConstraintRow{};
      continue;
    }
    c.evaluate(ctx, rows);
    for (int r = 0; r < c.rows(); ++r) rows[r].phi -= offset_[row_offset_[k] + r] + held_at_[row_offset_[k] + r];
    // A kinematic body's velocity and acceleration are known: move them to the right-hand side.
    for (int side = 0; side < 2; ++side) {
      const int b = side == 0 ? c.body1 : c.body2;
      if (uoff_[b] >= 0) continue;
      const BodyKin& k = ctx.body(b);
      for (int r = 0; r < c.rows(); ++r) {
        const double* J = side == 0 ? rows[r].J1 : rows[r].J2;
        for (int i = 0; i < 3; ++i) {
          rows[r].rate += J[i] * k.v[i] + J[3 + i] * k.w[i];
          rows[r].gamma -= J[i] * k.a[i] + J[3 + i] * k.alpha[i];
        }
      }
    }
  }
  for (std::size_t b = 0; b < model_.bodies.size(); ++b) R_[b] = ctx.body(int(b)).R;
}

void ConstraintSolver::body_row(const Entry& e, double g[6]) const {
  for (int i = 0; i < 3; ++i) g[i] = e.J[i];
  if (model_.bodies[e.body].kind != BodyKind::Rigid) return;
  // omega is integrated in body axes: d/d(omega_body) = J_omega_world * R.
  const Vec3 jw(e.J[3], e.J[4], e.J[5]);
  const Vec3 jb = R_[e.body].transpose() * jw;
  for (int i = 0; i < 3; ++i) g[3 + i] = jb[i];
}

void ConstraintSolver::minv_times(int b, const double* g, double* out) const {
  const BodyDef& body = model_.bodies[b];
  const int n = body.kind == BodyKind::Rigid ? 6 : 3;
  if (minv_used_ && minv_used_[b]) {
    for (int i = 0; i < n; ++i) {
      out[i] = 0;
      for (int j = 0; j < n; ++j) out[i] += minv_[b](i, j) * g[j];
    }
    return;
  }
  for (int i = 0; i < 3; ++i) out[i] = g[i] / body.mass;
  if (n == 6) {
    const Vec3 w = body.inertia_inv * Vec3(g[3], g[4], g[5]);
    for (int i = 0; i < 3; ++i) out[3 + i] = w[i];
  }
}

bool ConstraintSolver::factorize() {
  if (Sd_.size()) Sd_.setZero();
  else std::fill(Ss_.valuePtr(), Ss_.valuePtr() + Ss_.nonZeros(), 0.0);
  std::size_t pair = 0;
  double g[6], h[6];
  for (std::size_t b = 0; b < per_body_.size(); ++b) {
    const auto& list = per_body_[b];
    if (list.empty()) continue;
    const BodyDef& body = model_.bodies[b];
    for (const auto& a : list) {
      body_row(a, g);
      double mg[6];  // M^-1 g
      minv_times(int(b), g, mg);
      const int n = body.kind == BodyKind::Rigid ? 6 : 3;
      for (const auto& c : list) {
        if (a.row < c.row) continue;
        body_row(c, h);
        double s = 0;
        for (int i = 0; i < n; ++i) s += mg[i] * h[i];
        if (Sd_.size()) Sd_(pairs_[pair].first, pairs_[pair].second) += s;
        else Ss_.valuePtr()[sparse_index_[pair]] += s;
        ++pair;
      }
    }
  }
  // Tiny regularisation: redundant constraints (a closed loop written with
  // more rows than it needs) make S singular; 1e-12 of its scale picks the
  // least-norm multipliers and changes the accelerations by ~1e-12.
  double scale = 0;
  for (int i = 0; i < m_; ++i) scale = std::max(scale, Sd_.size() ? Sd_(i, i) : Ss_.valuePtr()[diag_index_[i]]);
  if (!(scale > 0)) scale = 1.0;
  const double eps = 1e-12 * scale;
  for (int i = 0; i < m_; ++i) {
    const double d = row_on_[i] ? eps : scale;  // a disabled row: lambda_i = 0 with S well conditioned
    if (Sd_.size()) Sd_(i, i) += d;
    else Ss_.valuePtr()[diag_index_[i]] += d;
  }
  if (Sd_.size()) {
    llt_.compute(Sd_.selfadjointView<Eigen::Lower>());
    return llt_.info() == Eigen::Success;
  }
  chol_->factorize(Ss_);
  return chol_->info() == Eigen::Success;
}

bool ConstraintSolver::solve(const Eigen::VectorXd& b, Eigen::VectorXd& x) {
  if (Sd_.size()) {
    x = b;
    llt_.solveInPlace(x);
  } else {
    x = chol_->solve(b);
  }
  return x.allFinite();
}

void ConstraintSolver::apply_GT(const Eigen::VectorXd& mu, double* du) const {
  std::fill(du, du + nu_, 0.0);
  double g[6];
  for (std::size_t b = 0; b < per_body_.size(); ++b) {
    const auto& list = per_body_[b];
    if (list.empty()) continue;
    const BodyDef& body = model_.bodies[b];
    double gt[6] = {};
    const int n = body.kind == BodyKind::Rigid ? 6 : 3;
    for (const auto& e : list) {
      body_row(e, g);
      for (int i = 0; i < n; ++i) gt[i] += g[i] * mu[e.row];
    }
    minv_times(int(b), gt, du + uoff_[b]);
  }
}

void ConstraintSolver::transpose_times(const double* mu, double* out) const {
  std::fill(out, out + nu_, 0.0);
  double g[6];
  for (const auto& list : per_body_)
    for (const auto& e : list) {
      body_row(e, g);
      const int n = model_.bodies[e.body].kind == BodyKind::Rigid ? 6 : 3;
      for (int i = 0; i < n; ++i) out[uoff_[e.body] + i] += g[i] * mu[e.row];
    }
}

void ConstraintSolver::velocity_residual(const double* u, double* out) const {
  for (int r = 0; r < m_; ++r) out[r] = rows_[r].rate;
  double g[6];
  for (const auto& list : per_body_)
    for (const auto& e : list) {
      body_row(e, g);
      const int n = model_.bodies[e.body].kind == BodyKind::Rigid ? 6 : 3;
      for (int i = 0; i < n; ++i) out[e.row] += g[i] * u[uoff_[e.body] + i];
    }
}

bool ConstraintSolver::accelerations(const double* u, double* acc, double alpha, double beta) {
  if (!factorize()) return false;
  // b = G M^-1 f - gamma~, gamma~ = gamma - 2 alpha Phi' - beta^2 Phi.
  velocity_residual(u, rhs_.data());
  for (int r = 0; r < m_; ++r) rhs_[r] = -(rows_[r].gamma - 2 * alpha * rhs_[r] - beta * beta * rows_[r].phi);
  double g[6];
  for (const auto& list : per_body_)
    for (const auto& e : list) {
      body_row(e, g);
      const int n = model_.bodies[e.body].kind == BodyKind::Rigid ? 6 : 3;
      for (int i = 0; i < n; ++i) rhs_[e.row] += g[i] * acc[uoff_[e.body] + i];
    }
  if (!solve(rhs_, lambda_)) return false;
  // acc -= M^-1 G^T lambda, without a temporary: accumulate per body.
  for (std::size_t bb = 0; bb < per_body_.size(); ++bb) {
    const auto& list = per_body_[bb];
    if (list.empty()) continue;
    const BodyDef& body = model_.bodies[bb];
    const int n = body.kind == BodyKind::Rigid ? 6 : 3;
    double gt[6] = {};
    for (const auto& e : list) {
      body_row(e, g);
      for (int i = 0; i < n; ++i) gt[i] += g[i] * lambda_[e.row];
    }
    double* a = acc + uoff_[bb];
    double d[6];
    minv_times(int(bb), gt, d);
    for (int i = 0; i < n; ++i) a[i] -= d[i];
  }
  return true;
}

bool ConstraintSolver::correction(const double* r, double* du) {
  if (!factorize()) return false;
  for (int i = 0; i < m_; ++i) rhs_[i] = r[i];
  if (!solve(rhs_, mu_)) return false;
  apply_GT(mu_, du);
  for (int i = 0; i < nu_; ++i) du[i] = -du[i];
  return true;
}

void ConstraintSolver::capture_offsets(const std::vector<int>& constraints) {
  for (int c : constraints)
    for (int r = 0; r < model_.constraints[c]->rows(); ++r) {
      const int row = row_offset_[c] + r;
      offset0_[row] = rows_[row].phi + offset_[row];
    }
}

void ConstraintSolver::hold(const std::vector<int>& constraints) {
  for (int c : constraints) {
    if (!model_.constraints[c]->holds_where_engaged()) continue;
    for (int r = 0; r < model_.constraints[c]->rows(); ++r) {
      const int row = row_offset_[c] + r;
      held_at_[row] += rows_[row].phi;
      rows_[row].phi = 0;
    }
  }
}

void ConstraintSolver::latch(const EvalContext& ctx) {
  held_.resize(model_.constraints.size());
  for (std::size_t k = 0; k < model_.constraints.size(); ++k) held_[k] = model_.constraints[k]->enabled(ctx);
  latched_ = true;
}

void ConstraintSolver::scale_offsets(double s) {
  for (int i = 0; i < m_; ++i) offset_[i] = s * offset0_[i];
  if (s == 0) std::fill(offset0_.begin(), offset0_.end(), 0.0);
}

double ConstraintSolver::max_abs_phi() const {
  double m = 0;
  for (const auto& r : rows_) m = std::max(m, std::abs(r.phi));
  return m;
}

}  // namespace offdyn

// generalized_alpha's Newton system for one step (the class is in
// generalized_alpha.hpp): the residual, the iteration matrix from coloured
// differences or element blocks, the joints' rows, the iteration itself,
// and the solver state a checkpoint carries.
#include "solvers/generalized_alpha.hpp"

#include <algorithm>
#include <cmath>

namespace offdyn {

void GeneralizedAlpha::count_dropped(System& sys, SolverStats& stats) const {
  for (std::size_t c = 0, k = 0; c < sys.model().constraints.size(); ++c) {
    const auto& con = *sys.model().constraints[c];
    int n = 0;
    for (int r = 0; r < con.rows(); ++r, ++k) n += dropped_[k];
    if (n) stats.redundant_rows.emplace_back(con.name, n);
  }
}

// The state carried from one output interval to the next, after the
// sample of interval j: the step controller's, the accelerations and
// multipliers, the rows left out, and the iteration matrix (reused over
// steps) with the matrix whose pivots it was refactored on
// (SparseLU::restore): a resumed run iterates with the same matrices and
// so gives the same numbers.
std::vector<double> GeneralizedAlpha::checkpoint(std::size_t j) const {
  const bool matrix = h_factored_ > 0;
  const std::size_t nnz = std::size_t(A_.nonZeros());
  std::vector<double> c = {double(j), hw_, speed_, double(rejected_), h_factored_, size_, double(factored_rows_),
                           double(matrix), double(lu_.refactored()), double(nu_), double(m_), double(nnz)};
  for (const auto* v : {&v_, &a_, &vd_, &lam_}) c.insert(c.end(), v->begin(), v->end());
  for (char d : dropped_) c.push_back(d);
  if (matrix) {
    c.insert(c.end(), A_.valuePtr(), A_.valuePtr() + nnz);
    c.insert(c.end(), lu_.pivots().begin(), lu_.pivots().end());
  }
  return c;
}

// Back to the state checkpoint(j) saved (y holds the bodies' state then);
// returns j, or 0 where the checkpoint does not fit the model.
std::size_t GeneralizedAlpha::resume(System& sys, const std::vector<double>& y, const std::vector<double>& c, const OutputTimes& times,
                                     SolverStats& stats) {
  const std::size_t nu = std::size_t(nu_), m = std::size_t(m_), nnz = std::size_t(A_.nonZeros());
  if (c.size() < 12 || c[9] != nu_ || c[10] != m_ || c[11] != double(nnz)) return 0;
  const bool matrix = c[7] != 0;
  if (c.size() != 12 + 3 * nu + 2 * m + (matrix ? 2 * nnz : 0)) return 0;
  const std::size_t j = std::size_t(c[0]);
  if (j == 0 || j >= times.size()) return 0;
  hw_ = c[1], speed_ = c[2], rejected_ = c[3] != 0, h_factored_ = c[4], size_ = c[5];
  factored_rows_ = int(c[6]);
  auto p = c.begin() + 12;
  for (auto* v : {&v_, &a_, &vd_}) v->assign(p, p + nu), p += nu;
  lam_.assign(p, p + m), p += m;
  dropped_.assign(m, 0);
  for (std::size_t k = 0; k < m; ++k) dropped_[k] = char(*p++ != 0);
  count_dropped(sys, stats);
  if (matrix) {
    std::copy(p, p + nnz, A_.valuePtr());
    const std::vector<double> pivots(p + nnz, p + 2 * nnz);
    if (!lu_.restore(A_, pivots, c[8] != 0)) return 0;
  } else {
    h_factored_ = -1;
  }
  // The projection's mass inverse is refreshed at each accepted step.
  if (sys.has_added_mass()) sys.refresh_mass_inverse(times[j], y.data());
  return j;
}

// Structure of the Newton system: colours of the dq columns and the
// pattern (shared with the static solver).
// With analytic element Jacobians, the differences leave those elements
// out and jacobian() adds their blocks.
void GeneralizedAlpha::setup(System& sys) {
  NewtonPattern P(sys, what_);
  nu_ = P.nu, m_ = P.m;
  row_entries_.clear();
  if (what_ == Differenced::Nothing)  // where the constraint rows' dq entries are
    for (int k = 0; k < m_; ++k)
      for (int side = 0; side < 2; ++side) {
        RowEntry e;
        e.row = k, e.side = side;
        e.body = side ? P.row_bodies[k].second : P.row_bodies[k].first;
        if (P.uoff[e.body] < 0) continue;
        for (int i = 0; i < P.ncoord[e.body]; ++i) e.index[i] = P.value_index(nu_ + k, P.uoff[e.body] + i);
        row_entries_.push_back(e);
      }
  use_analytic_ = P.analytic;
  groups_ = std::move(P.groups);
  col_rows_ = std::move(P.col_rows);
  index_ = std::move(P.index);
  diag_ = std::move(P.diag);
  uoff_ = std::move(P.uoff);
  ncoord_ = std::move(P.ncoord);
  A_ = std::move(P.A);
  tangent_.assign(uoff_.size(), Mat3::Identity());
  unit_.assign(m_, 0.0);
  gt_.assign(nu_, 0.0);
  ytrial_.resize(sys.size());
}

void GeneralizedAlpha::residual(System& sys, const std::vector<double>& y, double t1, double h, std::vector<double>& r) {
  ++residuals_;
  step_state(h);
  set_state(sys, ytrial_, y, h);
  sys.static_forces(t1, ytrial_.data(), r.data(), false);  // r = f, then the residual below
  const Model& model = sys.model();
  for (std::size_t b = 0; b < model.bodies.size(); ++b) {
    const BodyDef& body = model.bodies[b];
    if (!body.dynamic()) continue;
    const int o = sys.velocity_offset(int(b));
    for (int i = 0; i < 3; ++i) r[o + i] = body.mass * vd1_[o + i] - r[o + i];
    if (body.kind != BodyKind::Rigid) continue;
    const Vec3 w(v1_[o + 3], v1_[o + 4], v1_[o + 5]), wd(vd1_[o + 3], vd1_[o + 4], vd1_[o + 5]);
    const Vec3 rot = body.inertia * wd + w.cross(body.inertia * w);
    for (int i = 0; i < 3; ++i) r[o + 3 + i] = rot[i] - r[o + 3 + i];
  }
  sys.add_added_mass_times(vd1_.data(), r.data());  // fluid added mass (Morison)
  if (m_) {
    ConstraintSolver* cs = sys.constraint_solver();
    cs->evaluate(sys.context(t1));
    cs->transpose_times(x_.data() + nu_, gt_.data());
    for (int i = 0; i < nu_; ++i) r[i] += gt_[i];
    const double s = 1 / (beta_ * h * h);
    // A switched-off row (ConstraintSolver::set_enabled, a released guide) reads lambda_k = 0.
    for (int k = 0; k < m_; ++k) r[nu_ + k] = row_on(cs, k) ? s * cs->row_data()[k].phi : x_[nu_ + k];
  }
}

// The analytic part: the residual's force rows are M vd - f + ..., with
// dq = h x (q_n exp(h x) for rotations) and dv/dx = gamma/beta, so they get
// -(h K T(h x_j) + (gamma/beta) C): T the right Jacobian of SO(3)'s exp at
// rigid body j's rotation increment h x_j (the tangent map from x to the
// body-axes rotation that K is taken against), so the matrix is exact.
bool GeneralizedAlpha::jacobian(System& sys, const std::vector<double>& y, double t1, double h, SolverStats& stats) {
  if (what_ == Differenced::Nothing) return element_jacobian(sys, y, t1, h);
  std::fill(A_.valuePtr(), A_.valuePtr() + A_.nonZeros(), 0.0);  // differences fill only their rows
  sys.skip_analytic(use_analytic_);
  residual(sys, y, t1, h, r_);
  ++stats.jacobian_evaluations;
  for (const auto& cols : groups_) {
    for (int c : cols) x_[c] += eps_;
    residual(sys, y, t1, h, rp_);
    ++stats.jacobian_evaluations;
    for (int c : cols) {
      x_[c] -= eps_;
      for (std::size_t k = 0; k < col_rows_[c].size(); ++k)
        A_.valuePtr()[index_[c][k]] = (rp_[col_rows_[c][k]] - r_[col_rows_[c][k]]) / eps_;
    }
  }
  sys.skip_analytic(false);
  if (use_analytic_) {
    iterate_state(sys, y, h);
    PatternSink sink(uoff_, ncoord_, A_, -h, -gamma_ / beta_, &tangent_);
    sys.load_jacobian(t1, ytrial_.data(), sink);
  }
  if (m_) {  // the constraint rows at the current iterate
    residual(sys, y, t1, h, r_);
    ++stats.jacobian_evaluations;
    multiplier_columns(sys);
  }
  factored_rows_ = enabled_rows(sys);
  return lu_.factor(A_);
}

// The state at the current iterate (ytrial_, v1_) and the tangent map
// T(h x_j) of each rigid body's rotation increment, for the blocks.
void GeneralizedAlpha::iterate_state(const System& sys, const std::vector<double>& y, double h) {
  step_state(h);
  set_state(sys, ytrial_, y, h);
  for (std::size_t b = 0; b < uoff_.size(); ++b)
    if (ncoord_[b] == 6) tangent_[b] = so3_right_jacobian(h * Vec3(x_[uoff_[b] + 3], x_[uoff_[b] + 4], x_[uoff_[b] + 5]));
}

// d(G^T lambda)/d lambda_k = G^T e_k at the last constraint evaluation; a
// switched-off row reads lambda_k = 0.
void GeneralizedAlpha::multiplier_columns(System& sys) {
  for (int k = 0; k < m_; ++k) {
    unit_[k] = 1;
    sys.constraint_solver()->transpose_times(unit_.data(), gt_.data());
    unit_[k] = 0;
    const int col = nu_ + k;
    const bool on = row_on(sys.constraint_solver(), k);
    for (std::size_t j = 0; j < col_rows_[col].size(); ++j)
      A_.valuePtr()[index_[col][j]] = on || !dropped_[k] ? gt_[col_rows_[col][j]] : 0.0;
    A_.valuePtr()[diag_[col]] = on ? 0.0 : 1.0;
  }
}

// `jacobian: "elements"`: the whole matrix from blocks, no residuals.
// With ca = (1 - am) / ((1 - af) beta h) = d vd/dx and cv = gamma / beta =
// dv/dx, a body's force rows get
//   ca (M + Ma) + cv (w x I - (I w) x)   (inertia, gyroscopic; Ma in
//                                         velocity coordinates, its turn
//                                         with the body, ~Ma a h, left out)
//   - h K T - cv C                       (every element and joint,
//                                         System::load_all_jacobians)
// and a constraint row Phi / (beta h^2) gets G T / (beta h) on the dq of its
// bodies (dq = h T x, G in velocity coordinates), T the tangent map of the
// rotation increment as in jacobian().
bool GeneralizedAlpha::element_jacobian(System& sys, const std::vector<double>& y, double t1, double h) {
  double* values = A_.valuePtr();
  std::fill(values, values + A_.nonZeros(), 0.0);
  iterate_state(sys, y, h);
  const double cv = gamma_ / beta_, ca = (1 - am_) / ((1 - af_) * beta_ * h);
  PatternSink loads(uoff_, ncoord_, A_, -h, -cv, &tangent_);
  sys.load_all_jacobians(t1, ytrial_.data(), x_.data() + nu_, loads);
  PatternSink inertia(uoff_, ncoord_, A_, 0.0, 1.0);
  const Model& model = sys.model();
  for (std::size_t b = 0; b < model.bodies.size(); ++b) {
    const BodyDef& body = model.bodies[b];
    if (uoff_[b] < 0) continue;
    Mat6 B = Mat6::Zero();
    if (const Mat6* Ma = sys.added_mass_block(int(b))) B = ca * *Ma;
    B.topLeftCorner<3, 3>().diagonal().array() += ca * body.mass;
    if (body.kind == BodyKind::Rigid) {
      const Vec3 w(v1_[uoff_[b] + 3], v1_[uoff_[b] + 4], v1_[uoff_[b] + 5]);
      B.bottomRightCorner<3, 3>() += ca * body.inertia + cv * (skew(w) * body.inertia - skew(body.inertia * w));
    }
    inertia.add(int(b), int(b), Mat6::Zero(), B);
  }
  if (m_) {
    const ConstraintSolver* cs = sys.constraint_solver();
    const std::vector<BodyKin>& kin = sys.workspace().kin;
    for (const RowEntry& e : row_entries_) {
      if (!row_on(cs, e.row)) continue;
      const ConstraintRow& row = cs->row_data()[e.row];
      const double* J = e.side ? row.J2 : row.J1;
      for (int i = 0; i < 3; ++i) values[e.index[i]] = J[i] / (beta_ * h);
      if (ncoord_[e.body] < 6) continue;
      // omega in body axes: d/d(omega_body) = J_omega R; then the tangent map.
      const Vec3 g = tangent_[e.body].transpose() * (kin[e.body].R.transpose() * Vec3(J[3], J[4], J[5]));
      for (int i = 0; i < 3; ++i) values[e.index[3 + i]] = g[i] / (beta_ * h);
    }
    multiplier_columns(sys);
  }
  factored_rows_ = enabled_rows(sys);
  return lu_.factor(A_);
}

// Rows switched on at the last evaluation: when a guide lets go within a
// step, the factored matrix no longer matches and Newton asks for a new one.
int GeneralizedAlpha::enabled_rows(System& sys) const {
  int on = 0;
  for (int k = 0; k < m_; ++k) on += sys.constraint_solver()->row_enabled(k);
  return on;
}

// Modified Newton: the matrix is kept over steps while the corrections
// contract fast. Their ratio theta estimates the contraction rate; when it
// says that more than kStaleAhead further iterations would be needed with
// a matrix from earlier steps that contracts slower than kStaleTheta (a
// node touching or leaving the seabed, motion since the matrix was made),
// or more than kFreshAhead otherwise (a tight tolerance needs several
// iterations even with an exact matrix, and a new one would not save
// them), the matrix is rebuilt at the current iterate, up to
// kMaxRefreshes times per step. A matrix from the first step alone converged at
// theta ~ 0.86 on the line of bench/scenes/line_heave.json, and not at all
// once touchdown nodes landed.
bool GeneralizedAlpha::newton(System& sys, const std::vector<double>& y, double t1, double h, SolverStats& stats) {
  const int n = nu_ + m_;
  double prev = 0;
  int refreshes = 0;
  for (int it = 0; it < kMaxIterations; ++it) {
    residual(sys, y, t1, h, r_);
    if (m_ && enabled_rows(sys) != factored_rows_) {  // a guide let go: the matrix must know
      if (refreshes == kMaxRefreshes || !refresh(sys, y, t1, h, stats)) return false;
      ++refreshes;
      continue;
    }
    for (int i = 0; i < n; ++i) r_[i] = -r_[i];
    if (!lu_.solve(r_.data())) return false;
    // Converged when the accelerations a_{n+1} = (dq - ...)/(beta h) have settled:
    // a tolerance on the position correction alone would let the
    // accelerations err by tol/(beta h^2).
    double norm = 0, amax = 0;
    for (int i = 0; i < n; ++i) x_[i] += r_[i];
    for (int i = 0; i < nu_; ++i) amax = std::max(amax, std::abs(a_[i]));
    for (int i = 0; i < nu_; ++i) norm = std::max(norm, std::abs(r_[i]) / (beta_ * h) / (tol_ * (1 + amax)));
    if (!std::isfinite(norm)) return false;
    const double theta = prev > 0 ? norm / prev : 0;
    prev = norm;
    // Converged when this correction is below the tolerance, or when the
    // iteration is estimated to be that close to its limit with a safety
    // factor: a contracting iteration is still about theta / (1 - theta)
    // times its last correction away (Hairer & Wanner's stopping test,
    // IV.8, with their kappa ~0.1). With a fresh matrix theta is ~0.01,
    // so the second correction usually ends the step; the correction test
    // alone cost a third residual in two steps of three on the line of
    // bench/scenes/line_heave.json. (theta >= 1 below the tolerance is
    // round-off, not divergence.)
    const bool contracts = theta > 0 && theta < 1;
    const double left = contracts ? norm * theta / (1 - theta) : INFINITY;
    const bool close = (theta > 0.5 && theta < 1 ? left < 1 : norm < 1) || left < kSafety;
    if (close && constraints_met(sys, y, t1, h)) return true;
    const bool cheap = what_ == Differenced::Nothing;  // matrices of element blocks
    const double ahead = refreshes || fresh_ || !cheap || theta < kStaleTheta ? kFreshAhead : kStaleAhead;
    const bool slow = theta >= 1 || (theta > 0 && std::log(norm) > ahead * -std::log(theta));
    if (slow) {
      if (refreshes == kMaxRefreshes || !refresh(sys, y, t1, h, stats)) return false;
      ++refreshes;
    }
  }
  return false;
}

// The joints at the current iterate: kinematics and constraint rows only
// (a full residual here, discarded on success, was a fifth of a step's cost).
bool GeneralizedAlpha::constraints_met(System& sys, const std::vector<double>& y, double t1, double h) {
  if (!m_) return true;
  step_state(h);
  set_state(sys, ytrial_, y, h);
  sys.update_kinematics(t1, ytrial_.data());
  ConstraintSolver* cs = sys.constraint_solver();
  cs->evaluate(sys.context(t1));
  double phi = 0;
  for (int k = 0; k < m_; ++k)
    phi = std::max(phi, cs->row_enabled(k) ? std::abs(cs->row_data()[k].phi) : std::abs(x_[nu_ + k]) * beta_ * h * h);
  return phi < 1e-10 * size_;
}

}  // namespace offdyn

// The GGL residual of `idas` and its iteration matrix: coloured finite
// differences for the bodies' states, analytic multiplier columns, and the
// rank-revealing QR that finds redundant joint rows (see solvers/idas.cpp).
#include "solvers/idas_residual.hpp"

#include <algorithm>
#include <cmath>
#include <set>

#include "engine/jacobian.hpp"
#include "engine/redundant_rows.hpp"

namespace offdyn::ggl {
namespace {

namespace rl = rigid_layout;
namespace pl = point_layout;

Quat unit_quat(const double* p) {
  Quat q(p[0], p[1], p[2], p[3]);
  q.normalize();
  return q;
}

}  // namespace

GglResidual::GglResidual(System& sys)
    : sys_(sys), cs_(sys.constraint_solver()), model_(sys.model()), ns_(sys.size()), nu_(sys.velocity_size()),
      m_(cs_ ? cs_->rows() : 0), n_(ns_ + 2 * m_) {
  f_.assign(nu_, 0), u_ = ud_ = gl_ = gm_ = mom_ = wq_ = f_;
  Yt_.assign(n_, 0), Ypt_ = F0_ = Fp_ = Yt_;
  const auto& bodies = model_.bodies;
  const int nb = int(bodies.size());
  // Bodies whose residual rows a body's positions reach: its own, those its
  // force elements touch, and its joint partners (G depends on both bodies).
  // Its velocities reach fewer: its own position rows, the momentum rows of
  // the bodies its force elements touch, and its joints' velocity rows.
  std::vector<std::set<int>> adj = force_adjacency(model_);
  auto link = [&](const std::vector<int>& bs) { link_bodies(adj, bs); };
  const std::vector<std::set<int>> force_adj = adj;
  auto npos = [&](int b) { return bodies[b].kind == BodyKind::Rigid ? 7 : 3; };  // r (and p) slots first
  std::vector<std::vector<int>> crows(nb);  // constraint rows touching each body
  for (const auto& c : model_.constraints) {
    link({c->body1, c->body2});
    for (int r = 0; r < c->rows(); ++r) {
      const int k = int(row_bodies_.size());
      row_bodies_.push_back({c->body1, c->body2});
      crows[c->body1].push_back(k);
      if (c->body2 != c->body1) crows[c->body2].push_back(k);
    }
  }
  std::vector<std::vector<int>> rows_of(nb);
  for (int c = 0; c < nb; ++c) {
    if (!bodies[c].dynamic()) continue;
    std::vector<int>& rows = rows_of[c];
    for (int b : adj[c])
      for (int i = 0; i < bodies[b].state_size(); ++i) rows.push_back(bodies[b].state_offset + i);
    for (int k : crows[c]) rows.push_back(ns_ + k), rows.push_back(ns_ + m_ + k);
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
  }
  // Greedy colouring: bodies whose row sets are disjoint are perturbed together.
  std::vector<int> colour(nb, -1);
  std::vector<std::vector<char>> used;  // rows taken, per colour
  int ncol = 0;
  for (int c = 0; c < nb; ++c) {
    if (!bodies[c].dynamic()) continue;
    int k = 0;
    for (;; ++k) {
      if (k == int(used.size())) used.emplace_back(n_, 0);
      bool clash = false;
      for (int r : rows_of[c])
        if (used[k][r]) {
          clash = true;
          break;
        }
      if (!clash) break;
    }
    colour[c] = k;
    for (int r : rows_of[c]) used[k][r] = 1;
    ncol = std::max(ncol, k + 1);
  }
  col_rows_.assign(n_, {});
  for (int c = 0; c < nb; ++c) {
    if (!bodies[c].dynamic()) continue;
    std::vector<int> vel_rows;
    for (int i = 0; i < npos(c); ++i) vel_rows.push_back(bodies[c].state_offset + i);
    for (int b : force_adj[c])
      if (bodies[b].dynamic())
        for (int i = npos(b); i < bodies[b].state_size(); ++i) vel_rows.push_back(bodies[b].state_offset + i);
    for (int k : crows[c]) vel_rows.push_back(ns_ + k);
    std::sort(vel_rows.begin(), vel_rows.end());
    for (int i = 0; i < bodies[c].state_size(); ++i)
      col_rows_[bodies[c].state_offset + i] = i < npos(c) ? rows_of[c] : vel_rows;
  }
  // Multiplier columns: lambda_k in the momentum rows, mu_k in the position
  // rows of the row's dynamic bodies, and the diagonal (a disabled row).
  for (int k = 0; k < m_; ++k) {
    std::vector<int> lr{ns_ + k}, mr{ns_ + m_ + k};
    for (int b : {row_bodies_[k].first, row_bodies_[k].second}) {
      const BodyDef& body = bodies[b];
      if (!body.dynamic()) continue;
      const int o = body.state_offset;
      if (body.kind == BodyKind::Rigid) {
        for (int i = 0; i < 3; ++i) lr.push_back(o + rl::v + i), lr.push_back(o + rl::w + i);
        for (int i = 0; i < 7; ++i) mr.push_back(o + rl::r + i);  // r and p
      } else {
        for (int i = 0; i < 3; ++i) lr.push_back(o + pl::v + i), mr.push_back(o + pl::r + i);
      }
    }
    for (auto* v : {&lr, &mr}) {
      std::sort(v->begin(), v->end());
      v->erase(std::unique(v->begin(), v->end()), v->end());
    }
    col_rows_[ns_ + k] = lr;
    col_rows_[ns_ + m_ + k] = mr;
  }
  std::vector<Eigen::Triplet<double>> trip;
  for (int col = 0; col < n_; ++col) {
    for (int r : col_rows_[col]) trip.emplace_back(r, col, 0.0);
    trip.emplace_back(col, col, 0.0);  // KLU wants the diagonal in the pattern
  }
  J_.resize(n_, n_);
  J_.setFromTriplets(trip.begin(), trip.end());
  J_.makeCompressed();
  col_index_.assign(n_, {});
  for (int col = 0; col < n_; ++col)
    for (int r : col_rows_[col]) col_index_[col].push_back(value_index(r, col));
  for (int k = 0; k < ncol; ++k)
    for (int j = 0; j < 13; ++j) {
      std::vector<int> cols;
      for (int c = 0; c < nb; ++c)
        if (colour[c] == k && j < bodies[c].state_size()) cols.push_back(bodies[c].state_offset + j);
      if (!cols.empty()) groups_.push_back(cols);
    }
}

int GglResidual::body_row(const double* J, int b, double g[6]) const {
  for (int i = 0; i < 3; ++i) g[i] = J[i];
  if (model_.bodies[b].kind != BodyKind::Rigid) return 3;
  // omega is in body axes: d/d(omega_body) = J_omega_world R.
  const Vec3 jb = sys_.workspace().kin[b].R.transpose() * Vec3(J[3], J[4], J[5]);
  for (int i = 0; i < 3; ++i) g[3 + i] = jb[i];
  return 6;
}

bool GglResidual::residual(double t, const double* Y, const double* Yp, double* F) {
  ++evaluations_;
  sys_.static_forces(t, Y, f_.data());  // kinematics of Y, loads, added mass
  sys_.get_velocities(Y, u_.data());
  sys_.get_velocities(Yp, ud_.data());
  const double* lam = Y + ns_;
  const double* mu = Y + ns_ + m_;
  if (m_) {
    cs_->evaluate(sys_.context(t));
    cs_->transpose_times(lam, gl_.data());
    cs_->transpose_times(mu, gm_.data());
  }
  // Momentum: M u' + gyroscopic - f + G^T lambda (+ Ma u'), velocity coordinates.
  const auto& bodies = model_.bodies;
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    const BodyDef& body = bodies[b];
    if (!body.dynamic()) continue;
    const int o = sys_.velocity_offset(int(b));
    for (int i = 0; i < 3; ++i) mom_[o + i] = body.mass * ud_[o + i] - f_[o + i] + gl_[o + i];
    if (body.kind != BodyKind::Rigid) continue;
    const Vec3 w(u_[o + 3], u_[o + 4], u_[o + 5]), wd(ud_[o + 3], ud_[o + 4], ud_[o + 5]);
    const Vec3 rot = body.inertia * wd + w.cross(body.inertia * w);
    for (int i = 0; i < 3; ++i) mom_[o + 3 + i] = rot[i] - f_[o + 3 + i] + gl_[o + 3 + i];
  }
  sys_.add_added_mass_times(ud_.data(), mom_.data());
  // Positions: q' minus the rate of q along u + G^T mu; the momentum rows in the velocity slots.
  for (std::size_t b = 0; b < bodies.size(); ++b) {
    const BodyDef& body = bodies[b];
    if (!body.dynamic()) continue;
    const int o = sys_.velocity_offset(int(b)), so = body.state_offset;
    const double* sp = Yp + so;
    double* r = F + so;
    if (body.kind == BodyKind::PointMass) {
      for (int i = 0; i < 3; ++i) r[pl::r + i] = sp[pl::r + i] - u_[o + i] - gm_[o + i], r[pl::v + i] = mom_[o + i];
      continue;
    }
    for (int i = 0; i < 3; ++i) r[rl::r + i] = sp[rl::r + i] - u_[o + i] - gm_[o + i];
    const Quat q = unit_quat(Y + so + rl::p);
    const Quat pd = q * Quat(0, u_[o + 3] + gm_[o + 3], u_[o + 4] + gm_[o + 4], u_[o + 5] + gm_[o + 5]);
    r[rl::p] = sp[rl::p] - 0.5 * pd.w();
    r[rl::p + 1] = sp[rl::p + 1] - 0.5 * pd.x();
    r[rl::p + 2] = sp[rl::p + 2] - 0.5 * pd.y();
    r[rl::p + 3] = sp[rl::p + 3] - 0.5 * pd.z();
    for (int i = 0; i < 3; ++i) r[rl::v + i] = mom_[o + i], r[rl::w + i] = mom_[o + 3 + i];
  }
  if (m_) {
    const auto& rows = cs_->row_data();
    double* fl = F + ns_;
    double* fm = F + ns_ + m_;
    if (!ic_) {
      cs_->velocity_residual(u_.data(), fl);  // G u + rate
      for (int k = 0; k < m_; ++k) fm[k] = rows[k].phi;
    } else {
      cs_->velocity_residual(ud_.data(), fl);  // G u' + rate
      for (int k = 0; k < m_; ++k) fl[k] -= rows[k].rate + rows[k].gamma;
      // The velocity implied by q': v = r', omega = 2 (conj(p) (x) p') for a rigid body.
      for (std::size_t b = 0; b < bodies.size(); ++b) {
        const BodyDef& body = bodies[b];
        if (!body.dynamic()) continue;
        const int o = sys_.velocity_offset(int(b)), so = body.state_offset;
        for (int i = 0; i < 3; ++i) wq_[o + i] = Yp[so + i];
        if (body.kind != BodyKind::Rigid) continue;
        const double* pp = Yp + so + rl::p;
        const Quat w = unit_quat(Y + so + rl::p).conjugate() * Quat(pp[0], pp[1], pp[2], pp[3]);
        wq_[o + 3] = 2 * w.x(), wq_[o + 4] = 2 * w.y(), wq_[o + 5] = 2 * w.z();
      }
      cs_->velocity_residual(wq_.data(), fm);
    }
    for (int k = 0; k < m_; ++k)
      if (!active(k)) fl[k] = lam[k], fm[k] = mu[k];
  }
  for (int i = 0; i < n_; ++i)
    if (!std::isfinite(F[i])) return false;
  return true;
}

std::vector<std::pair<std::string, int>> GglResidual::redundant_joints() const {
  std::vector<std::pair<std::string, int>> out;
  int k = 0;
  for (const auto& c : model_.constraints) {
    int n = 0;
    for (int r = 0; r < c->rows(); ++r, ++k) n += redundant_[k] ? 1 : 0;
    if (n) out.emplace_back(c->name, n);
  }
  return out;
}

int GglResidual::find_redundant_rows(double t, const double* y) {
  redundant_ = dependent_rows(sys_, t, y);
  return int(std::count(redundant_.begin(), redundant_.end(), 1));
}

void GglResidual::copy_pattern(SUNMatrix A) const {
  sunindextype* colptr = SUNSparseMatrix_IndexPointers(A);
  sunindextype* rowval = SUNSparseMatrix_IndexValues(A);
  for (int c = 0; c <= n_; ++c) colptr[c] = J_.outerIndexPtr()[c];
  for (long k = 0; k < J_.nonZeros(); ++k) rowval[k] = J_.innerIndexPtr()[k];
}

bool GglResidual::jacobian(double t, double cj, const double* Y, const double* Yp, SUNMatrix A) {
  ++jacobians_;
  double* val = J_.valuePtr();
  std::fill(val, val + J_.nonZeros(), 0.0);
  if (!residual(t, Y, Yp, F0_.data())) return false;
  // Multiplier columns, analytic at the base point (the residual is linear in lambda and mu).
  const auto& bodies = model_.bodies;
  for (int k = 0; k < m_; ++k) {
    const int cl = ns_ + k, cm = ns_ + m_ + k;
    if (!active(k)) {
      val[value_index(cl, cl)] = 1;
      val[value_index(cm, cm)] = 1;
      continue;
    }
    const ConstraintRow& row = cs_->row_data()[k];
    for (int side = 0; side < 2; ++side) {
      const int b = side == 0 ? row_bodies_[k].first : row_bodies_[k].second;
      const BodyDef& body = bodies[b];
      if (!body.dynamic()) continue;
      double g[6];
      body_row(side == 0 ? row.J1 : row.J2, b, g);
      const int so = body.state_offset;
      if (body.kind == BodyKind::PointMass) {
        for (int i = 0; i < 3; ++i) {
          val[value_index(so + pl::v + i, cl)] += g[i];
          val[value_index(so + pl::r + i, cm)] -= g[i];
        }
        continue;
      }
      for (int i = 0; i < 3; ++i) {
        val[value_index(so + rl::v + i, cl)] += g[i];
        val[value_index(so + rl::w + i, cl)] += g[3 + i];
        val[value_index(so + rl::r + i, cm)] -= g[i];
      }
      const Quat pd = unit_quat(Y + so + rl::p) * Quat(0, g[3], g[4], g[5]);
      val[value_index(so + rl::p, cm)] -= 0.5 * pd.w();
      val[value_index(so + rl::p + 1, cm)] -= 0.5 * pd.x();
      val[value_index(so + rl::p + 2, cm)] -= 0.5 * pd.y();
      val[value_index(so + rl::p + 3, cm)] -= 0.5 * pd.z();
    }
  }
  // State columns: coloured differences of F(Y + h e, Y' + cj h e).
  std::copy(Y, Y + n_, Yt_.begin());
  std::copy(Yp, Yp + n_, Ypt_.begin());
  for (const auto& cols : groups_) {
    for (int c : cols) {
      const double h = 1e-7 * std::max(1.0, std::abs(Y[c]));
      Yt_[c] = Y[c] + h;
      Ypt_[c] = Yp[c] + cj * (Yt_[c] - Y[c]);
    }
    if (!residual(t, Yt_.data(), Ypt_.data(), Fp_.data())) return false;
    for (int c : cols) {
      const double h = Yt_[c] - Y[c];
      for (std::size_t k = 0; k < col_rows_[c].size(); ++k) {
        const int r = col_rows_[c][k];
        val[col_index_[c][k]] = (Fp_[r] - F0_[r]) / h;
      }
      Yt_[c] = Y[c], Ypt_[c] = Yp[c];
    }
  }
  if (A) {  // IDAS zeroes the matrix, pattern included, before each call
    copy_pattern(A);
    std::copy(val, val + J_.nonZeros(), SUNSparseMatrix_Data(A));
  }
  return true;
}

}  // namespace offdyn::ggl

#include "engine/redundant_rows.hpp"
#include "engine/planar.hpp"

#include <Eigen/Sparse>
#include <Eigen/SparseQR>
#include <algorithm>
#include <cmath>

namespace offdyn {

std::vector<char> dependent_rows(System& sys, double t, const double* y) {
  ConstraintSolver* cs = sys.constraint_solver();
  const int m = cs ? cs->rows() : 0;
  std::vector<char> out(m, 0);
  if (!m) return out;
  const Model& model = sys.model();
  sys.update_kinematics(t, y);
  cs->evaluate(sys.context(t));
  std::vector<std::pair<int, int>> bodies;  // per row
  std::vector<char> plane;                  // per row: of the plane (engine/planar.hpp)
  for (const auto& c : model.constraints)
    for (int r = 0; r < c->rows(); ++r) bodies.push_back({c->body1, c->body2}), plane.push_back(c->type == "planar");
  // A planar model's plane is never taken out: its rows hold every body,
  // whichever joint a later stage releases. The joints' rows are compared
  // with what the plane leaves free: their parts along n (translation) and
  // about the in-plane axes (rotation) are taken off, and a row with nothing
  // left (a hinge's rows that keep its axis on n) is dependent.
  const Vec3 pn = planar_normal(model);
  const bool planar = !pn.isZero();
  std::vector<Eigen::Triplet<double>> trip;
  for (int k = 0; k < m; ++k) {
    if (plane[k]) continue;
    const ConstraintRow& row = cs->row_data()[k];
    const std::size_t first = trip.size();
    double norm = 0, raw = 0;
    for (int side = 0; side < 2; ++side) {
      const int b = side == 0 ? bodies[k].first : bodies[k].second;
      const BodyDef& body = model.bodies[b];
      if (!body.dynamic()) continue;
      const double* J = side == 0 ? row.J1 : row.J2;
      Vec3 jv(J[0], J[1], J[2]), jw(J[3], J[4], J[5]);
      raw += jv.squaredNorm() + jw.squaredNorm();
      if (planar) jv -= pn * pn.dot(jv), jw = pn * pn.dot(jw);
      double g[6] = {jv[0], jv[1], jv[2], 0, 0, 0};
      int n = 3;
      if (body.kind == BodyKind::Rigid) {  // omega in body axes: d/d(omega_body) = J_omega_world R
        const Vec3 jb = sys.workspace().kin[b].R.transpose() * jw;
        g[3] = jb[0], g[4] = jb[1], g[5] = jb[2], n = 6;
      }
      for (int i = 0; i < n; ++i)
        if (g[i] != 0) trip.emplace_back(sys.velocity_offset(b) + i, k, g[i]), norm += g[i] * g[i];
    }
    if (planar && norm <= 1e-18 * raw) {  // round-off of the projection: nothing left
      trip.resize(first);
      continue;
    }
    for (std::size_t j = first; j < trip.size(); ++j)
      trip[j] = Eigen::Triplet<double>(trip[j].row(), trip[j].col(), trip[j].value() / std::sqrt(norm));
  }
  Eigen::SparseMatrix<double> GT(sys.velocity_size(), m);
  GT.setFromTriplets(trip.begin(), trip.end());
  GT.makeCompressed();
  Eigen::SparseQR<Eigen::SparseMatrix<double>, Eigen::COLAMDOrdering<int>> qr;
  qr.setPivotThreshold(1e-9);
  qr.compute(GT);
  if (qr.info() != Eigen::Success) return out;
  // SparseQR moves the columns with a negligible pivot behind the first rank().
  const auto& perm = qr.colsPermutation().indices();
  for (int j = int(qr.rank()); j < m; ++j) out[perm[j]] = 1;
  for (int k = 0; k < m; ++k)
    if (plane[k]) out[k] = 0;
  return out;
}

FreedomCount count_freedoms(System& sys, double t, const double* y) {
  FreedomCount c;
  c.coordinates = sys.velocity_size();
  const ConstraintSolver* cs = sys.constraint_solver();
  c.rows = cs ? cs->rows() : 0;
  const std::vector<char> dep = dependent_rows(sys, t, y);
  c.independent_rows = c.rows - int(std::count(dep.begin(), dep.end(), 1));
  for (const auto& con : sys.model().constraints)
    if (con->type == "planar") c.planar_rows += con->rows();
  return c;
}

}  // namespace offdyn

#include "solvers/newton_pattern.hpp"

#include <algorithm>
#include <set>
#include <stdexcept>

#include "engine/jacobian.hpp"

namespace offdyn {

namespace {
int coordinates(const BodyDef& b) { return b.kind == BodyKind::Rigid ? 6 : 3; }
}  // namespace

NewtonPattern::NewtonPattern(System& sys, Differenced differenced) : what(differenced) {
  const Model& model = sys.model();
  nu = sys.velocity_size();
  m = sys.constraint_solver() ? sys.constraint_solver()->rows() : 0;
  n = nu + m;
  analytic = what == Differenced::NonAnalytic && sys.has_analytic_jacobians();
  const int nb = int(model.bodies.size());
  uoff.assign(nb, -1), ncoord.assign(nb, 0);
  for (int b = 0; b < nb; ++b)
    if (model.bodies[b].dynamic()) uoff[b] = sys.velocity_offset(b), ncoord[b] = coordinates(model.bodies[b]);
  // Bodies whose force rows a body's dq reaches: all of them (the pattern)
  // and those that the differences must find (without the analytic elements).
  std::vector<std::set<int>> full = force_adjacency(model), adj = force_adjacency(model, analytic);
  auto link = [&](const std::vector<int>& bs) { link_bodies(adj, bs), link_bodies(full, bs); };
  std::vector<std::vector<int>> crows(nb);  // constraint rows touching each body
  row_bodies.assign(m, {0, 0});
  int row = 0;
  for (const auto& c : model.constraints) {
    link({c->body1, c->body2});
    for (int r = 0; r < c->rows(); ++r, ++row) {
      crows[c->body1].push_back(nu + row), crows[c->body2].push_back(nu + row);
      row_bodies[row] = {c->body1, c->body2};
    }
  }
  auto force_rows = [&](int b, std::set<int>& rows) {
    if (!model.bodies[b].dynamic()) return;
    for (int i = 0; i < coordinates(model.bodies[b]); ++i) rows.insert(sys.velocity_offset(b) + i);
  };
  std::vector<std::vector<int>> rows_of(nb), pattern_rows(nb);
  for (int c = 0; c < nb; ++c) {
    if (!model.bodies[c].dynamic()) continue;
    std::set<int> rows;
    for (int b : adj[c]) force_rows(b, rows);
    rows.insert(crows[c].begin(), crows[c].end());
    rows_of[c].assign(rows.begin(), rows.end());
    for (int b : full[c]) force_rows(b, rows);
    pattern_rows[c].assign(rows.begin(), rows.end());
  }
  // Greedy colouring: a body takes the first colour none of whose rows it reaches.
  std::vector<int> colour(nb, -1);
  std::vector<std::vector<char>> taken;  // per colour, rows already reached
  for (int c = 0; c < nb; ++c) {
    if (!model.bodies[c].dynamic()) continue;
    int k = 0;
    for (;; ++k) {
      if (k == int(taken.size())) taken.emplace_back(n, 0);
      bool clash = false;
      for (int r : rows_of[c]) clash |= taken[k][r] != 0;
      if (!clash) break;
    }
    colour[c] = k;
    for (int r : rows_of[c]) taken[k][r] = 1;
  }
  if (what == Differenced::Nothing) taken.clear();
  col_rows.assign(n, {});
  std::vector<Eigen::Triplet<double>> trip;
  for (int c = 0; c < nb; ++c) {
    if (!model.bodies[c].dynamic() || what == Differenced::Nothing) continue;
    for (int i = 0; i < coordinates(model.bodies[c]); ++i) col_rows[sys.velocity_offset(c) + i] = rows_of[c];
  }
  for (std::size_t k = 0; k < taken.size(); ++k)
    for (int i = 0; i < 6; ++i) {
      std::vector<int> cols;
      for (int c = 0; c < nb; ++c)
        if (colour[c] == int(k) && i < coordinates(model.bodies[c])) cols.push_back(sys.velocity_offset(c) + i);
      if (!cols.empty()) groups.push_back(cols);
    }
  for (int k = 0; k < m; ++k) {  // multiplier columns: force rows of the constraint's dynamic bodies
    std::set<int> rows;
    force_rows(row_bodies[k].first, rows);
    force_rows(row_bodies[k].second, rows);
    col_rows[nu + k].assign(rows.begin(), rows.end());
  }
  for (int c = 0; c < nb; ++c)  // the analytic couplings too
    for (int i = 0; i < ncoord[c]; ++i)
      for (int r : pattern_rows[c]) trip.emplace_back(r, uoff[c] + i, 0.0);
  for (int col = 0; col < n; ++col) {
    for (int r : col_rows[col]) trip.emplace_back(r, col, 0.0);
    trip.emplace_back(col, col, 0.0);  // KLU wants the diagonal; a switched-off row puts 1 there
  }
  A.resize(n, n);
  A.setFromTriplets(trip.begin(), trip.end());  // duplicates (the diagonal) are summed: all zero
  A.makeCompressed();
  index.assign(n, {});
  diag.assign(n, 0);
  for (int col = 0; col < n; ++col) {
    for (int r : col_rows[col]) index[col].push_back(value_index(r, col));
    diag[col] = value_index(col, col);
  }
}

void PatternSink::add(int i, int j, const Mat6& K, const Mat6& C) {
  const int oi = uoff_[i], oj = uoff_[j], ni = ncoord_[i], nj = ncoord_[j];
  if (oi < 0 || oj < 0) return;
  Mat6 B = cK_ * K;
  if (rot_ && nj == 6) B.rightCols<3>() = (B.rightCols<3>() * (*rot_)[j]).eval();
  B += cC_ * C;
  const int* inner = A_.innerIndexPtr();
  double* values = A_.valuePtr();
  for (int b = 0; b < nj; ++b) {
    const int col = oj + b;
    const int* hi = inner + A_.outerIndexPtr()[col + 1];
    const int* lo = std::lower_bound(inner + A_.outerIndexPtr()[col], hi, oi);
    // The rows oi .. oi + ni - 1 are consecutive in the pattern when body i is.
    if (hi - lo < ni || lo[0] != oi || lo[ni - 1] != oi + ni - 1)
      throw std::logic_error("an element's Jacobian block couples bodies outside its coupled_bodies()");
    for (int a = 0; a < ni; ++a) values[lo - inner + a] += B(a, b);
  }
}

int NewtonPattern::value_index(int r, int c) const {
  const int* inner = A.innerIndexPtr();
  const int b = A.outerIndexPtr()[c], e = A.outerIndexPtr()[c + 1];
  return int(std::lower_bound(inner + b, inner + e, r) - inner);
}

}  // namespace offdyn

#include "solvers/newton_pattern.hpp"

#include <algorithm>
#include <set>

#include "engine/jacobian.hpp"

namespace offdyn {

namespace {
int coordinates(const BodyDef& b) { return b.kind == BodyKind::Rigid ? 6 : 3; }
}  // namespace

NewtonPattern::NewtonPattern(System& sys) {
  const Model& model = sys.model();
  nu = sys.velocity_size();
  m = sys.constraint_solver() ? sys.constraint_solver()->rows() : 0;
  n = nu + m;
  const int nb = int(model.bodies.size());
  std::vector<std::set<int>> adj = force_adjacency(model);  // bodies whose force rows a body's dq reaches
  auto link = [&](const std::vector<int>& bs) { link_bodies(adj, bs); };
  std::vector<std::vector<int>> crows(nb);  // constraint rows touching each body
  std::vector<std::pair<int, int>> row_bodies(m);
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
  std::vector<std::vector<int>> rows_of(nb);
  for (int c = 0; c < nb; ++c) {
    if (!model.bodies[c].dynamic()) continue;
    std::set<int> rows;
    for (int b : adj[c]) force_rows(b, rows);
    rows.insert(crows[c].begin(), crows[c].end());
    rows_of[c].assign(rows.begin(), rows.end());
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
  col_rows.assign(n, {});
  std::vector<Eigen::Triplet<double>> trip;
  for (int c = 0; c < nb; ++c) {
    if (!model.bodies[c].dynamic()) continue;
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

int NewtonPattern::value_index(int r, int c) const {
  const int* inner = A.innerIndexPtr();
  const int b = A.outerIndexPtr()[c], e = A.outerIndexPtr()[c + 1];
  return int(std::lower_bound(inner + b, inner + e, r) - inner);
}

}  // namespace offdyn

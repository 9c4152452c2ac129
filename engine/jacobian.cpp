#include "engine/jacobian.hpp"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <functional>
#include <set>

namespace offdyn {

std::vector<std::set<int>> force_adjacency(const Model& model, bool skip_analytic) {
  std::vector<std::set<int>> adj(model.bodies.size());
  for (std::size_t b = 0; b < adj.size(); ++b) adj[b].insert(int(b));
  for (const auto& f : model.forces)
    if (!skip_analytic || !f->has_jacobian())
      for (const auto& g : f->coupled_bodies()) link_bodies(adj, g);
  return adj;
}

void link_bodies(std::vector<std::set<int>>& adj, const std::vector<int>& bodies) {
  for (int a : bodies)
    for (int c : bodies) adj[a].insert(c);
}

FdJacobian::FdJacobian(System& sys) : sys_(sys), n_(sys.size()) {
  const Model& m = sys.model();
  const int nb = int(m.bodies.size());
  // Body adjacency: elements and constraint groups (union-find over joints).
  std::vector<std::set<int>> adj = force_adjacency(m);
  auto link = [&](const std::vector<int>& bodies) { link_bodies(adj, bodies); };
  std::vector<int> parent(nb);
  std::iota(parent.begin(), parent.end(), 0);
  std::function<int(int)> root = [&](int x) { return parent[x] == x ? x : parent[x] = root(parent[x]); };
  for (const auto& c : m.constraints)
    if (m.bodies[c->body1].dynamic() && m.bodies[c->body2].dynamic()) parent[root(c->body1)] = root(c->body2);
  std::vector<std::vector<int>> groups(nb);
  for (int b = 0; b < nb; ++b)
    if (m.bodies[b].dynamic()) groups[root(b)].push_back(b);
  for (const auto& g : groups) link(g);
  // A constrained body also feels, through the Schur complement, what acts on its whole group.
  std::vector<std::set<int>> dep = adj;
  for (const auto& g : groups) {
    std::set<int> all;
    for (int b : g) all.insert(adj[b].begin(), adj[b].end());
    for (int b : g) dep[b].insert(all.begin(), all.end());
  }
  // Columns of body c affect the rows of every body that depends on c.
  std::vector<std::vector<int>> rows_of(nb);
  for (int b = 0; b < nb; ++b)
    for (int c : dep[b]) rows_of[c].push_back(b);
  // Greedy colouring: two bodies conflict if some row body depends on both.
  std::vector<int> colour(nb, -1);
  int ncol = 0;
  for (int c = 0; c < nb; ++c) {
    if (!m.bodies[c].dynamic()) continue;
    std::set<int> used;
    for (int r : rows_of[c])
      for (int other : dep[r])
        if (colour[other] >= 0) used.insert(colour[other]);
    int k = 0;
    while (used.count(k)) ++k;
    colour[c] = k;
    ncol = std::max(ncol, k + 1);
  }
  // Pattern, column by column; groups: one per (colour, state component).
  std::vector<Eigen::Triplet<double>> trip;
  column_rows_.resize(n_);
  for (int c = 0; c < nb; ++c) {
    const BodyDef& bc = m.bodies[c];
    if (!bc.dynamic()) continue;
    for (int j = 0; j < bc.state_size(); ++j) {
      const int col = bc.state_offset + j;
      for (int r : rows_of[c]) {
        const BodyDef& br = m.bodies[r];
        for (int i = 0; i < br.state_size(); ++i) column_rows_[col].push_back(br.state_offset + i);
      }
      std::sort(column_rows_[col].begin(), column_rows_[col].end());
      for (int row : column_rows_[col]) trip.emplace_back(row, col, 0.0);
    }
  }
  J_.resize(n_, n_);
  J_.setFromTriplets(trip.begin(), trip.end());
  J_.makeCompressed();
  column_index_.resize(n_);
  for (int col = 0; col < n_; ++col) {
    const int begin = J_.outerIndexPtr()[col];
    for (std::size_t k = 0; k < column_rows_[col].size(); ++k) column_index_[col].push_back(begin + int(k));
  }
  for (int k = 0; k < ncol; ++k)
    for (int j = 0; j < 13; ++j) {
      std::vector<int> cols;
      for (int c = 0; c < nb; ++c)
        if (colour[c] == k && j < m.bodies[c].state_size()) cols.push_back(m.bodies[c].state_offset + j);
      if (!cols.empty()) groups_.push_back(cols);
    }
  yp_.resize(n_);
  fp_.resize(n_);
}

void FdJacobian::evaluate(double t, const double* y, const double* f0) {
  std::copy(y, y + n_, yp_.begin());
  for (const auto& cols : groups_) {
    for (int c : cols) yp_[c] = y[c] + 1e-7 * std::max(1.0, std::abs(y[c]));
    sys_.rhs(t, yp_.data(), fp_.data());
    ++evaluations_;
    for (int c : cols) {
      const double h = yp_[c] - y[c];
      for (std::size_t k = 0; k < column_rows_[c].size(); ++k) {
        const int row = column_rows_[c][k];
        J_.valuePtr()[column_index_[c][k]] = (fp_[row] - f0[row]) / h;
      }
      yp_[c] = y[c];
    }
  }
}

}  // namespace offdyn

#include "engine/local_jacobian.hpp"

#include <algorithm>
#include <set>

namespace offdyn {

namespace {
// The distinct dynamic bodies of `bodies`, in order.
std::vector<int> dynamic_bodies(const Model& m, const std::vector<int>& bodies) {
  std::vector<int> out;
  for (int b : bodies)
    if (m.bodies[b].dynamic() && std::find(out.begin(), out.end(), b) == out.end()) out.push_back(b);
  return out;
}
}  // namespace

LocalDifferences::LocalDifferences(const Model& model) : model_(model) {
  std::size_t widest = 0, rows = 0;
  for (const auto& f : model.forces) {
    Plan p;
    p.bodies = dynamic_bodies(model, f->bodies());
    const std::size_t n = p.bodies.size();
    p.couple.assign(n * n, 0);
    for (const auto& group : f->coupled_bodies())
      for (int a : group)
        for (int b : group) {
          const auto ia = std::find(p.bodies.begin(), p.bodies.end(), a), ib = std::find(p.bodies.begin(), p.bodies.end(), b);
          if (ia != p.bodies.end() && ib != p.bodies.end()) p.couple[(ia - p.bodies.begin()) * n + (ib - p.bodies.begin())] = 1;
        }
    widest = std::max(widest, n);
    element_plans_.push_back(std::move(p));
  }
  for (const auto& c : model.constraints) {
    Plan p;
    p.bodies = dynamic_bodies(model, {c->body1, c->body2});
    p.couple.assign(p.bodies.size() * p.bodies.size(), 1);
    widest = std::max(widest, p.bodies.size());
    rows = std::max(rows, std::size_t(c->rows()));
    constraint_plans_.push_back(std::move(p));
  }
  kin_.resize(model.bodies.size());
  loads_.resize(model.bodies.size());
  base_force_.resize(widest), base_moment_.resize(widest);
  K_.resize(widest), C_.resize(widest);
  outputs_.assign(model.output_size, 0.0);
  rows_.resize(rows);
  for (int i = 0; i < 3; ++i) turn_[i] = Eigen::AngleAxisd(kRotation, Vec3::Unit(i)).toRotationMatrix();
}

void LocalDifferences::set_kinematics(const BodyKin* kin, const BodyKin* stage_start, const double* history) {
  std::copy(kin, kin + kin_.size(), kin_.begin());
  stage_start_ = stage_start;
  history_ = history;
}

void LocalDifferences::element(int e, double t, double gravity_scale, JacobianSink& sink, BodyLoad* base) {
  differences(element_plans_[e], e, t, gravity_scale, nullptr, &LocalDifferences::apply_element, true, sink, base);
}

void LocalDifferences::constraint(int c, double t, const double* lambda, JacobianSink& sink, BodyLoad* base) {
  differences(constraint_plans_[c], c, t, 1.0, lambda, &LocalDifferences::apply_constraint, false, sink, base);
}

void LocalDifferences::apply_element(int e, double t, double g, const double*) {
  EvalContext ctx(t, kin_.data());
  ctx.gravity_scale = g;
  ctx.stage_start = stage_start_;
  ctx.history = history_;
  Loads loads(loads_.data());
  model_.forces[e]->apply(ctx, loads, outputs_.data() + model_.force_output_offset[e]);
}

// The reaction of the joint's rows on its bodies: -lambda_k times the row's
// velocity Jacobian (its force and angular parts are a force at the origin
// and a moment about it, world).
void LocalDifferences::apply_constraint(int c, double t, double, const double* lambda) {
  const Constraint& k = *model_.constraints[c];
  EvalContext ctx(t, kin_.data());
  ctx.history = history_;  // a constraint may switch on the history (a reel's holds)
  k.evaluate(ctx, rows_.data());
  for (int r = 0; r < k.rows(); ++r) {
    const ConstraintRow& row = rows_[r];
    BodyLoad& l1 = loads_[k.body1];
    BodyLoad& l2 = loads_[k.body2];
    for (int i = 0; i < 3; ++i) {
      l1.force[i] -= lambda[r] * row.J1[i], l1.moment[i] -= lambda[r] * row.J1[3 + i];
      l2.force[i] -= lambda[r] * row.J2[i], l2.moment[i] -= lambda[r] * row.J2[3 + i];
    }
  }
}

// Forward differences, one coordinate of one body at a time: K from moving
// its origin (world) and turning it about its origin (world axes, at fixed
// world velocities), C from its velocities; the columns of body b give the
// blocks (a, b) of every body a it couples with. Point masses have
// translation columns only.
void LocalDifferences::differences(const Plan& p, int which, double t, double g, const double* lambda,
                                   Evaluate eval, bool velocities, JacobianSink& sink, BodyLoad* base) {
  const int n = int(p.bodies.size());
  if (!n) return;
  auto evaluate = [&] {
    for (int b : p.bodies) loads_[b] = BodyLoad{};  // loads on other (non-dynamic) bodies are not read
    (this->*eval)(which, t, g, lambda);
  };
  evaluate();
  for (int a = 0; a < n; ++a) {
    base_force_[a] = loads_[p.bodies[a]].force, base_moment_[a] = loads_[p.bodies[a]].moment;
    base[p.bodies[a]].force += base_force_[a], base[p.bodies[a]].moment += base_moment_[a];
  }
  for (int jb = 0; jb < n; ++jb) {
    const int j = p.bodies[jb];
    const BodyKin k0 = kin_[j];
    const bool rigid = model_.bodies[j].kind == BodyKind::Rigid;
    for (int a = 0; a < n; ++a) K_[a].setZero(), C_[a].setZero();
    // Moves coordinate c of kind (0 translation, 1 rotation, 2 velocity, 3
    // angular velocity) and writes the column.
    auto column = [&](int kind, int c) {
      double d;
      switch (kind) {
        case 0: d = kTranslation * std::max(1.0, k0.r.norm()), kin_[j].r[c] += d; break;
        case 1: d = kRotation, kin_[j].R = turn_[c] * k0.R; break;
        case 2: d = kVelocity * std::max(1.0, k0.v.norm()), kin_[j].v[c] += d; break;
        default: d = kVelocity * std::max(1.0, k0.w.norm()), kin_[j].w[c] += d; break;
      }
      evaluate();
      kin_[j] = k0;
      Mat6* out = kind < 2 ? K_.data() : C_.data();
      const int col = (kind % 2) * 3 + c;
      for (int a = 0; a < n; ++a) {
        if (!p.couple[a * n + jb]) continue;
        const BodyLoad& l = loads_[p.bodies[a]];
        out[a].col(col).head<3>() = (l.force - base_force_[a]) / d;
        out[a].col(col).tail<3>() = (l.moment - base_moment_[a]) / d;
      }
    };
    for (int kind = 0; kind < (velocities ? 4 : 2); ++kind) {
      if (!rigid && kind % 2) continue;
      for (int c = 0; c < 3; ++c) column(kind, c);
    }
    for (int a = 0; a < n; ++a)
      if (p.couple[a * n + jb]) sink.add(p.bodies[a], j, K_[a], C_[a]);
  }
}

BlockSum::BlockSum(const Model& model) : slots_(model.bodies.size()) {
  std::set<std::pair<int, int>> pairs;
  auto link = [&](const std::vector<int>& group) {
    for (int a : group)
      for (int b : group)
        if (model.bodies[a].dynamic() && model.bodies[b].dynamic()) pairs.insert({a, b});
  };
  for (const auto& f : model.forces)
    for (const auto& g : f->coupled_bodies()) link(g);
  for (const auto& c : model.constraints) link({c->body1, c->body2});
  for (const auto& p : pairs) {
    slots_[p.first].push_back({p.second, int(pair_.size())});
    pair_.push_back(p);
  }
  K_.resize(pair_.size()), C_.resize(pair_.size());
  used_.assign(pair_.size(), 0);
  order_.reserve(pair_.size());
}

void BlockSum::begin(JacobianSink& out) {
  for (int s : order_) used_[s] = 0;
  order_.clear();
  out_ = &out;
}

void BlockSum::add(int i, int j, const Mat6& K, const Mat6& C) {
  for (const auto& [b, s] : slots_[i]) {
    if (b != j) continue;
    if (used_[s]) {
      K_[s] += K, C_[s] += C;
    } else {
      K_[s] = K, C_[s] = C, used_[s] = 1;
      order_.push_back(s);
    }
    return;
  }
  out_->add(i, j, K, C);
}

void BlockSum::flush() {
  for (int s : order_) out_->add(pair_[s].first, pair_[s].second, K_[s], C_[s]);
}

}  // namespace offdyn

#include "engine/stability.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include <Eigen/Eigenvalues>

#include "engine/system.hpp"

namespace offdyn {
namespace {

constexpr double inf = std::numeric_limits<double>::infinity();

// Per body: its mass and smallest principal inertia (inf: it cannot move).
void body_inertias(const Model& model, std::vector<double>& mass, std::vector<double>& inertia) {
  mass.assign(model.bodies.size(), inf), inertia.assign(model.bodies.size(), inf);
  for (std::size_t b = 0; b < model.bodies.size(); ++b) {
    const BodyDef& body = model.bodies[b];
    if (!body.dynamic()) continue;
    mass[b] = body.mass;
    if (body.kind == BodyKind::Rigid)
      inertia[b] = Eigen::SelfAdjointEigenSolver<Mat3>(body.inertia).eigenvalues().minCoeff();
  }
}

// The fastest eigenvalue of one spring; false where it moves nothing.
bool spring_limit(const StiffnessEstimate& s, const std::vector<double>& mass, const std::vector<double>& inertia,
                  double& lambda, double& m) {
  const std::vector<double>& I = s.rotational ? inertia : mass;
  const double ma = I[s.body_a], mb = I[s.body_b];
  if (std::isinf(ma) && std::isinf(mb)) return false;
  m = std::isinf(ma) ? mb : std::isinf(mb) ? ma : ma * mb / (ma + mb);
  if (!(m > 0) || !(s.k > 0 || s.c > 0)) return false;
  lambda = std::max(std::sqrt(s.k / m), s.c / m);
  return true;
}

}  // namespace

std::vector<StabilityLimit> stability_limits(const Model& model) {
  std::vector<double> mass, inertia;
  body_inertias(model, mass, inertia);
  std::vector<StabilityLimit> out;
  for (const auto& f : model.forces)
    for (const auto& s : f->stiffness()) {
      double lambda = 0, m = 0;
      if (spring_limit(s, mass, inertia, lambda, m)) out.push_back({f->name, lambda, s.k, m});
    }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.lambda > b.lambda; });
  return out;
}

StabilityWatch::StabilityWatch(const Model& model, double bound) : model_(model), bound_(bound) {
  body_inertias(model, mass_, inertia_);
}

std::optional<StabilityLimit> StabilityWatch::fastest(System& sys, double t, const double* y) {
  sys.update_kinematics(t, y);
  const EvalContext ctx = sys.context(t);
  std::optional<StabilityLimit> worst;
  for (const auto& f : model_.forces)
    for (const auto& s : f->stiffness_at(ctx)) {
      double lambda = 0, m = 0;
      if (spring_limit(s, mass_, inertia_, lambda, m) && (!worst || lambda > worst->lambda))
        worst = StabilityLimit{f->name, lambda, s.k, m};
    }
  return worst;
}

void StabilityWatch::start(System& sys, double t, const double* y, double h) {
  const auto w = fastest(sys, t, y);
  allowed_ = std::max(bound_, w ? w->lambda * h : 0.0);
}

std::string StabilityWatch::check(System& sys, double t, const double* y, double h) {
  const auto w = fastest(sys, t, y);
  if (!w || w->lambda * h <= allowed_) return {};
  std::ostringstream m;
  m << "the step dt = " << h << " s is no longer stable: element '" << w->element << "' stiffened to k = " << w->k
    << " (mass or inertia " << w->mass << ", |lambda| = " << w->lambda << " 1/s), which allows dt <= "
    << allowed_ / w->lambda << " s. Use a smaller dt, an adaptive solver (dopri5) or an implicit one";
  return m.str();
}

}  // namespace offdyn

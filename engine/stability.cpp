#include "engine/stability.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <Eigen/Eigenvalues>

namespace offdyn {

std::vector<StabilityLimit> stability_limits(const Model& model) {
  constexpr double inf = std::numeric_limits<double>::infinity();
  auto inertia = [&](int b, bool rotational) {
    const BodyDef& body = model.bodies[b];
    if (!body.dynamic()) return inf;
    if (!rotational) return body.mass;
    if (body.kind != BodyKind::Rigid) return inf;
    return Eigen::SelfAdjointEigenSolver<Mat3>(body.inertia).eigenvalues().minCoeff();
  };
  std::vector<StabilityLimit> out;
  for (const auto& f : model.forces)
    for (const auto& s : f->stiffness()) {
      const double ma = inertia(s.body_a, s.rotational), mb = inertia(s.body_b, s.rotational);
      if (std::isinf(ma) && std::isinf(mb)) continue;
      const double m = std::isinf(ma) ? mb : std::isinf(mb) ? ma : ma * mb / (ma + mb);
      if (!(m > 0) || !(s.k > 0 || s.c > 0)) continue;
      const double lambda = std::max(std::sqrt(s.k / m), s.c / m);
      out.push_back({f->name, lambda, s.k, m});
    }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.lambda > b.lambda; });
  return out;
}

}  // namespace offdyn

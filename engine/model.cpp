#include "engine/model.hpp"

#include <cmath>

#include "engine/integrator.hpp"

namespace offdyn {

const Channel* Model::find_channel(const std::string& name) const {
  for (const auto& c : channels)
    if (c.name == name) return &c;
  return nullptr;
}

const Constraint* Model::find_constraint(const std::string& name) const {
  for (const auto& c : constraints)
    if (c->name == name) return c.get();
  return nullptr;
}

std::vector<std::string> column_names(const Channel& c) {
  if (c.size == 1) return {c.name};
  std::vector<std::string> out;
  static const char* xyz[] = {"x", "y", "z"};
  for (int i = 0; i < c.size; ++i)
    out.push_back(c.name + "." + (c.vector() ? std::string(xyz[i]) : std::to_string(i)));
  return out;
}

std::vector<double> output_times(double t0, double t_end, double dt_out) {
  std::vector<double> t{t0};
  if (!(t_end > t0) || !(dt_out > 0)) return t;
  const double n = (t_end - t0) / dt_out;
  const long whole = std::lround(std::floor(n + 1e-9));
  for (long k = 1; k <= whole; ++k) t.push_back(t0 + k * dt_out);
  // A last interval shorter than 1e-9 output steps is merged into t_end.
  if (t_end - t.back() > 1e-9 * dt_out) t.push_back(t_end);
  else t.back() = t_end;
  return t;
}

ScalarSample smooth_ramp(double t, double T) {
  if (T <= 0 || t >= T) return {1, 0, 0};
  if (t <= 0) return {0, 0, 0};
  const double s = t / T;
  return {s * s * s * (10 - 15 * s + 6 * s * s), 30 * s * s * (1 - s) * (1 - s) / T,
          60 * s * (1 - s) * (1 - 2 * s) / (T * T)};
}

void apply_pair(const EvalContext& ctx, Loads& loads, const PointRef& on, const Vec3& F_on,
                const Vec3& x_on, const PointRef& other, const Vec3& x_other) {
  loads.force_at(on.body, F_on, x_on, ctx.body(on.body).r);
  loads.force_at(other.body, -F_on, x_other, ctx.body(other.body).r);
}

}  // namespace offdyn

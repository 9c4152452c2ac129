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

OutputTimes::OutputTimes(double t0, double t_end, double dt_out) : t0_(t0), t_end_(t0), dt_(dt_out) {
  if (!(t_end > t0) || !(dt_out > 0)) return;  // one time: t0
  t_end_ = t_end;
  const double whole = std::floor((t_end - t0) / dt_out + 1e-9);
  // t0, t0 + dt, ..., t0 + whole dt, then t_end; a last interval shorter
  // than 1e-9 output steps is merged into t_end (which replaces t0 + whole dt).
  n_ = std::size_t(whole) + (t_end - (t0 + whole * dt_out) > 1e-9 * dt_out ? 2 : 1);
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

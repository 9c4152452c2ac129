#include "modules/sea/waves.hpp"

#include <cmath>

#include "engine/motion.hpp"

namespace offdyn {

double wavenumber(double omega, double depth, double g) {
  if (omega <= 0) return 0;
  const double k0 = omega * omega / g;  // deep water
  if (!std::isfinite(depth) || k0 * depth > 20) return k0;
  // Newton on f(k) = k tanh(k d) - k0 from the shallow-water or deep guess.
  double k = k0 < 1 / depth ? omega / std::sqrt(g * depth) : k0;
  for (int i = 0; i < 50; ++i) {
    const double th = std::tanh(k * depth);
    const double f = k * th - k0, df = th + k * depth * (1 - th * th);
    const double dk = f / df;
    k -= dk;
    if (std::abs(dk) < 1e-14 * k) break;
  }
  return k;
}

WaveField::WaveField(std::vector<WaveComponent> components, double depth, double g, Stretching s,
                     double ramp)
    : comps_(std::move(components)), depth_(depth), g_(g), ramp_(ramp), stretching_(s) {
  for (auto& c : comps_) {
    c.wavenumber = wavenumber(c.omega, depth, g);
    const double kd = c.wavenumber * depth;
    const bool deep = !std::isfinite(depth) || kd > 20;
    prep_.push_back({c.amplitude, c.omega, c.wavenumber * std::cos(c.direction),
                     c.wavenumber * std::sin(c.direction), c.wavenumber, c.phase,
                     std::cos(c.direction), std::sin(c.direction), deep,
                     deep ? 0.0 : 1 / std::sinh(kd), deep ? 0.0 : 1 / std::cosh(kd)});
  }
}

void WaveField::ramp(double t, double r[3]) const {
  if (ramp_ <= 0) {
    r[0] = 1, r[1] = r[2] = 0;
    return;
  }
  const ScalarSample s = smooth_ramp(t, ramp_);
  r[0] = s.value, r[1] = s.rate, r[2] = s.accel;
}

double WaveField::elevation(double x, double y, double t) const {
  double eta = 0;
  for (const Prepared& c : prep_) eta += c.a * std::cos(c.w * t - c.kx * x - c.ky * y + c.phase);
  double r[3];
  ramp(t, r);
  return r[0] * eta;
}

void WaveField::kinematics(double x, double y, double zeta, double eta, double t, double rho,
                           Vec3& u, Vec3& acc, double& p) const {
  const bool finite = std::isfinite(depth_);  // Wheeler needs d; the profiles use c.deep
  // Where the linear profiles are evaluated (see docs/scene-format.md, Waves).
  double z = zeta;
  if (stretching_ == Stretching::Vertical) z = std::min(zeta, 0.0);
  else if (stretching_ == Stretching::Wheeler) z = finite ? (zeta - eta) * depth_ / (depth_ + eta) : zeta - eta;
  u.setZero(), acc.setZero();
  Vec3 u0 = Vec3::Zero();
  p = 0;
  for (const Prepared& c : prep_) {
    double C, S, P;  // cosh k(z+d)/sinh kd, sinh k(z+d)/sinh kd, cosh k(z+d)/cosh kd
    if (c.deep) {
      C = S = P = std::exp(c.k * z);
    } else {  // one exponential for both hyperbolic functions
      const double e = std::exp(c.k * (z + depth_)), ch = 0.5 * (e + 1 / e), sh = 0.5 * (e - 1 / e);
      C = ch * c.inv_sinh;
      S = sh * c.inv_sinh;
      P = ch * c.inv_cosh;
    }
    const double th = c.w * t - c.kx * x - c.ky * y + c.phase;
    const double ct = std::cos(th), st = std::sin(th);
    const double uh = c.a * c.w * C * ct, ah = -c.a * c.w * c.w * C * st;
    u0 += Vec3(uh * c.cx, uh * c.cy, -c.a * c.w * S * st);
    acc += Vec3(ah * c.cx, ah * c.cy, -c.a * c.w * c.w * S * ct);
    p += rho * g_ * c.a * P * ct;
  }
  double r[3];
  ramp(t, r);
  u = r[0] * u0;
  acc = r[0] * acc + r[1] * u0;  // d/dt of the faded velocity
  p *= r[0];
}

}  // namespace offdyn

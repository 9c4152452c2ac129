// Linear (Airy) wave kinematics for a sum of regular components, with
// stretching above the still water level and a smooth fade-in.
// Elevation: eta = sum a cos(theta), theta = omega t - k.(x, y) + phase.
#pragma once
#include <string>
#include <vector>

#include "engine/environment.hpp"

namespace offdyn {

// Wavenumber k from omega^2 = g k tanh(k d) (d = infinity: deep water).
double wavenumber(double omega, double depth, double g);

enum class Stretching { None, Vertical, Wheeler };

class WaveField {
 public:
  WaveField() = default;
  // components: amplitude, omega, direction and phase set; the wavenumber is filled in.
  WaveField(std::vector<WaveComponent> components, double depth, double g, Stretching s, double ramp);

  bool empty() const { return comps_.empty(); }
  const std::vector<WaveComponent>& components() const { return comps_; }
  // Fade-in factor and its first two time derivatives.
  void ramp(double t, double r[3]) const;
  // Elevation above the still water level at horizontal (x, y).
  double elevation(double x, double y, double t) const;
  // Velocity, acceleration and dynamic pressure at height zeta above the
  // still water level (density rho); eta is elevation(x, y, t).
  void kinematics(double x, double y, double zeta, double eta, double t, double rho,
                  Vec3& u, Vec3& a, double& p) const;

 private:
  struct Prepared {  // per component, precomputed
    double a, w, kx, ky, k, phase, cx, cy;
    bool deep;                  // k d > 20: exp(k zeta) profiles
    double inv_sinh, inv_cosh;  // 1 / sinh(k d), 1 / cosh(k d)
  };
  std::vector<WaveComponent> comps_;
  std::vector<Prepared> prep_;
  double depth_ = 0, g_ = 9.81, ramp_ = 0;
  Stretching stretching_ = Stretching::Wheeler;
};

}  // namespace offdyn

// The regularised anisotropic (elliptic) Coulomb law of `contact`: the
// friction per unit normal force for a slip w = (w_x, w_y) along the
// surface's axes (a sliding velocity in dynamics, a displacement since the
// stage began in statics), coefficients mu_x, mu_y and regularisation eps.
//
// Limit surface: the ellipse (f_x/mu_x)^2 + (f_y/mu_y)^2 <= 1. Sliding, the
// force is the one of maximal dissipation on it, -D (D w)/|D w| with
// D = diag(mu_x, mu_y); regularised,
//   f = -tanh(A/c) D^2 w / A,   A = |D w|,   c = max(mu_x, mu_y) eps,
// which is smooth everywhere (tanh(A/c)/A is an even function of A), linear
// near rest (f = -D^2 w / c) and |D^-1 f| = tanh(A/c), the utilisation.
// With mu_x = mu_y = mu it is -mu tanh(|w|/eps) w/|w|, the isotropic law.
// Along x alone it is -mu_x tanh(mu_x |w_x| / c) sgn(w_x): the regularisation
// length is eps along the axis with the larger coefficient and
// eps max(mu)/mu_i along the other. A zero coefficient leaves that direction
// free: the force then depends on the other component alone.
#pragma once
#include <Eigen/Dense>
#include <cmath>

namespace offdyn {

// h(A) = tanh(A/c)/A and h'(A)/A, by their series near A = 0.
inline void tanh_over(double A, double c, double& h, double& hp_over_A) {
  const double x = A / c;
  if (x < 1e-3) {
    h = (1 - x * x / 3) / c;
    hp_over_A = (-2.0 / 3 + 8 * x * x / 15) / (c * c * c);
    return;
  }
  const double u = std::tanh(x);
  h = u / A;
  hp_over_A = ((1 - u * u) / c - u / A) / (A * A);
}

struct Friction2 {
  Eigen::Vector2d f = Eigen::Vector2d::Zero();        // friction per unit normal force, surface axes
  double utilisation = 0;                             // tanh(A/c): 1 at the Coulomb limit
  Eigen::Matrix2d df_dw = Eigen::Matrix2d::Zero();   // its derivative with respect to w
};

inline Friction2 elliptic_friction(double mu_x, double mu_y, const Eigen::Vector2d& w, double eps) {
  Friction2 r;
  const double mu_max = std::max(mu_x, mu_y);
  if (!(mu_max > 0)) return r;
  const Eigen::Vector2d a(mu_x * w.x(), mu_y * w.y()), b(mu_x * a.x(), mu_y * a.y());  // D w, D^2 w
  const double A = a.norm(), c = mu_max * eps;
  double h, hpA;
  tanh_over(A, c, h, hpA);
  r.f = -h * b;
  r.utilisation = A > 0 ? std::tanh(A / c) : 0.0;
  const Eigen::Vector2d d2(mu_x * mu_x, mu_y * mu_y);
  r.df_dw = -(h * Eigen::Matrix2d(d2.asDiagonal()) + hpA * b * b.transpose());
  return r;
}

}  // namespace offdyn

#include "elements/absorber_characteristic.hpp"

#include <cmath>

namespace offdyn {

AbsorberCharacteristic::AbsorberCharacteristic(double s1, double s2, double d1, double d2, double a_)
    : a(a_) {
  c = s1 / d1;                      // eq. 9.65.1
  k = (s2 - s1) / (d2 - d1);        // eq. 9.65.2
  delta = (d2 - d1) / 2;
  S = k * delta;                    // = (S2 - S1)/2
  beta = (2 - a) / (a * delta * (a - 1));                                     // eq. 9.64.1
  alpha = (a - 1) * (c - k) / (a * a * delta * std::exp(beta * a * delta));   // eq. 9.64.2 (ERRATA)
  centre_x = (d1 + d2) / 2;         // eq. 9.66
  centre_y = (s1 + s2) / 2;
}

double AbsorberCharacteristic::centred(double x, double* dy) const {
  const double ad = a * delta;
  if (x >= ad) return *dy = c, S + c * (x - delta);
  if (x <= -ad) return *dy = c, -S + c * (x + delta);
  // Odd-symmetric smooth branch: y = k x + sgn(x) alpha x^2 e^{beta |x|}.
  const double ax = std::abs(x), e = std::exp(beta * ax), sg = x >= 0 ? 1.0 : -1.0;
  *dy = k + alpha * e * (2 * ax + beta * ax * ax);
  return k * x + sg * alpha * ax * ax * e;
}

double AbsorberCharacteristic::force(double x_bar) const {
  double dy;
  return centred(x_bar - centre_x, &dy) + centre_y;
}

double AbsorberCharacteristic::slope(double x_bar) const {
  double dy;
  centred(x_bar - centre_x, &dy);
  return dy;
}

}  // namespace offdyn

// The smooth shock-absorber characteristic of seed eqs. 9.62-9.66, with the
// corrections of seed/ERRATA.md: alpha = (a-1)(c-k) / (a^2 Delta e^{beta a Delta})
// (no square root) and the branch y = -S + c(x + Delta) for x <= -a Delta.
// Force S(x_bar) of the sheave displacement x_bar >= 0: stiff (c) up to S1,
// soft (k) in the working range S1..S2, stiff again beyond; continuous in
// value and slope at +-a*Delta.
#pragma once

namespace offdyn {

class AbsorberCharacteristic {
 public:
  // s1 < s2 forces, d1 < d2 displacements at those forces, a > 1.
  AbsorberCharacteristic(double s1, double s2, double d1, double d2, double a);
  double force(double x_bar) const;  // y_bar(x_bar)
  double slope(double x_bar) const;  // d y_bar / d x_bar

  double c, k, delta, S, alpha, beta, centre_x, centre_y, a;

 private:
  double centred(double x, double* dy) const;  // y(x) about the centre
};

}  // namespace offdyn

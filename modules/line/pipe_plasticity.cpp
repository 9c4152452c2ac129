#include "modules/line/pipe_plasticity.hpp"

#include <cmath>

namespace offdyn {

namespace {
// Gauss-Lobatto nodes and weights on [-1, 1] for 3 to 5 points.
void lobatto(int n, std::vector<double>& x, std::vector<double>& w) {
  switch (n) {
    case 3: x = {-1, 0, 1}, w = {1.0 / 3, 4.0 / 3, 1.0 / 3}; break;
    case 4: {
      const double a = std::sqrt(0.2);
      x = {-1, -a, a, 1}, w = {1.0 / 6, 5.0 / 6, 5.0 / 6, 1.0 / 6};
      break;
    }
    default: {
      const double a = std::sqrt(3.0 / 7);
      x = {-1, -a, 0, a, 1}, w = {0.1, 49.0 / 90, 32.0 / 45, 49.0 / 90, 0.1};
    }
  }
}
}  // namespace

void PipePlasticity::setup(double D, double t, double youngs, double yield, double hardening, int nf, int nl) {
  E = youngs, sigma_y = yield, Et = hardening;
  H = E * Et / (E - Et);
  std::vector<double> xr, wr;
  lobatto(nl, xr, wr);
  const double R = 0.5 * D, rm = R - 0.5 * t;
  y.clear(), z.clear(), w.clear();
  for (std::size_t k = 0; k < xr.size(); ++k) {
    const double r = rm + 0.5 * t * xr[k];
    const double wk = 0.5 * t * wr[k] * r * 2 * M_PI / nf;  // r dr dphi
    for (int j = 0; j < nf; ++j) {
      const double phi = 2 * M_PI * j / nf;
      y.push_back(r * std::cos(phi));
      z.push_back(r * std::sin(phi));
      w.push_back(wk);
    }
  }
}

void PipePlasticity::evaluate(const Eigen::Vector2d& kappa, const double* ep, Eigen::Vector2d& m,
                              Eigen::Matrix2d& D, double* ep_new, double& smax) const {
  m.setZero(), D.setZero();
  smax = 0;
  const double EH = E + H;
  for (std::size_t f = 0; f < w.size(); ++f) {
    const double gy = z[f], gz = -y[f];  // d eps / d kappa
    const double eps = kappa[0] * gy + kappa[1] * gz;
    double p = ep[f];
    double s = E * (eps - p);
    const double xi = s - H * p;
    double tangent = E;
    if (std::abs(xi) > sigma_y) {
      const double dg = (std::abs(xi) - sigma_y) / EH;
      const double sg = xi > 0 ? 1.0 : -1.0;
      p += dg * sg;
      s -= E * dg * sg;
      tangent = Et;
    }
    if (ep_new) ep_new[f] = p;
    smax = std::max(smax, std::abs(s));
    const double ws = w[f] * s, wt = w[f] * tangent;
    m[0] += ws * gy, m[1] += ws * gz;
    D(0, 0) += wt * gy * gy, D(0, 1) += wt * gy * gz, D(1, 1) += wt * gz * gz;
  }
  D(1, 0) = D(0, 1);
}

double PipePlasticity::area() const {
  double a = 0;
  for (double x : w) a += x;
  return a;
}

double PipePlasticity::second_moment() const {
  double s = 0;
  for (std::size_t f = 0; f < w.size(); ++f) s += w[f] * z[f] * z[f];
  return s;
}

}  // namespace offdyn

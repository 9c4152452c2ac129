#include "modules/line/catenary.hpp"

#include <cmath>
#include <functional>

namespace offdyn {
namespace {

// Root of f on [lo, hi] by bisection (f(lo), f(hi) of opposite signs).
double bisect(const std::function<double(double)>& f, double lo, double hi) {
  double flo = f(lo);
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi), fm = f(mid);
    if ((fm < 0) == (flo < 0)) lo = mid, flo = fm;
    else hi = mid;
    if (hi - lo < 1e-13 * hi) break;
  }
  return 0.5 * (lo + hi);
}

}  // namespace

std::vector<Vec3> catenary_nodes(const Vec3& first, const Vec3& last, double L, int N, double z_bed) {
  // Work from the lower end P to the upper end Q in the vertical plane: (x, z).
  const bool flip = first.z() > last.z();
  const Vec3 P = flip ? last : first, Q = flip ? first : last;
  Vec3 e = Q - P;
  e.z() = 0;
  const double X = e.norm(), h = Q.z() - P.z(), chord = std::hypot(X, h);
  e = X > 1e-12 ? Vec3(e / X) : Vec3::UnitX();
  std::vector<Vec3> nodes(N + 1);
  auto at = [&](double x, double z) { return Vec3(P + x * e + z * Vec3::UnitZ()); };
  std::function<Vec3(double)> point;  // node position at arc length s from P
  if (L <= chord * (1 + 1e-9) || X < 1e-9 * L) {
    point = [&](double s) { return Vec3(P + (Q - P) * (s / L)); };
  } else {
    const bool on_bed = std::isfinite(z_bed) && P.z() <= z_bed + 1e-6 * L && h > 0;
    bool touchdown = false;
    double a = 0;
    if (on_bed) {  // resting length L - s on the bed, then a catenary with zero slope there
      const double a_max = (L * L - h * h) / (2 * h);  // all of L suspended
      auto f = [&](double aa) {
        const double s = std::sqrt(h * h + 2 * h * aa);
        return (L - s) + aa * std::asinh(s / aa) - X;
      };
      if (f(a_max) >= 0) {  // long enough to reach the bed with zero slope
        if (L - h >= X) return {};  // slack: more line than span plus drop
        a = bisect(f, 1e-9 * L, a_max);
        touchdown = true;
      }
    }
    if (touchdown) {
      const double s_susp = std::sqrt(h * h + 2 * h * a), LB = L - s_susp;
      point = [=](double s) {
        if (s <= LB) return at(s, 0);
        const double sig = s - LB;
        return at(LB + a * std::asinh(sig / a), a * (std::sqrt(1 + sig * sig / (a * a)) - 1));
      };
    } else {  // suspended: sqrt(L^2 - h^2) = 2 a sinh(X / 2a)
      const double r = std::sqrt(L * L - h * h);
      a = bisect([&](double aa) { return 2 * aa * std::sinh(X / (2 * aa)) - r; }, X * 1e-3, X * 1e6);
      const double x0 = X / 2 - a * std::atanh(h / L);  // vertex
      const double s0 = a * std::sinh(-x0 / a);         // arc length of P from the vertex
      point = [=](double s) {
        const double x = x0 + a * std::asinh((s + s0) / a);
        return at(x, a * (std::cosh((x - x0) / a) - std::cosh(x0 / a)));
      };
    }
  }
  for (int k = 0; k <= N; ++k) {
    const double s = L * k / N;
    nodes[flip ? N - k : k] = point(s);
    if (std::isfinite(z_bed) && nodes[flip ? N - k : k].z() < z_bed - 1e-6 * L) return {};  // through the bed
  }
  return nodes;
}

}  // namespace offdyn

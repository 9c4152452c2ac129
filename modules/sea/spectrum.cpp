#include "modules/sea/spectrum.hpp"

#include <cmath>
#include <algorithm>
#include <optional>
#include <random>

namespace offdyn {

double pierson_moskowitz(double w, double hs, double wp) {
  if (w <= 0) return 0;
  const double r = wp / w;
  return 5.0 / 16.0 * hs * hs * std::pow(wp, 4) * std::pow(w, -5) * std::exp(-1.25 * std::pow(r, 4));
}

double jonswap_shape(double w, double hs, double wp, double gamma) {
  const double sigma = w <= wp ? 0.07 : 0.09;
  const double d = (w - wp) / (sigma * wp);
  return pierson_moskowitz(w, hs, wp) * std::pow(gamma, std::exp(-0.5 * d * d));
}

double dnv_gamma(double hs, double tp) {
  const double r = tp / std::sqrt(hs);
  if (r <= 3.6) return 5.0;
  if (r >= 5.0) return 1.0;
  return std::exp(5.75 - 1.15 * r);
}

double spectral_moment(const Spectrum& s, int n, double w0, double w1) {
  const int N = 20000;
  const double h = (w1 - w0) / N;
  double m = 0;
  for (int i = 0; i <= N; ++i) {
    const double w = w0 + i * h;
    m += (i == 0 || i == N ? 0.5 : 1.0) * std::pow(w, n) * s(w);
  }
  return m * h;
}

std::pair<double, double> energy_range(const Spectrum& s, double w0, double w1, double q) {
  const int N = 20000;
  const double h = (w1 - w0) / N;
  std::vector<double> cum(N + 1, 0.0);
  for (int i = 1; i <= N; ++i) cum[i] = cum[i - 1] + 0.5 * h * (s(w0 + (i - 1) * h) + s(w0 + i * h));
  const double total = cum[N];
  double lo = w0, hi = w1;
  for (int i = 0; i <= N; ++i)
    if (cum[i] >= q * total) {
      lo = w0 + i * h;
      break;
    }
  for (int i = N; i >= 0; --i)
    if (cum[i] <= (1 - q) * total) {
      hi = w0 + i * h;
      break;
    }
  return {lo, hi};
}

namespace {

// Inverse CDF of D(theta) ~ cos^2s(theta/2) on (-pi, pi), tabulated.
struct SpreadingSampler {
  std::vector<double> theta, cdf;
  explicit SpreadingSampler(double s) {
    const int N = 2000;
    for (int i = 0; i <= N; ++i) {
      const double t = -M_PI + 2 * M_PI * i / N;
      const double d = std::pow(std::max(0.0, std::cos(0.5 * t)), 2 * s);
      theta.push_back(t);
      cdf.push_back(i == 0 ? 0.0 : cdf.back() + d);
    }
    for (double& c : cdf) c /= cdf.back();
  }
  double operator()(double u) const {
    const auto it = std::lower_bound(cdf.begin(), cdf.end(), u);
    const std::size_t i = std::clamp<std::size_t>(it - cdf.begin(), 1, cdf.size() - 1);
    const double f = (u - cdf[i - 1]) / std::max(1e-300, cdf[i] - cdf[i - 1]);
    return theta[i - 1] + f * (theta[i] - theta[i - 1]);
  }
};

}  // namespace

std::vector<WaveComponent> synthesise(const Spectrum& s, const Synthesis& how) {
  std::mt19937_64 rng(how.seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  const int N = how.components;
  const double dw = (how.omega_max - how.omega_min) / N;
  std::optional<SpreadingSampler> spread;
  if (how.spreading_s > 0) spread.emplace(how.spreading_s);
  std::vector<WaveComponent> out;
  double variance = 0;
  for (int i = 0; i < N; ++i) {
    WaveComponent c;
    c.omega = how.omega_min + (i + U(rng)) * dw;
    c.phase = 2 * M_PI * U(rng);
    c.direction = how.direction + (spread ? (*spread)(U(rng)) : 0.0);
    c.amplitude = std::sqrt(2 * std::max(0.0, s(c.omega)) * dw);
    variance += 0.5 * c.amplitude * c.amplitude;
    out.push_back(c);
  }
  if (how.target_variance > 0 && variance > 0)
    for (auto& c : out) c.amplitude *= std::sqrt(how.target_variance / variance);
  return out;
}

}  // namespace offdyn

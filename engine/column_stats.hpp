// The statistics of one output column in summary.json: min, max, mean and
// standard deviation over the samples, the first time of each extreme, the
// DAF against the static value and, for irregular seas, the mean
// up-crossing period and the most probable extremes (docs/scene-format.md,
// Output). A column that held a non-finite value (NaN, Inf) has them all
// NaN (null in JSON) and says how many samples were not finite: a mean over
// the finite samples alone would look like a result.
//
// Everything is accumulated while the run streams (no samples are kept):
// the variance by Welford's update, the up-crossing period by Rice's
// formula Tz = 2 pi sqrt(m0 / m2) = 2 pi sigma / sigma', with the variance
// of the derivative sigma'^2 from the difference quotients of successive
// samples, weighted by their intervals. For a sine sampled at dt this gives
// T / sinc(omega dt / 2), high by (omega dt)^2 / 24 (0.016 % at 100 samples
// per period).
#pragma once
#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include <nlohmann/json.hpp>

namespace offdyn {

struct ColumnStats {
  double min = std::numeric_limits<double>::infinity();
  double max = -std::numeric_limits<double>::infinity();
  double sum = 0;
  long n = 0, non_finite = 0;
  double t_min = 0, t_max = 0;        // first sample at each extreme
  double w_mean = 0, w_m2 = 0;        // Welford: running mean and sum of squared deviations
  double t_first = 0, t_last = 0;
  double prev_t = 0, prev_v = 0;
  double d_sq = 0, d_sum = 0, d_time = 0;  // sum of dv^2/dt, of dv and of dt over intervals dt > 0

  void add(double v) { add(double(n), v); }
  void add(double t, double v) {
    ++n;
    if (!std::isfinite(v)) {
      ++non_finite;
      return;
    }
    if (v < min) min = v, t_min = t;
    if (v > max) max = v, t_max = t;
    sum += v;
    const long k = n - non_finite;
    const double d = v - w_mean;
    w_mean += d / double(k);
    w_m2 += d * (v - w_mean);
    if (k == 1) {
      t_first = t;
    } else if (t > prev_t) {  // a stage's end and the next stage's start may share a time
      const double dt = t - prev_t, dv = v - prev_v;
      d_sq += dv * dv / dt, d_sum += dv, d_time += dt;
    }
    t_last = t, prev_t = t, prev_v = v;
  }
  // Every field, in order, for checkpoints (counts as doubles: exact to 2^53).
  std::vector<double> state() const {
    return {min, max, sum, double(n), double(non_finite), t_min, t_max, w_mean, w_m2, t_first, t_last,
            prev_t, prev_v, d_sq, d_sum, d_time};
  }
  bool restore(const std::vector<double>& s) {
    if (s.size() != 16) return false;
    min = s[0], max = s[1], sum = s[2], n = long(s[3]), non_finite = long(s[4]), t_min = s[5], t_max = s[6];
    w_mean = s[7], w_m2 = s[8], t_first = s[9], t_last = s[10], prev_t = s[11], prev_v = s[12];
    d_sq = s[13], d_sum = s[14], d_time = s[15];
    return true;
  }
  double mean() const { return sum / double(n); }
  double std_dev() const { return n > 0 ? std::sqrt(std::max(w_m2, 0.0) / double(n)) : 0.0; }  // of the samples (/ n)
  // Rice's mean up-crossing period; NaN without variation.
  double upcrossing_period() const {
    if (!(d_time > 0)) return std::numeric_limits<double>::quiet_NaN();
    const double vd = d_sq / d_time - (d_sum / d_time) * (d_sum / d_time);
    const double s = std_dev();
    return vd > 0 && s > 0 ? 2 * M_PI * s / std::sqrt(vd) : std::numeric_limits<double>::quiet_NaN();
  }

  // {min, max, mean, std, t_min, t_max} (+ non_finite where there were any);
  // `static_value` (NaN: none) adds it and the DAF, the extreme on its side
  // over it; `irregular` adds the up-crossing period and the most probable
  // maximum and minimum of a Gaussian narrow-band process over the record,
  // mean +- sigma sqrt(2 ln N), N = duration / Tz (Rayleigh maxima).
  nlohmann::json to_json(double static_value = std::numeric_limits<double>::quiet_NaN(),
                         bool irregular = false) const {
    if (n == 0) return nullptr;
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    if (non_finite > 0) return {{"min", nan}, {"max", nan}, {"mean", nan}, {"std", nan}, {"non_finite", non_finite}};
    nlohmann::json j = {{"min", min}, {"max", max}, {"mean", mean()}, {"std", std_dev()},
                        {"t_min", t_min}, {"t_max", t_max}};
    if (std::isfinite(static_value)) {
      j["static"] = static_value;
      if (static_value != 0) j["daf"] = (static_value > 0 ? max : min) / static_value;
    }
    if (irregular) {
      const double tz = upcrossing_period(), N = (t_last - t_first) / tz;
      j["upcrossing_period"] = tz;  // NaN (null) for a constant column
      const double r = N > 1 ? std_dev() * std::sqrt(2 * std::log(N)) : nan;
      j["mpm_max"] = mean() + r;
      j["mpm_min"] = mean() - r;
    }
    return j;
  }
};

}  // namespace offdyn

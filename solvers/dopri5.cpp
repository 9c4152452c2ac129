// `dopri5`: Dormand-Prince 5(4) with FSAL, a PI step-size controller
// (Hairer, Norsett & Wanner, Solving ODEs I, II.4-5) and 4th-order dense
// output, so results land on the output grid without shortening steps.
#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "engine/integrator.hpp"
#include "engine/system.hpp"
#include "solvers/solvers.hpp"

namespace offdyn {
namespace {

// Butcher tableau of Dormand & Prince (1980).
constexpr double c2 = 1. / 5, c3 = 3. / 10, c4 = 4. / 5, c5 = 8. / 9;
constexpr double a21 = 1. / 5;
constexpr double a31 = 3. / 40, a32 = 9. / 40;
constexpr double a41 = 44. / 45, a42 = -56. / 15, a43 = 32. / 9;
constexpr double a51 = 19372. / 6561, a52 = -25360. / 2187, a53 = 64448. / 6561, a54 = -212. / 729;
constexpr double a61 = 9017. / 3168, a62 = -355. / 33, a63 = 46732. / 5247, a64 = 49. / 176,
                 a65 = -5103. / 18656;
constexpr double a71 = 35. / 384, a73 = 500. / 1113, a74 = 125. / 192, a75 = -2187. / 6784,
                 a76 = 11. / 84;
// Error estimate: 5th- minus 4th-order weights.
constexpr double e1 = 71. / 57600, e3 = -71. / 16695, e4 = 71. / 1920, e5 = -17253. / 339200,
                 e6 = 22. / 525, e7 = -1. / 40;
// Dense output coefficients (Hairer's contd5).
constexpr double d1 = -12715105075. / 11282082432, d3 = 87487479700. / 32700410799,
                 d4 = -10690763975. / 1880347072, d5 = 701980252875. / 199316789632,
                 d6 = -1453857185. / 822651844, d7 = 69997945. / 29380423;

class Dopri5 : public Integrator {
 public:
  Dopri5(double rtol, double atol, double max_step, double initial_step)
      : rtol_(rtol), atol_(atol), max_step_(max_step), h0_(initial_step) {}

  IntegrationResult integrate(System& sys, std::vector<double>& y, double t0, double t_end,
                              double dt_out, OutputSink& sink, SolverStats& stats) override {
    const std::size_t n = y.size();
    for (auto* v : {&k1_, &k2_, &k3_, &k4_, &k5_, &k6_, &k7_, &y1_, &tmp_, &r1_, &r2_, &r3_, &r4_, &r5_, &yout_})
      v->assign(n, 0.0);
    const auto times = output_times(t0, t_end, dt_out);
    std::size_t next = 1;
    const long rhs0 = sys.rhs_count();
    double t = t0;
    const double hmax = std::min(max_step_ > 0 ? max_step_ : INFINITY, t_end - t0);
    double h = 0, err_old = 1e-4;
    bool last_rejected = false;
    // A checkpoint, after an accepted step: {t, h, err_old, last_rejected,
    // next output index, k1 (FSAL: f at the step's end, with the history
    // variables it was evaluated with, so it is kept rather than recomputed)}.
    if (const std::vector<double>* r = sink.resume_state()) {
      t = (*r)[0], h = (*r)[1], err_old = (*r)[2], last_rejected = (*r)[3] != 0, next = std::size_t((*r)[4]);
      std::copy(r->begin() + 5, r->end(), k1_.begin());
    } else {
      sink.sample(t0, y.data());
      sys.rhs(t, y.data(), k1_.data());
      h = h0_ > 0 ? h0_ : initial_step(sys, t, y, hmax);
    }
    while (t < t_end && next < times.size()) {
      if (t + h > t_end) h = t_end - t;
      const double h_min = 16 * std::numeric_limits<double>::epsilon() * std::max(1.0, std::abs(t));
      if (h < h_min) {
        stats.rhs_evaluations = sys.rhs_count() - rhs0;
        std::ostringstream m;
        m << "step size underflow at t = " << t << " s (h = " << h
          << "): the problem is too stiff or discontinuous for dopri5 at rtol " << rtol_;
        return {false, t, m.str()};
      }
      stage(sys, t, h, y);
      const double err = error_norm(y);
      if (!std::isfinite(err) || err > 1.0) {  // reject and shrink
        ++stats.rejected_steps;
        const double fac = std::isfinite(err) ? std::max(0.2, 0.9 * std::pow(err, -0.2)) : 0.1;
        h *= last_rejected ? std::min(fac, 0.5) : fac;
        last_rejected = true;
        continue;
      }
      // Accepted: dense-output polynomial on [t, t + h], then outputs inside it.
      for (std::size_t i = 0; i < n; ++i) {
        const double dy = y1_[i] - y[i], bspl = h * k1_[i] - dy;
        r1_[i] = y[i];
        r2_[i] = dy;
        r3_[i] = bspl;
        r4_[i] = dy - h * k7_[i] - bspl;
        r5_[i] = h * (d1 * k1_[i] + d3 * k3_[i] + d4 * k4_[i] + d5 * k5_[i] + d6 * k6_[i] + d7 * k7_[i]);
      }
      const double t_new = (t + h >= t_end - 1e-12 * std::max(1.0, std::abs(t_end))) ? t_end : t + h;
      ++stats.steps;
      // An element's fault (a rope at its floor) stops the run as a divergence does.
      std::string bad = sys.fault();
      const char* what = bad.empty() ? "diverged" : "stopped";
      if (bad.empty()) bad = sys.check(y1_.data());
      if (!bad.empty()) {
        stats.rhs_evaluations = sys.rhs_count() - rhs0;
        std::ostringstream m;
        m << what << " at t = " << t_new << " s (step " << stats.steps << ", h = " << h << "): " << bad;
        return {false, t_new, m.str()};
      }
      while (next < times.size() && times[next] <= t_new + 1e-12 * std::max(1.0, std::abs(t_new))) {
        const double th = (times[next] - t) / h, th1 = 1 - th;
        for (std::size_t i = 0; i < n; ++i)
          yout_[i] = r1_[i] + th * (r2_[i] + th1 * (r3_[i] + th * (r4_[i] + th1 * r5_[i])));
        sys.project(times[next], yout_.data());
        sink.sample(times[next], yout_.data());
        ++next;
      }
      y.swap(y1_);
      sys.project(t_new, y.data());
      sys.commit(t_new, y.data());  // accepted: history variables move on (the outputs above read the old ones)
      k1_.swap(k7_);  // FSAL
      if (sys.has_constraints()) sys.rhs(t_new, y.data(), k1_.data());  // projection moved y
      t = t_new;
      // PI controller (Gustafsson): beta = 0.04, alpha = 0.2 - 0.75 beta.
      const double e = std::max(err, 1e-10);
      double fac = 0.9 * std::pow(e, -0.17) * std::pow(err_old, 0.04);
      fac = std::clamp(fac, 0.2, 10.0);
      if (last_rejected) fac = std::min(fac, 1.0);
      err_old = e;
      last_rejected = false;
      h = std::min(h * fac, hmax);
      if (sink.checkpoint_due(t)) {
        ckpt_.assign({t, h, err_old, 0.0, double(next)});
        ckpt_.insert(ckpt_.end(), k1_.begin(), k1_.end());
        sink.checkpoint(t, y, ckpt_);
      }
    }
    stats.rhs_evaluations = sys.rhs_count() - rhs0;
    return {true, t_end, {}};
  }

  bool checkpoints() const override { return true; }
  std::string describe() const override {
    std::ostringstream s;
    s << "dopri5 rtol=" << rtol_ << " atol=" << atol_;
    if (max_step_ > 0) s << " max_step=" << max_step_;
    return s.str();
  }

 private:
  void stage(System& sys, double t, double h, const std::vector<double>& y) {
    const std::size_t n = y.size();
    for (std::size_t i = 0; i < n; ++i) tmp_[i] = y[i] + h * a21 * k1_[i];
    sys.rhs(t + c2 * h, tmp_.data(), k2_.data());
    for (std::size_t i = 0; i < n; ++i) tmp_[i] = y[i] + h * (a31 * k1_[i] + a32 * k2_[i]);
    sys.rhs(t + c3 * h, tmp_.data(), k3_.data());
    for (std::size_t i = 0; i < n; ++i) tmp_[i] = y[i] + h * (a41 * k1_[i] + a42 * k2_[i] + a43 * k3_[i]);
    sys.rhs(t + c4 * h, tmp_.data(), k4_.data());
    for (std::size_t i = 0; i < n; ++i)
      tmp_[i] = y[i] + h * (a51 * k1_[i] + a52 * k2_[i] + a53 * k3_[i] + a54 * k4_[i]);
    sys.rhs(t + c5 * h, tmp_.data(), k5_.data());
    for (std::size_t i = 0; i < n; ++i)
      tmp_[i] = y[i] + h * (a61 * k1_[i] + a62 * k2_[i] + a63 * k3_[i] + a64 * k4_[i] + a65 * k5_[i]);
    sys.rhs(t + h, tmp_.data(), k6_.data());
    for (std::size_t i = 0; i < n; ++i)
      y1_[i] = y[i] + h * (a71 * k1_[i] + a73 * k3_[i] + a74 * k4_[i] + a75 * k5_[i] + a76 * k6_[i]);
    sys.rhs(t + h, y1_.data(), k7_.data());
    for (std::size_t i = 0; i < n; ++i)
      tmp_[i] = h * (e1 * k1_[i] + e3 * k3_[i] + e4 * k4_[i] + e5 * k5_[i] + e6 * k6_[i] + e7 * k7_[i]);
  }

  double error_norm(const std::vector<double>& y) const {  // RMS of scaled error (in tmp_)
    double s = 0;
    const std::size_t n = y.size();
    for (std::size_t i = 0; i < n; ++i) {
      const double sc = atol_ + rtol_ * std::max(std::abs(y[i]), std::abs(y1_[i]));
      s += (tmp_[i] / sc) * (tmp_[i] / sc);
    }
    return n ? std::sqrt(s / n) : 0.0;
  }

  // Hairer's starting step: from the sizes of y, f and an estimate of f'.
  double initial_step(System& sys, double t, const std::vector<double>& y, double hmax) {
    const std::size_t n = y.size();
    double dnf = 0, dny = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double sc = atol_ + rtol_ * std::abs(y[i]);
      dnf += (k1_[i] / sc) * (k1_[i] / sc);
      dny += (y[i] / sc) * (y[i] / sc);
    }
    double h = (dnf <= 1e-10 || dny <= 1e-10) ? 1e-6 : 0.01 * std::sqrt(dny / dnf);
    h = std::min(h, hmax);
    for (std::size_t i = 0; i < n; ++i) tmp_[i] = y[i] + h * k1_[i];
    sys.rhs(t + h, tmp_.data(), k2_.data());
    double der2 = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double sc = atol_ + rtol_ * std::abs(y[i]);
      der2 += ((k2_[i] - k1_[i]) / sc) * ((k2_[i] - k1_[i]) / sc);
    }
    der2 = std::sqrt(der2) / h;
    const double der12 = std::max(der2, std::sqrt(dnf));
    const double h1 = der12 <= 1e-15 ? std::max(1e-6, h * 1e-3) : std::pow(0.01 / der12, 0.2);
    return std::min({100 * h, h1, hmax});
  }

  double rtol_, atol_, max_step_, h0_;
  std::vector<double> k1_, k2_, k3_, k4_, k5_, k6_, k7_, y1_, tmp_, r1_, r2_, r3_, r4_, r5_, yout_, ckpt_;
};

}  // namespace

void register_dopri5(Registry& reg) {
  TypeInfo t;
  t.name = "dopri5";
  t.category = Category::Solver;
  t.summary = "Dormand-Prince 5(4), adaptive step with error control, dense output on the output grid";
  t.params = {param("rtol", PType::Number, "relative tolerance").gt(0).def(1e-6),
              param("atol", PType::Number, "absolute tolerance").gt(0).def(1e-8),
              param("max_step", PType::Number, "largest step; 0 = no limit").u("s").ge(0).def(0.0),
              param("initial_step", PType::Number, "first step; 0 = automatic").u("s").ge(0).def(0.0)};
  t.make_solver = [](const ParamReader& r) {
    return std::make_shared<Dopri5>(r.number("rtol"), r.number("atol"), r.number("max_step"),
                                    r.number("initial_step"));
  };
  reg.add(std::move(t));
}

}  // namespace offdyn

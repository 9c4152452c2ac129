// `rk4`: the classical fixed-step Runge-Kutta method (the seed's choice).
// Each output interval is split into equal steps no longer than dt, so
// outputs fall on steps and need no interpolation. Every
// StabilityWatch::every steps it checks that no element has stiffened past
// what the step allows (a rope hauled in), and stops the run if one has.
#include <chrono>
#include <cmath>
#include <sstream>

#include "engine/integrator.hpp"
#include "engine/stability.hpp"
#include "engine/system.hpp"
#include "solvers/solvers.hpp"

namespace offdyn {
namespace {

class Rk4 : public Integrator {
 public:
  explicit Rk4(double dt) : dt_(dt) {}

  IntegrationResult integrate(System& sys, std::vector<double>& y, double t0, double t_end,
                              double dt_out, OutputSink& sink, SolverStats& stats) override {
    const std::size_t n = y.size();
    k1_.resize(n), k2_.resize(n), k3_.resize(n), k4_.resize(n), tmp_.resize(n);
    const auto times = output_times(t0, t_end, dt_out);
    const long rhs0 = sys.rhs_count();
    StabilityWatch watch(sys.model(), stability_bound());
    long since_watch = 0;
    // A checkpoint (after an output sample: rk4 keeps nothing between
    // intervals but y) is {the output index, the stability watch's count and bound}.
    std::size_t first = 1;
    const std::vector<double>* resume = sink.resume_state();
    if (resume) {
      first = std::size_t((*resume)[0]) + 1, since_watch = long((*resume)[1]);
    } else {
      sink.sample(t0, y.data());
    }
    for (std::size_t j = first; j < times.size(); ++j) {
      const double span = times[j] - times[j - 1];
      const long steps = std::max(1L, long(std::ceil(span / dt_ - 1e-9)));
      const double h = span / steps;
      if (j == first) resume ? watch.resume((*resume)[2]) : watch.start(sys, t0, y.data(), h);
      for (long s = 0; s < steps; ++s) {
        const double t = times[j - 1] + s * h;
        step(sys, t, h, y);
        ++stats.steps;
        // An element's fault (a rope at its floor) stops the run as a divergence does.
        std::string bad = sys.fault();
        const char* what = "stopped";
        if (bad.empty()) bad = sys.check(y.data()), what = "diverged";
        if (bad.empty() && ++since_watch >= StabilityWatch::every)
          since_watch = 0, bad = watch.check(sys, t + h, y.data(), h), what = "stopped";
        if (!bad.empty()) {
          stats.rhs_evaluations = sys.rhs_count() - rhs0;
          std::ostringstream m;
          m << what << " at t = " << t + h << " s (step " << stats.steps << ", dt = " << h << "): " << bad;
          return {false, t + h, m.str()};
        }
        sys.commit(t + h, y.data());  // the step is accepted: history variables move on
      }
      sink.sample(times[j], y.data());
      if (sink.checkpoint_due(times[j])) sink.checkpoint(times[j], y, {double(j), double(since_watch), watch.allowed()});
    }
    stats.rhs_evaluations = sys.rhs_count() - rhs0;
    return {true, t_end, {}};
  }

  bool checkpoints() const override { return true; }
  double fixed_step() const override { return dt_; }
  // RK4's stability region reaches 2.83 along the imaginary axis and 2.79 along
  // the negative real axis; 2.78 covers an oscillator with any damping ratio.
  double stability_bound() const override { return 2.78; }

  std::string describe() const override {
    std::ostringstream s;
    s << "rk4 dt=" << dt_;
    return s.str();
  }

 private:
  void step(System& sys, double t, double h, std::vector<double>& y) {
    const std::size_t n = y.size();
    sys.rhs(t, y.data(), k1_.data());
    for (std::size_t i = 0; i < n; ++i) tmp_[i] = y[i] + 0.5 * h * k1_[i];
    sys.rhs(t + 0.5 * h, tmp_.data(), k2_.data());
    for (std::size_t i = 0; i < n; ++i) tmp_[i] = y[i] + 0.5 * h * k2_[i];
    sys.rhs(t + 0.5 * h, tmp_.data(), k3_.data());
    for (std::size_t i = 0; i < n; ++i) tmp_[i] = y[i] + h * k3_[i];
    sys.rhs(t + h, tmp_.data(), k4_.data());
    for (std::size_t i = 0; i < n; ++i) y[i] += h / 6 * (k1_[i] + 2 * k2_[i] + 2 * k3_[i] + k4_[i]);
    sys.project(t + h, y.data());
  }

  double dt_;
  std::vector<double> k1_, k2_, k3_, k4_, tmp_;
};

}  // namespace

void register_rk4(Registry& reg) {
  TypeInfo t;
  t.name = "rk4";
  t.category = Category::Solver;
  t.summary = "classical 4th-order Runge-Kutta, fixed step (outputs fall on steps)";
  t.params = {param("dt", PType::Number, "largest time step").u("s").gt(0).def(1e-3)};
  t.make_solver = [](const ParamReader& r) { return std::make_shared<Rk4>(r.number("dt")); };
  reg.add(std::move(t));
}

}  // namespace offdyn

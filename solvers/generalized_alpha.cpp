// `generalized_alpha`: the generalised-alpha method for first-order systems
// (Jansen, Whiting & Hulbert 2000) on y' = f(t, y): second-order accurate,
// with the high-frequency damping set by rho_inf (1: none, 0: annihilates
// the highest frequencies in one step). Implicit: Newton on y'_{n+1} with
// the iteration matrix alpha_m I - alpha_f gamma h J, J = df/dy by coloured
// finite differences, factorised by KLU and reused until Newton slows down.
// Joints enter through the Schur complement in f and the projection after
// each step, as in the explicit solvers (not the Arnold-Bruls index-3 form).
#include <cmath>
#include <sstream>

#include "engine/integrator.hpp"
#include "engine/jacobian.hpp"
#include "engine/system.hpp"
#include "solvers/solvers.hpp"
#include "solvers/sparse_lu.hpp"

namespace offdyn {
namespace {

class GeneralizedAlpha : public Integrator {
 public:
  GeneralizedAlpha(double dt, double rho, double newton_tol) : dt_(dt), rho_(rho), tol_(newton_tol) {
    am_ = 0.5 * (3 - rho) / (1 + rho);
    af_ = 1 / (1 + rho);
    gamma_ = 0.5 + am_ - af_;
  }

  IntegrationResult integrate(System& sys, std::vector<double>& y, double t0, double t_end, double dt_out,
                              OutputSink& sink, SolverStats& stats) override {
    const int n = int(y.size());
    FdJacobian jac(sys);
    const long rhs0 = sys.rhs_count();
    std::vector<double> yd(n), yd1(n), y1(n), yaf(n), r(n), f(n);
    sys.rhs(t0, y.data(), yd.data());
    A_ = jac.matrix();
    diag_.clear();
    for (int c = 0; c < n; ++c)
      for (int k = A_.outerIndexPtr()[c]; k < A_.outerIndexPtr()[c + 1]; ++k)
        if (A_.innerIndexPtr()[k] == c) diag_.push_back(k);
    bool fresh = false;
    double h_factored = -1;
    auto refresh = [&](double t, const double* yy, const double* ff, double h) {
      jac.evaluate(t, yy, ff);
      ++stats.jacobians;
      fresh = true;
      return factor(jac, h, h_factored);
    };
    const auto times = output_times(t0, t_end, dt_out);
    sink.sample(t0, y.data());
    if (!refresh(t0, y.data(), yd.data(), std::min(dt_, t_end - t0)))
      return fail(sys, rhs0, stats, t0, "the iteration matrix is singular at the start");
    for (std::size_t j = 1; j < times.size(); ++j) {
      const double span = times[j] - times[j - 1];
      const long steps = std::max(1L, long(std::ceil(span / dt_ - 1e-9)));
      const double h = span / steps;
      for (long s = 0; s < steps; ++s) {
        const double t = times[j - 1] + s * h;
        if (h != h_factored && !factor(jac, h, h_factored))
          return fail(sys, rhs0, stats, t, "the iteration matrix is singular");
        bool converged = false;
        for (int attempt = 0; attempt < 2 && !converged; ++attempt) {
          yd1 = yd;  // predictor: constant rate
          for (int it = 0; it < 8; ++it) {
            for (int i = 0; i < n; ++i) {
              y1[i] = y[i] + h * yd[i] + h * gamma_ * (yd1[i] - yd[i]);
              yaf[i] = y[i] + af_ * (y1[i] - y[i]);
            }
            sys.rhs(t + af_ * h, yaf.data(), f.data());
            double norm = 0;
            for (int i = 0; i < n; ++i) r[i] = -(yd[i] + am_ * (yd1[i] - yd[i]) - f[i]);
            if (!lu_.solve(r.data())) break;
            for (int i = 0; i < n; ++i) {
              yd1[i] += r[i];
              const double dy = h * gamma_ * r[i], sc = 1e-8 + tol_ * std::abs(y1[i]);
              norm = std::max(norm, std::abs(dy) / sc);
            }
            if (!std::isfinite(norm)) break;
            if (norm < 1) {
              converged = true;
              break;
            }
          }
          // Slow Newton: a fresh Jacobian at the current point and one more try.
          if (!converged && !(fresh && attempt == 0)) {
            if (!refresh(t, y.data(), yd.data(), h)) break;
          } else if (!converged) {
            break;
          }
        }
        if (!converged) {
          std::ostringstream m;
          m << "Newton did not converge at t = " << t << " s (h = " << h << ")";
          return fail(sys, rhs0, stats, t, m.str());
        }
        fresh = false;
        for (int i = 0; i < n; ++i) y[i] = y[i] + h * yd[i] + h * gamma_ * (yd1[i] - yd[i]);
        sys.project(t + h, y.data());
        yd.swap(yd1);
        ++stats.steps;
        const std::string bad = sys.check(y.data());
        if (!bad.empty()) {
          std::ostringstream m;
          m << "diverged at t = " << t + h << " s (step " << stats.steps << "): " << bad;
          return fail(sys, rhs0, stats, t + h, m.str());
        }
      }
      sink.sample(times[j], y.data());
    }
    stats.rhs_evaluations = sys.rhs_count() - rhs0;
    return {true, t_end, {}};
  }

  std::string describe() const override {
    std::ostringstream s;
    s << "generalized_alpha dt=" << dt_ << " rho_inf=" << rho_;
    return s.str();
  }
  double fixed_step() const override { return 0; }  // implicit: no explicit stability limit

 private:
  bool factor(const FdJacobian& jac, double h, double& h_factored) {
    const Eigen::SparseMatrix<double>& J = jac.matrix();
    const double c = -af_ * gamma_ * h;
    for (int k = 0; k < J.nonZeros(); ++k) A_.valuePtr()[k] = c * J.valuePtr()[k];
    for (int k : diag_) A_.valuePtr()[k] += am_;
    h_factored = h;
    return lu_.factor(A_);
  }
  IntegrationResult fail(System& sys, long rhs0, SolverStats& stats, double t, const std::string& msg) {
    stats.rhs_evaluations = sys.rhs_count() - rhs0;
    return {false, t, msg};
  }

  double dt_, rho_, tol_, am_, af_, gamma_;
  Eigen::SparseMatrix<double> A_;
  std::vector<int> diag_;
  SparseLU lu_;
};

}  // namespace

void register_generalized_alpha(Registry& reg) {
  TypeInfo t;
  t.name = "generalized_alpha";
  t.category = Category::Solver;
  t.summary = "implicit generalised-alpha (first-order form), fixed step, Newton with a coloured-FD sparse "
              "Jacobian and KLU; rho_inf sets the high-frequency damping";
  t.params = {param("dt", PType::Number, "time step").u("s").gt(0).def(1e-3),
              param("rho_inf", PType::Number, "spectral radius at infinite frequency").ge(0).le(1).def(0.8),
              param("newton_tolerance", PType::Number, "relative size of the last Newton correction").gt(0).def(1e-8)};
  t.make_solver = [](const ParamReader& r) {
    return std::make_shared<GeneralizedAlpha>(r.number("dt"), r.number("rho_inf"), r.number("newton_tolerance"));
  };
  reg.add(std::move(t));
}

}  // namespace offdyn

// The generalized_alpha solver's class, shared by its two files:
// generalized_alpha.cpp (the steps, their size control and checkpoints'
// place in the run) and generalized_alpha_newton.cpp (the Newton system of
// a step: residual, iteration matrix, constraints, and the state a
// checkpoint carries). Internal to solvers/.
#pragma once
#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "engine/integrator.hpp"
#include "engine/system.hpp"
#include "solvers/newton_pattern.hpp"
#include "solvers/solvers.hpp"
#include "solvers/sparse_lu.hpp"

namespace offdyn {

// The error-controlled step size (`adaptive` and its settings).
struct StepControl {
  bool adaptive = false;
  double rtol = 1e-3, atol = 1e-6, min_step = 1e-8, max_step = 0;  // max_step 0: no limit
};

class GeneralizedAlpha : public Integrator {
 public:
  GeneralizedAlpha(double dt, double rho, double tol, Differenced what, const StepControl& ctl)
      : dt_(dt), rho_(rho), tol_(tol), ctl_(ctl), what_(what) {
    am_ = (2 * rho - 1) / (rho + 1);
    af_ = rho / (rho + 1);
    gamma_ = 0.5 + af_ - am_;
    beta_ = 0.25 * (gamma_ + 0.5) * (gamma_ + 0.5);
    max_step_ = ctl.max_step > 0 ? std::max(ctl.max_step, ctl.min_step) : INFINITY;
    // A matrix factored for a step within 5 % of h is kept (its mass term,
    // ~1/h^2, is then within ~10 %: Newton contracts by ~0.1 per iteration
    // and rebuilds it itself when that is too slow). Fixed steps keep the
    // old rule: the same h up to the round-off of span / steps.
    reuse_ = ctl.adaptive ? kReuse : 1e-9;
  }

  IntegrationResult integrate(System& sys, std::vector<double>& y, double t0, double t_end, double dt_out,
                              OutputSink& sink, SolverStats& stats) override;
  bool checkpoints() const override { return true; }

  std::string describe() const override;
 private:
  bool interval(System& sys, std::vector<double>& y, const OutputTimes& times, std::size_t j, OutputSink& sink,
                SolverStats& stats);
  void count_dropped(System& sys, SolverStats& stats) const;  // summary.json: redundant rows per joint
  std::vector<double> checkpoint(std::size_t j) const;
  std::size_t resume(System& sys, const std::vector<double>& y, const std::vector<double>& c, const OutputTimes& times,
                     SolverStats& stats);
  bool fixed_interval(System& sys, std::vector<double>& y, double t0, double t1, SolverStats& stats);
  bool adaptive_interval(System& sys, std::vector<double>& y, double t0, double t1, SolverStats& stats);
  enum class Attempt { Accepted, Rejected, Failed };

  Attempt attempt(System& sys, std::vector<double>& y, double t, double h, SolverStats& stats);
  bool shrink(double t, double h, double next, const std::string& why);
  void propose(double ideal, bool estimated);
  double error_norm(double h, int& order);
  void setup(System& sys);
  bool advance(System& sys, std::vector<double>& y, double t0, double h, int depth, SolverStats& stats);
  bool step(System& sys, std::vector<double>& y, double t1, double h, SolverStats& stats);
  bool solve(System& sys, std::vector<double>& y, double t1, double h, SolverStats& stats);
  bool accept(System& sys, std::vector<double>& y, double t1, double h, SolverStats& stats);
  bool refresh(System& sys, const std::vector<double>& y, double t1, double h, SolverStats& stats);
  void step_state(double h);
  void set_state(const System& sys, std::vector<double>& out, const std::vector<double>& y, double h) const;
  void residual(System& sys, const std::vector<double>& y, double t1, double h, std::vector<double>& r);
  bool jacobian(System& sys, const std::vector<double>& y, double t1, double h, SolverStats& stats);
  void iterate_state(const System& sys, const std::vector<double>& y, double h);
  void multiplier_columns(System& sys);
  bool element_jacobian(System& sys, const std::vector<double>& y, double t1, double h);
  int enabled_rows(System& sys) const;
  bool newton(System& sys, const std::vector<double>& y, double t1, double h, SolverStats& stats);
  bool constraints_met(System& sys, const std::vector<double>& y, double t1, double h);
  IntegrationResult fail(System& sys, long rhs0, SolverStats& stats, double t, const std::string& msg);
  double dt_, rho_, tol_, am_, af_, gamma_, beta_;
  StepControl ctl_;
  Differenced what_ = Differenced::Nothing;  // the `jacobian` setting
  bool use_analytic_ = false;                 // NonAnalytic and some element has an analytic Jacobian
  struct RowEntry {  // Differenced::Nothing: a constraint row's entries on one of its dynamic bodies
    int row = 0, side = 0, body = 0;  // side 0: body1 (J1), 1: body2 (J2)
    int index[6] = {};                // value indices of (row, the body's dq columns)
  };
  std::vector<RowEntry> row_entries_;
  double max_step_ = INFINITY, reuse_ = 1e-9;
  double hw_ = 0;                      // adaptive: the working step (the controller's, after hysteresis)
  double speed_ = 0, step_speed_ = 0;  // adaptive: the scale V of error_norm, and the last step's
  bool rejected_ = false;              // adaptive: the last try was rejected
  // Bounds of err^(-1/order), the hysteresis band and its centre (propose)
  // and the matrix reuse ratio (see the constructor).
  static constexpr double kMinFactor = 0.2, kMaxFactor = 2, kLow = 1.05, kHigh = 1.6, kReuse = 0.05;
  static constexpr double kCentre = 1.2961481396815722;  // sqrt(kLow kHigh)
  double size_ = 1;  // largest body distance from the origin at the start
  const double eps_ = 1e-7;
  static constexpr int kMaxIterations = 25, kMaxRefreshes = 3, kMaxHalvings = 5;
  // A matrix built from element blocks costs about four residuals: one from
  // earlier steps is rebuilt when more than two further iterations are
  // foreseen (with four, bench/scenes/line_heave.json at dt = 5 ms took 29 %
  // more evaluations and 20 % more instructions; the same at 10 ms and
  // adaptive); one made in this step, or one from differences (7 to 20
  // residuals), when more than four are.
  static constexpr double kStaleAhead = 2, kFreshAhead = 4, kStaleTheta = 0.1, kSafety = 0.1;
  double h_factored_ = -1, fail_t_ = 0;
  bool fresh_ = false;  // the matrix was made for this step (a new h)
  bool diverged_ = false;
  std::string failure_;
  int nu_ = 0, m_ = 0, factored_rows_ = 0;
  std::vector<char> dropped_;  // rows dependent on the others at the start (dependent_rows)
  bool row_on(const ConstraintSolver* cs, int k) const { return cs->row_enabled(k) && !dropped_[k]; }
  long residuals_ = 0;
  std::vector<std::vector<int>> groups_, col_rows_, index_;
  std::vector<int> diag_, uoff_, ncoord_;  // NewtonPattern's
  std::vector<Mat3> tangent_;  // per body: T(h x) of its rotation increment
  Eigen::SparseMatrix<double> A_;
  SparseLU lu_;
  std::vector<double> v_, a_, vd_, lam_, x_, r_, rp_, a1_, v1_, vd1_, unit_, gt_, ytrial_;
};

}  // namespace offdyn

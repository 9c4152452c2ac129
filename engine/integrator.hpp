// The interface every time integrator implements over the assembled System.
#pragma once
#include <string>
#include <utility>
#include <vector>

namespace offdyn {

class System;

struct SolverStats {
  long steps = 0;
  long rhs_evaluations = 0;
  long rejected_steps = 0;
  long jacobians = 0;
  long jacobian_evaluations = 0;  // of rhs_evaluations: spent on finite-difference Jacobians
  long switch_events = 0;  // roots of element switch functions located (idas)
  // Joint closure over the output samples, where the solver measures it
  // (idas); -1: not measured.
  double constraint_drift = -1;  // largest |Phi| [m, rad]
  double velocity_drift = -1;    // largest |G u + rate| [m/s, rad/s]
  // Constraint rows taken out as redundant (idas), per joint: name, rows.
  // Their share of the reaction is read as 0; the split is not unique.
  std::vector<std::pair<std::string, int>> redundant_rows;
  double wall_seconds = 0;
};

// Receives the state at each output time t0, t0 + dt_out, ..., t_end.
//
// It also takes the checkpoints (output.checkpoint_every, engine/checkpoint.hpp)
// of the solvers that can write them (Integrator::checkpoints): after each
// accepted step whose samples are written, such a solver asks
// checkpoint_due(t), and when it is, hands over with checkpoint() what it
// needs besides y to go on exactly as if it had never stopped (its step
// size, controller and iteration-matrix state, the next output index). At
// the start of integrate it asks resume_state(): non-null, it continues
// from that state (y then holds the state at the checkpoint; t0 and t_end
// are still the stage's, so the output grid is the same) instead of
// starting at t0, and does not sample t0 again.
class OutputSink {
 public:
  virtual ~OutputSink() = default;
  virtual void sample(double t, const double* y) = 0;
  virtual bool checkpoint_due(double t) { return false; }
  virtual void checkpoint(double t, const std::vector<double>& y, const std::vector<double>& solver_state) {}
  virtual const std::vector<double>* resume_state() { return nullptr; }
};

struct IntegrationResult {
  bool ok = true;
  double t_stop = 0;
  std::string message;  // why it stopped, when not ok
};

class Integrator {
 public:
  virtual ~Integrator() = default;
  virtual IntegrationResult integrate(System& sys, std::vector<double>& y, double t0,
                                      double t_end, double dt_out, OutputSink& sink,
                                      SolverStats& stats) = 0;
  virtual std::string describe() const = 0;  // "rk4 dt=0.001"
  // Fixed step and the method's stability bound on |lambda| dt (0: adaptive or implicit).
  virtual double fixed_step() const { return 0; }
  virtual double stability_bound() const { return 0; }
  // It writes checkpoints and resumes from them (see OutputSink).
  virtual bool checkpoints() const { return false; }
};

struct StaticResult {
  bool ok = true;
  int iterations = 0;        // Newton iterations over all load steps
  int load_steps = 0;
  double force_residual = 0;  // largest |f - G^T lambda| at the end [N, N m]
  double constraint_residual = 0;
  bool relaxed = false;       // dynamic relaxation was needed
  long jacobians = 0;         // Newton matrices made
  long jacobian_evaluations = 0;  // force evaluations spent on their finite differences
  int jacobian_fallbacks = 0;     // load steps started over with finite differences of everything
  double force_scale = 0;         // F: the residual force is converged at tolerance * F [N]
  double force_tolerance = 0;     // tolerance * F, or the round-off floor where that was reached first [N]
  bool at_round_off_floor = false;  // stopped at the attainable floor above tolerance * F (see notes)
  // Stability of the equilibrium found: the number of directions of
  // negative stiffness on the joints' manifold (0: stable; -1: not checked),
  // restarts that left an unstable equilibrium, and free directions.
  int negative_stiffness_directions = -1;
  int stability_restarts = 0;
  std::vector<std::string> notes;     // what was done, for summary.json and stderr
  std::vector<std::string> warnings;  // a doubtful result: an unstable or neutral equilibrium, a drift
  std::string message;
};

// A static stage: finds q with f(q, t) - G^T lambda = 0, Phi(q, t) = 0,
// leaving y at the equilibrium (velocities zero) and t at the stage's end.
class StaticSolver {
 public:
  virtual ~StaticSolver() = default;
  virtual StaticResult solve(System& sys, std::vector<double>& y, double& t) = 0;
  virtual std::string describe() const = 0;
};

// Output times t0 + k*dt_out up to and including t_end (no tiny last
// interval), computed on demand: a long run at a fine output interval
// (1e10 samples) costs no memory before its first step.
class OutputTimes {
 public:
  OutputTimes(double t0, double t_end, double dt_out);
  std::size_t size() const { return n_; }
  double operator[](std::size_t k) const { return k + 1 == n_ ? t_end_ : t0_ + double(k) * dt_; }
  double back() const { return t_end_; }

 private:
  double t0_, t_end_, dt_;
  std::size_t n_ = 1;
};
inline OutputTimes output_times(double t0, double t_end, double dt_out) { return {t0, t_end, dt_out}; }

}  // namespace offdyn

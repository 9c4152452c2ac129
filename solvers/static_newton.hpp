// The `static` solver's Newton class, shared by its two halves:
// static_solver.cpp (load steps, Newton's iteration, its matrix, dynamic
// relaxation) and static_restarts.cpp (the stability check at the end of a
// stage and the ways out of an unstable equilibrium). Private to solvers/:
// the registry sees it only through register_static_solver.
#pragma once
#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "engine/integrator.hpp"
#include "engine/system.hpp"
#include "solvers/newton_pattern.hpp"
#include "solvers/sparse_lu.hpp"
#include "solvers/static_stability.hpp"

namespace offdyn {
namespace static_newton {

// Damping of a failed Newton step: mu M with mu = (2 pi / 1 s)^2, a pseudo
// spring that moves a free body by its load over about a second.
inline constexpr double kMu0 = 4 * M_PI * M_PI;
// Always a little of it: free rotations without any stiffness (a line's twist
// between two ball joints) are singular directions whose finite-difference
// noise would otherwise give huge steps; mu M of 1e-2/s^2 is far below any
// real stiffness and only in the Jacobian, so the equilibrium is unchanged.
inline constexpr double kMuMin = 1e-2;
// The round-off floor of the residual force, in units of eps |x| K_max (see newton()).
inline constexpr double kFloor = 1e2;
// Restarts from an unstable equilibrium before the stage gives up and warns.
inline constexpr int kMaxRestarts = 3;
// Displacement that leaves a saddle, as a fraction of the model's size: a
// start for the relaxation, which amplifies it along the unstable directions.
inline constexpr double kLeaveSaddle = 1e-2;
// Pseudo-time steps allowed to go from a saddle to a stable equilibrium.
inline constexpr int kMaxPseudoSteps = 500;
// Newton iterations of a try from part way down (pseudo_transient).
inline constexpr int kShortcutIterations = 50;
// Largest Newton system solved densely when KLU finds it singular.
inline constexpr int kDenseLimit = 3000;

}  // namespace static_newton

class StaticNewton : public StaticSolver {
 public:
  double tolerance = 1e-6, time = 0;
  int load_steps = 1, max_iterations = 50;
  bool relaxation = true, gravity_ramp = true;
  bool analytic = true;  // analytic element Jacobians where elements provide them
  StaticResult solve(System& sys, std::vector<double>& y, double& t) override;
  std::string describe() const override;
 private:
  static void zero_velocities(const Model& m, std::vector<double>& y);
  // r = [f - G^T lambda; Phi]
  void residual(System& sys, const std::vector<double>& y, double t, const Eigen::VectorXd& lambda, Eigen::VectorXd& r);
  // the total weight (with the current gravity scale), at least 1 N
  double scale_of(const Model& m) const;
  double merit(const Eigen::VectorXd& r, int nu, double F) const;
  void prepare(System& sys, const std::vector<double>& y);
  bool newton(System& sys, std::vector<double>& y, double t, StaticResult& res);
  // Full steps on trial where they raise the residual (newton()); off during
  // the stability restarts, which must keep going downhill from a saddle.
  bool watchdog_ = true;
  // The Newton step dx for the residual r at (y, lambda): the Jacobian's
  // columns of q by coloured forward differences (NewtonPattern), those of
  // lambda analytic (-G^T, 0), solved by KLU. The force rows get -mu M: with
  // mu > 0 (after a failed step) a damped, Levenberg-Marquardt-like step that
  // moves a body with no stiffness in some direction (a slack rope at the
  // start) along its load instead of stalling there. Constraint rows and
  // multiplier columns are equilibrated by the largest stiffness S, so the
  // (unit-scale) constraint rows of a stiff model are not lost in round-off.
  // If KLU finds the matrix singular (free mechanisms, redundant joints), the
  // same matrix is solved densely for the least-norm step.
  //
  // With analytic element Jacobians (NewtonPattern::analytic) the
  // differences are of the residual without those elements (one more
  // residual for its value at y) and their K = df/ddq is added: r = f - ...
  // so dr/ddq = +K.
  // The unscaled Newton matrix dr/d(dq, lambda) - mu M at (y, lambda) into
  // the values of the current pattern.
  void assemble(System& sys, const std::vector<double>& y, double t, const Eigen::VectorXd& lambda, const Eigen::VectorXd& r, double mu, StaticResult& res);
  Eigen::VectorXd step(System& sys, const std::vector<double>& y, double t, const Eigen::VectorXd& lambda, const Eigen::VectorXd& r, double mu, StaticResult& res);
  // The tangent stiffness at the converged (y, lambda_) (static_stability.hpp).
  StiffnessReport analyse(System& sys, const std::vector<double>& y, double t, StaticResult& res);
  // "nothing holds body 'b' moving along (1, 0, 0) against a load of 12 N",
  // or "" when every loaded direction has some stiffness.
  std::string describe_unheld(System& sys, const std::vector<double>& y, double t, StaticResult& res);
  // Dynamic relaxation moves bodies freely: say which moved most, and warn
  // when that is far (a part nothing holds slides until something stops it).
  void note_relaxation_drift(System& sys, const std::vector<double>& before, const std::vector<double>& after, StaticResult& res) const;
  // The stability check at the end of a stage and the restarts from an
  // unstable equilibrium (static_restarts.cpp).
  void check_stability(System& sys, std::vector<double>& y, double t, StaticResult& res);
  struct Snapshot {  // an equilibrium: state, multipliers, convergence record
    std::vector<double> y;
    Eigen::VectorXd lambda;
    StaticResult res;
  };
  void check_stability_from(System& sys, std::vector<double>& y, double t, StaticResult& res, Snapshot& current,
                            const std::function<void()>& restore);
  // The starts that assemblies offer (Model::static_starts), all at once,
  // from the present state: Newton from there, kept if it converges.
  bool try_offered_starts(System& sys, std::vector<double>& y, double t, StaticResult& res, const char* why);
  // Within the displacement that left the saddle (1.5 times it).
  bool near(const Model& m, const std::vector<double>& a, const std::vector<double>& b) const;
  // Pseudo-transient continuation (Kelley & Keyes 1998) on the gradient
  // flow M q' = f(q): implicit Euler steps (K + mu M) dq = f with the pseudo
  // time step 1/mu, which is the damped Newton step of step(). With mu above
  // the largest negative stiffness rate the matrix is positive definite on
  // the joints' manifold, each step lowers the potential energy (f . dq > 0),
  // and the unstable directions grow by about 1 + rate/mu per step instead
  // of being cancelled as Newton cancels them. mu then follows the residual
  // (switched evolution relaxation: mu <- mu |r| / |r_old|), so that the
  // steps become Newton's near the stable equilibrium. Each step costs a
  // Newton matrix: O(N) for a line.
  bool pseudo_transient(System& sys, std::vector<double>& y, double t, double rate, StaticResult& res);
  static double moved_by(const BodyDef& b, const std::vector<double>& from, const std::vector<double>& to);
  std::pair<double, double> extent(const Eigen::VectorXd& dq) const;  // largest translation, rotation
  // Dynamic relaxation: RK4 pseudo-dynamics; whenever the kinetic energy
  // passes a peak all velocities are set to zero (kinetic damping).
  void relax(System& sys, std::vector<double>& y, double t);
  std::unique_ptr<NewtonPattern> pattern_, fd_pattern_;  // fd_pattern_: the fallback (all differences)
  std::unique_ptr<SparseLU> lu_, fd_lu_;
  bool use_fd_ = false;
  std::vector<double> gt_;
  std::vector<bool> rotation_;     // velocity coordinates that are rotations
  std::vector<double> mass_diag_;  // mass or principal inertia per velocity coordinate
  double position_scale_ = 1;
  double stiffness_max_ = 1;       // the largest diagonal of the last Newton matrix
  Eigen::VectorXd lambda_;         // the multipliers of the last Newton solve
  double stage_force_scale_ = 0;   // the stage's F while restarts run (0: each Newton takes its own)
};

}  // namespace offdyn

// The end of a static stage: is the equilibrium stable (static_stability.hpp),
// and if not, the ways out of it: the starts that assemblies offer, then
// pseudo-transient continuation downhill; parts that nothing holds, named.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <functional>

#include "solvers/static_newton.hpp"

namespace offdyn {

using namespace static_newton;
namespace rl = rigid_layout;

// The tangent stiffness at the converged (y, lambda_) (static_stability.hpp).
StiffnessReport StaticNewton::analyse(System& sys, const std::vector<double>& y, double t, StaticResult& res) {
  const bool fd = use_fd_;
  use_fd_ = false;
  NewtonPattern& P = *pattern_;
  Eigen::VectorXd r(P.n);
  if (lambda_.size() != P.m) lambda_ = Eigen::VectorXd::Zero(P.m);
  residual(sys, y, t, lambda_, r);
  assemble(sys, y, t, lambda_, r, 0.0, res);
  StiffnessInput in;
  in.A = &P.A;
  in.nu = P.nu, in.nc = P.m;
  if (ConstraintSolver* cs = sys.constraint_solver())
    for (int k = 0; k < P.m; ++k) in.row_enabled.push_back(cs->row_enabled(k));
  in.mass_diag = mass_diag_;
  in.regularisation = kMuMin;
  in.residual = &r;
  in.uoff = P.uoff, in.ncoord = P.ncoord;
  StiffnessReport rep = analyse_stiffness(in);
  use_fd_ = fd;
  return rep;
}

// "nothing holds body 'b' moving along (1, 0, 0) against a load of 12 N",
// or "" when every loaded direction has some stiffness.
std::string StaticNewton::describe_unheld(System& sys, const std::vector<double>& y, double t, StaticResult& res) {
  const StiffnessReport rep = analyse(sys, y, t, res);
  const WeakDirection& d = rep.unheld;
  if (d.dq.size() == 0 || d.load <= tolerance * res.force_scale) return "";
  char buf[96];
  std::snprintf(buf, sizeof buf, " against a load of %.3g N (no stiffness in that direction)", d.load);
  return "nothing holds " + describe_direction(sys.model(), d, pattern_->uoff) + buf;
}

// Dynamic relaxation moves bodies freely: say which moved most, and warn
// when that is far (a part nothing holds slides until something stops it).
void StaticNewton::note_relaxation_drift(System& sys, const std::vector<double>& before, const std::vector<double>& after, StaticResult& res) const {
  const Model& m = sys.model();
  double worst = 0;
  int who = -1;
  for (std::size_t i = 0; i < m.bodies.size(); ++i) {
    if (!m.bodies[i].dynamic()) continue;
    const double d = moved_by(m.bodies[i], before, after);
    if (d > worst) worst = d, who = int(i);
  }
  if (who < 0) return;
  char buf[256];
  std::snprintf(buf, sizeof buf, "dynamic relaxation moved body '%s' by %.3g m (the most)", m.bodies[who].name.c_str(),
                worst);
  res.notes.push_back(buf);
}

// An equilibrium with directions of negative stiffness is a saddle (a
// slack line held straight and compressed, a column above its Euler load):
// the stage first tries the starts that assemblies offer, then leaves the
// saddle along those directions by a small displacement and follows the
// energy downhill by pseudo-transient continuation to the next
// equilibrium, up to kMaxRestarts times; an equilibrium still unstable
// after that, or one that cannot be checked, is a warning. (Dynamic
// relaxation was tried first: its kinetic-energy resets, triggered by
// the fast modes, stop a slow unstable mode from ever growing.) Whatever
// fails on the way, the stage ends at the equilibrium it had found, with
// that equilibrium's residuals, never at a half-way state.
void StaticNewton::check_stability(System& sys, std::vector<double>& y, double t, StaticResult& res) {
  // The equilibrium being checked: the one found, then each one a restart
  // reaches. A failed or returning restart goes back to it.
  Snapshot current{y, lambda_, res};
  auto restore = [&] {
    y = current.y, lambda_ = current.lambda;
    prepare(sys, y);
    res.force_residual = current.res.force_residual, res.constraint_residual = current.res.constraint_residual;
    res.force_scale = current.res.force_scale, res.force_tolerance = current.res.force_tolerance;
    res.at_round_off_floor = current.res.at_round_off_floor;
  };
  stage_force_scale_ = res.force_scale;  // restarts converge to the stage's own tolerance
  try {
    check_stability_from(sys, y, t, res, current, restore);
  } catch (const std::exception& e) {
    sys.skip_analytic(false);
    restore();
    res.negative_stiffness_directions = -1;
    res.warnings.push_back(std::string("the stability check failed (") + e.what() + "): the equilibrium is unchecked");
  }
  stage_force_scale_ = 0;
  sys.skip_analytic(false);
}

void StaticNewton::check_stability_from(System& sys, std::vector<double>& y, double t, StaticResult& res,
                                        Snapshot& current, const std::function<void()>& restore) {
  const Model& m = sys.model();
  bool left = false, starts_tried = m.static_starts.empty();
  for (int attempt = 0;; ++attempt) {
    const StiffnessReport rep = analyse(sys, y, t, res);
    if (!rep.factored) {
      res.negative_stiffness_directions = -1;
      res.warnings.push_back("the stability of the equilibrium could not be checked (a zero pivot in the tangent stiffness)");
      return;
    }
    res.negative_stiffness_directions = rep.negative;
    // Back near the equilibrium it left: the flow did not go away from it.
    // The equilibrium is the one it left (the continuation's end differs
    // from it only along a weak direction).
    const bool returned = left && near(m, current.y, y);
    if (returned) restore();
    left = false;
    if (rep.negative > 0 && returned) {
      // sym(K) is the energy's Hessian only where the loads are conservative.
      // The SDEs' rotation-vector law with unequal bending and torsion is not,
      // and its symmetric part can show a negative twist direction at an
      // equilibrium that the flow returns to: a note. Any other direction
      // (a body moving) that returns may be a saddle that Newton found
      // again: a warning, with the count kept.
      bool twist_only = true;
      for (const WeakDirection& d : rep.unstable) twist_only = twist_only && d.turning;
      char buf[320];
      std::snprintf(buf, sizeof buf, "the symmetric part of the tangent stiffness has %d negative direction%s (the worst "
                    "%s, %.3g 1/s^2); displaced along them the state returns to this equilibrium",
                    rep.negative, rep.negative == 1 ? "" : "s", describe_direction(m, rep.unstable[0], pattern_->uoff).c_str(),
                    rep.unstable[0].rate);
      if (twist_only) {
        res.negative_stiffness_directions = 0;
        res.notes.push_back(std::string(buf) + ": stable (turns only: the SDE law is not conservative in twist)");
      } else {
        res.warnings.push_back(std::string(buf) + ": doubtful (it may be a saddle found again)");
      }
      return;
    }
    if (!returned) current = Snapshot{y, lambda_, res};  // a new equilibrium to check (or the first)
    if (rep.negative == 0) {
      // Free turns are common and harmless (a pipe element about its own
      // axis with little torsional stiffness); free translations are noted.
      for (const WeakDirection& d : rep.free)
        if (!d.turning) res.notes.push_back("neutral equilibrium: no stiffness holds " + describe_direction(m, d, pattern_->uoff) +
                            " (the equilibrium is not unique along it)");
      return;
    }
    char buf[512];
    std::snprintf(buf, sizeof buf, "unstable equilibrium: %d direction%s of negative stiffness, the worst %s (%.3g 1/s^2)",
                  rep.negative, rep.negative == 1 ? "" : "s", describe_direction(m, rep.unstable[0], pattern_->uoff).c_str(),
                  rep.unstable[0].rate);
    if (attempt == kMaxRestarts) {
      res.warnings.push_back(std::string(buf) + "; still so after " + std::to_string(attempt) + " restarts");
      return;
    }
    ++res.stability_restarts;
    if (!starts_tried) {
      starts_tried = true;
      if (try_offered_starts(sys, y, t, res, buf)) continue;  // checked again at the top
    }
    // A small step off the saddle along the unstable directions: at most
    // 1 % of the model's size in translation and 0.01 rad in rotation.
    for (std::size_t k = 0; k < rep.unstable.size(); ++k) {
      const Eigen::VectorXd& dq = rep.unstable[k].dq;
      const auto [tmax, rmax] = extent(dq);
      double a = INFINITY;
      if (tmax > 0) a = std::min(a, kLeaveSaddle * std::max(1.0, position_scale_) / tmax);
      if (rmax > 0) a = std::min(a, kLeaveSaddle / rmax);
      if (std::isfinite(a)) sys.displace(y.data(), dq.data(), k % 2 ? -a : a);
    }
    sys.project(t, y.data());
    zero_velocities(m, y);  // the projection also moves velocities onto the joints' rates
    const int before = res.iterations;
    left = pseudo_transient(sys, y, t, -rep.unstable[0].rate, res);
    char how[160];
    std::snprintf(how, sizeof how, ": left along them by pseudo-transient continuation (%d iterations)",
                  res.iterations - before);
    res.notes.push_back(std::string(buf) + how);
    if (!left) {
      restore();
      res.warnings.push_back(std::string(buf) + "; no other equilibrium was found from it, so the stage ends there");
      return;
    }
  }
}

// The starts that assemblies offer (Model::static_starts) for the state they
// were built against (a straight slack line still straight: its bodies
// within 1 % of the model's size of where the scene put them, which a
// later stage that moved the line's ends is not), all at
// once: Newton from there, kept if it converges.
bool StaticNewton::try_offered_starts(System& sys, std::vector<double>& y, double t, StaticResult& res, const char* why) {
  const Model& m = sys.model();
  std::vector<double> y_try = y;
  std::string what;
  const double tol = 1e-2 * std::max(1.0, position_scale_);
  for (const StaticStart& st : m.static_starts) {
    bool as_built = true;
    for (int body : st.bodies) {
      const double* s = y.data() + m.bodies[body].state_offset;
      as_built = as_built && (Vec3(s[0], s[1], s[2]) - m.bodies[body].position).norm() <= tol;
    }
    if (!as_built) continue;
    what += (what.empty() ? "" : ", ") + st.source;
    for (std::size_t k = 0; k < st.bodies.size(); ++k) {
      const BodyDef& b = m.bodies[st.bodies[k]];
      double* s = y_try.data() + b.state_offset;
      for (int j = 0; j < 3; ++j) s[j] = st.positions[k][j];
      if (b.kind == BodyKind::Rigid) {
        const Quat& q = st.orientations[k];
        s[rl::p] = q.w(), s[rl::p + 1] = q.x(), s[rl::p + 2] = q.y(), s[rl::p + 3] = q.z();
      }
    }
  }
  if (what.empty()) return false;
  sys.project(t, y_try.data());
  zero_velocities(m, y_try);
  const Eigen::VectorXd lambda_before = lambda_;
  StaticResult trial = res;
  watchdog_ = false;  // off a saddle: only steps downhill, or Newton may go back to it
  const bool converged = newton(sys, y_try, t, trial);
  watchdog_ = true;
  if (!converged) {
    res.iterations = trial.iterations, res.jacobians = trial.jacobians, res.jacobian_evaluations = trial.jacobian_evaluations;
    lambda_ = lambda_before;
    prepare(sys, y);  // newton() set the per-coordinate data for y_try
    return false;
  }
  res = trial;
  y.swap(y_try);
  res.notes.push_back(std::string(why) + ": solved again from the start offered by " + what);
  return true;
}

// Within the displacement that left the saddle (1.5 times it).
bool StaticNewton::near(const Model& m, const std::vector<double>& a, const std::vector<double>& b) const {
  const double tol = 1.5 * kLeaveSaddle * std::max(1.0, position_scale_);
  for (const auto& body : m.bodies) {
    if (!body.dynamic()) continue;
    if (moved_by(body, a, b) > tol) return false;
    const double* p = a.data() + body.state_offset;
    const double* q = b.data() + body.state_offset;
    if (body.kind == BodyKind::Rigid && Quat(p[3], p[4], p[5], p[6]).angularDistance(Quat(q[3], q[4], q[5], q[6])) >
                                            1.5 * kLeaveSaddle)
      return false;
  }
  return true;
}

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
bool StaticNewton::pseudo_transient(System& sys, std::vector<double>& y, double t, double rate, StaticResult& res) {
  const Model& m = sys.model();
  const int nu = pattern_->nu, nc = pattern_->m;
  Eigen::VectorXd lambda = lambda_.size() == nc ? lambda_ : Eigen::VectorXd::Zero(nc);
  Eigen::VectorXd r(pattern_->n), r_try(pattern_->n);
  residual(sys, y, t, lambda, r);
  const double F = std::max(scale_of(m), res.force_scale);
  const double phi_tol = 1e-10 * std::max(1.0, position_scale_);
  const double mu0 = 4 * std::max(rate, kMuMin);
  double mu = mu0, rn = r.head(nu).norm(), peak = rn;
  int since_try = 0;
  const double mu_max = 1e6 * mu0;
  std::vector<double> y_try;
  for (int it = 0; it < kMaxPseudoSteps; ++it) {
    res.force_residual = r.head(nu).cwiseAbs().maxCoeff();
    res.constraint_residual = nc ? r.tail(nc).cwiseAbs().maxCoeff() : 0.0;
    const double floor = kFloor * 2.2e-16 * stiffness_max_ * std::max(1.0, position_scale_);
    if (res.force_residual <= std::max(tolerance * F, it > 0 ? floor : 0.0) && res.constraint_residual <= phi_tol) {
      lambda_ = lambda;
      return true;
    }
    ++res.iterations;
    Eigen::VectorXd dx = step(sys, y, t, lambda, r, mu, res);
    // A trust region: the linear step is only good so far on the way
    // down from a saddle (1 % of the model's size, 0.1 rad per step).
    const auto [tmax, rmax] = extent(dx.head(nu));
    const double a = std::min({1.0, kLeaveSaddle * std::max(1.0, position_scale_) / std::max(tmax, 1e-300),
                               0.1 / std::max(rmax, 1e-300)});
    dx *= a;
    const double work = r.head(nu).dot(dx.head(nu));
    bool ok = dx.allFinite() && work >= 0;  // downhill in energy
    if (ok) {
      y_try = y;
      sys.displace(y_try.data(), dx.data(), 1.0);
      residual(sys, y_try, t, lambda + dx.tail(nc), r_try);
      ok = r_try.allFinite() && r_try.head(nu).norm() <= 10 * rn;
    }
    if (!ok) {
      if ((mu *= 4) > mu_max) return false;
      continue;
    }
    y.swap(y_try);
    lambda += dx.tail(nc);
    r = r_try;
    const double rn_new = r.head(nu).norm();
    // Never above mu0 once a step has passed: leaving the saddle the
    // residual grows (the released compression), and SER alone would
    // shrink the pseudo time step with it.
    mu = std::min(mu * rn_new / std::max(rn, 1e-300), mu0);
    rn = rn_new;
    peak = std::max(peak, rn);
    // Past the peak (the compression released, the worst of the way
    // down done), Newton may take it from here: tried every 10 steps
    // once the residual is a tenth of its peak, from a copy.
    if (peak > 10 * rn && ++since_try >= 10) {
      since_try = 0;
      std::vector<double> y_newton = y;
      StaticResult trial = res;
      const int keep = max_iterations;
      max_iterations = std::min(max_iterations, kShortcutIterations);
      watchdog_ = false;  // part way down from a saddle: only steps downhill
      const bool ok = newton(sys, y_newton, t, trial);
      watchdog_ = true;
      max_iterations = keep;
      if (ok) {
        y.swap(y_newton);
        res = trial;
        return true;
      }
      prepare(sys, y);  // newton() set the per-coordinate data for its copy
      res.iterations = trial.iterations, res.jacobians = trial.jacobians;
      res.jacobian_evaluations = trial.jacobian_evaluations;
    }
  }
  return false;
}


// How far a body's origin moved between two states.
double StaticNewton::moved_by(const BodyDef& b, const std::vector<double>& from, const std::vector<double>& to) {
  const double* p = from.data() + b.state_offset;
  const double* q = to.data() + b.state_offset;
  return Vec3(q[0] - p[0], q[1] - p[1], q[2] - p[2]).norm();
}

// The largest translation and the largest rotation component of dq.
std::pair<double, double> StaticNewton::extent(const Eigen::VectorXd& dq) const {
  double tmax = 0, rmax = 0;
  for (int j = 0; j < int(dq.size()); ++j) (rotation_[j] ? rmax : tmax) = std::max(rotation_[j] ? rmax : tmax, std::abs(dq[j]));
  return {tmax, rmax};
}

}  // namespace offdyn

// `static`: equilibrium f(q, t) - G^T lambda = 0, Phi(q, t) = 0 by Newton's
// method on positions and multipliers (Jacobian of the forces analytic for
// the elements that provide one and by coloured finite differences of the
// rest, or all by differences with `jacobian: "fd"`; analytic G), with a backtracking line search, load stepping
// (gravity ramped over `load_steps`, prescribed motions evaluated at
// t = time * i / load_steps: the seed's staged displacements) and dynamic
// relaxation (damped pseudo-dynamics with kinetic-energy resets) as a
// fallback when Newton stalls.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "engine/planar.hpp"
#include "engine/redundant_rows.hpp"
#include "solvers/solvers.hpp"
#include "solvers/static_newton.hpp"

namespace offdyn {

using namespace static_newton;
namespace rl = rigid_layout;

StaticResult StaticNewton::solve(System& sys, std::vector<double>& y, double& t) {
  StaticResult res;
  const Model& m = sys.model();
  zero_velocities(m, y);
  pattern_ = std::make_unique<NewtonPattern>(sys, analytic ? Differenced::NonAnalytic : Differenced::Everything);  // symbolic analysis once per stage
  lu_ = std::make_unique<SparseLU>();
  fd_pattern_.reset(), fd_lu_.reset();
  const double t0 = t;
  // A planar model's plane (engine/planar.hpp) duplicates its joints'
  // out-of-plane rows: those rows read lambda_k = 0 and the plane holds
  // them, as in generalized_alpha and idas (the matrix is singular with them).
  dropped_.assign(sys.constraint_solver() ? sys.constraint_solver()->rows() : 0, 0);
  if (!planar_normal(m).isZero()) dropped_ = dependent_rows(sys, t0, y.data());
  // Parts that nothing holds against their load at the start (a body on a
  // frictionless slope: statics has no friction), found before Newton
  // runs. Not an error yet: a slack rope holds nothing at the start and
  // carries its load once taut. Newton names them if it fails; if it
  // converges after moving one of them far, that is a warning.
  sys.set_gravity_scale(gravity_ramp ? 1.0 / load_steps : 1.0);
  const std::vector<double> y0 = y;
  WeakDirection unheld_at_start;
  {
    StaticResult probe;
    prepare(sys, y);
    lambda_.resize(0);
    unheld_at_start = analyse(sys, y, t0, probe).unheld;
    res.jacobians += probe.jacobians, res.jacobian_evaluations += probe.jacobian_evaluations;
  }
  for (int step = 1; step <= load_steps; ++step) {
    const double f = double(step) / load_steps;
    const double ts = t0 + f * time;
    sys.set_gravity_scale(gravity_ramp ? f : 1.0);
    // Joints the stage engages close over the load steps: phi - (1 - f) phi_0.
    if (ConstraintSolver* cs = sys.constraint_solver()) cs->scale_offsets(1 - f);
    ++res.load_steps;
    const std::vector<double> y_start = y;
    bool ok = newton(sys, y, ts, res);
    if (!ok && pattern_->analytic) {
      // Exact derivatives do not see a jump of a law (the rotation vector
      // of an SDE turned by pi, where it changes sign); finite differences
      // do. Where Newton fails with the analytic matrix, the load step
      // starts over with differences of everything, as without them.
      ++res.jacobian_fallbacks;
      if (!fd_pattern_) fd_pattern_ = std::make_unique<NewtonPattern>(sys, Differenced::Everything), fd_lu_ = std::make_unique<SparseLU>();
      use_fd_ = true;
      y = y_start;
      ok = newton(sys, y, ts, res);
    }
    std::string unheld;  // bodies that nothing holds against their load, when Newton stalls
    if (!ok && relaxation) {
      unheld = describe_unheld(sys, y, ts, res);
      if (!unheld.empty()) res.warnings.push_back(unheld + "; dynamic relaxation moves it along its load");
      res.relaxed = true;
      const std::vector<double> y_before = y;
      relax(sys, y, ts);
      note_relaxation_drift(sys, y_before, y, res);
      ok = newton(sys, y, ts, res);
    } else if (!ok) {
      unheld = describe_unheld(sys, y, ts, res);
    }
    use_fd_ = false;  // the next load step tries the analytic matrix again
    if (!ok) {
      std::ostringstream msg;
      msg << "no equilibrium found at load step " << step << " of " << load_steps << " (gravity x" << f
          << ", t = " << ts << " s): residual force " << res.force_residual << " N, constraint residual "
          << res.constraint_residual << " after " << res.iterations << " Newton iterations";
      if (!unheld.empty()) msg << "; " << unheld;
      res.ok = false;
      res.message = msg.str();
      sys.set_gravity_scale(1.0);
      if (ConstraintSolver* cs = sys.constraint_solver()) cs->scale_offsets(0);  // report the true gaps
      return res;
    }
    sys.commit(ts, y.data());  // the load step converged: history variables move on
  }
  sys.set_gravity_scale(1.0);
  const std::vector<double> y_checked = y;
  check_stability(sys, y, t0 + time, res);
  // A restart that left an unstable equilibrium for a stable one converged
  // there from the last commit: the history moves on to it.
  if (y != y_checked && res.ok) sys.commit(t0 + time, y.data());
  if (unheld_at_start.body >= 0 && unheld_at_start.load > tolerance * std::max(res.force_scale, 1.0)) {
    const double moved = moved_by(m.bodies[unheld_at_start.body], y0, y);
    char buf[160];
    std::snprintf(buf, sizeof buf, " at the start (load %.3g N) and moved %.3g m to the equilibrium", unheld_at_start.load, moved);
    const std::string what = "nothing held " + describe_direction(m, unheld_at_start, pattern_->uoff) + buf;
    // Far (5 % of the model's size) is a drift; a sling taking up its
    // slack moves its load by less.
    if (moved > 5 * kLeaveSaddle * std::max(1.0, position_scale_))
      res.warnings.push_back(what + ": check that something should hold it (friction acts only in dynamics)");
    else
      res.notes.push_back(what);
  }
  t = t0 + time;
  return res;
}

std::string StaticNewton::describe() const {
  std::ostringstream s;
  s << "static newton tolerance=" << tolerance << " load_steps=" << load_steps
    << " jacobian=" << (analytic ? "analytic" : "fd");
  return s.str();
}

void StaticNewton::zero_velocities(const Model& m, std::vector<double>& y) {
  for (const auto& b : m.bodies) {
    if (!b.dynamic()) continue;
    double* s = y.data() + b.state_offset;
    const int vo = b.kind == BodyKind::Rigid ? rl::v : point_layout::v;
    for (int j = 0; j < 3; ++j) s[vo + j] = 0;
    if (b.kind == BodyKind::Rigid)
      for (int j = 0; j < 3; ++j) s[rl::w + j] = 0;
  }
}

// r = [f - G^T lambda; Phi]
void StaticNewton::residual(System& sys, const std::vector<double>& y, double t, const Eigen::VectorXd& lambda, Eigen::VectorXd& r) {
  const int nu = sys.velocity_size();
  sys.static_forces(t, y.data(), r.data());
  if (ConstraintSolver* cs = sys.constraint_solver()) {
    cs->evaluate(sys.context(t));
    gt_.resize(nu);
    cs->transpose_times(lambda.data(), gt_.data());
    for (int i = 0; i < nu; ++i) r[i] -= gt_[i];
    for (int k = 0; k < cs->rows(); ++k) r[nu + k] = dropped(k) ? lambda[k] : cs->row_data()[k].phi;
  }
}

// the total weight (with the current gravity scale), at least 1 N
double StaticNewton::scale_of(const Model& m) const {
  double w = 0;
  for (const auto& b : m.bodies)
    if (b.dynamic()) w += b.mass * m.gravity.norm();
  return std::max(w, 1.0);
}

double StaticNewton::merit(const Eigen::VectorXd& r, int nu, double F) const {
  return std::sqrt(r.head(nu).squaredNorm() / (F * F) + r.tail(r.size() - nu).squaredNorm());
}

// Per-coordinate data of the state y: which coordinates are rotations,
// their mass or inertia, the model's size.
void StaticNewton::prepare(System& sys, const std::vector<double>& y) {
  const Model& m = sys.model();
  const int nu = sys.velocity_size();
  rotation_.assign(nu, false);
  position_scale_ = sys.position_scale(y.data());
  for (std::size_t i = 0; i < m.bodies.size(); ++i) {
    const BodyDef& b = m.bodies[i];
    if (!b.dynamic()) continue;
    if (b.kind == BodyKind::Rigid)
      for (int j = 3; j < 6; ++j) rotation_[sys.velocity_offset(int(i)) + j] = true;
  }
  mass_diag_.assign(nu, 0.0);
  for (std::size_t i = 0; i < m.bodies.size(); ++i) {
    const BodyDef& b = m.bodies[i];
    if (!b.dynamic()) continue;
    const int o = sys.velocity_offset(int(i));
    for (int j = 0; j < 3; ++j) mass_diag_[o + j] = b.mass;
    if (b.kind == BodyKind::Rigid)
      for (int j = 0; j < 3; ++j) mass_diag_[o + 3 + j] = b.inertia(j, j);
  }
}

bool StaticNewton::newton(System& sys, std::vector<double>& y, double t, StaticResult& res) {
  const Model& m = sys.model();
  const int nu = sys.velocity_size();
  const int nc = sys.constraint_solver() ? sys.constraint_solver()->rows() : 0;
  const int n = nu + nc;
  if (nu == 0) {  // nothing moves (only kinematic bodies): the state is its own equilibrium
    res.ok = true;
    res.force_residual = res.constraint_residual = 0;
    return true;
  }
  Eigen::VectorXd lambda = Eigen::VectorXd::Zero(nc), r(n), r_try(n), dx(n);
  std::vector<double> y_try = y;
  prepare(sys, y);
  double mu = 0;
  // Joints close to 1e-10 of the model's size (a 1000 m line: 0.1 micrometre).
  const double phi_tol = 1e-10 * std::max(1.0, position_scale_);
  residual(sys, y, t, lambda, r);
  // Force scale of the tolerance: the total weight or the largest load at the start.
  // (During the restarts of the stability check, the stage's own F: just
  // off a saddle the load is far above the weight.)
  const double F = stage_force_scale_ > 0 ? stage_force_scale_ : std::max(scale_of(m), r.head(nu).cwiseAbs().maxCoeff());
  res.force_scale = F;
  res.force_tolerance = tolerance * F;
  // The attainable floor: a force balance of internal forces K (x_b - x_a)
  // carries round-off of eps |x| K, |x| the model's size and K its
  // stiffest element (a 1000 m line of 1600 elements of EA 1e8 N: 4e-5 N
  // per node, and more where many such terms meet). Below kFloor times
  // that a stalled Newton has converged as far as doubles allow.
  auto floor_of = [&] { return kFloor * 2.2e-16 * stiffness_max_ * std::max(1.0, position_scale_); };
  auto converged = [&](bool stalled) {
    res.force_residual = r.head(nu).cwiseAbs().maxCoeff();
    res.constraint_residual = nc ? r.tail(nc).cwiseAbs().maxCoeff() : 0.0;
    if (res.constraint_residual > phi_tol) return false;
    if (res.force_residual <= tolerance * F) return true;
    if (stalled && res.force_residual <= floor_of()) {
      res.at_round_off_floor = true;
      res.force_tolerance = floor_of();
      return true;
    }
    return false;
  };
  // Watchdog (Chamberlain, Powell, Lemarechal & Pedersen 1982): where the
  // line search would cut the step below kCut (or find none), the full step
  // is taken instead on trial, and kept if within two more full steps the
  // residual falls below where it was; else the iteration goes back there
  // and takes the line search's step. A slender structure with stiff axial
  // springs under large rotations needs it: a Newton step moves its nodes
  // along straight lines, which stretches the elements at second order
  // (EA theta^2 / 2, far above the load), and the next step takes that
  // back; a monotone search instead cuts the steps to nothing. Trials only
  // undamped (mu = 0), above the round-off floor (below it no step improves
  // for long, and the stop at the floor applies) and outside the stability
  // restarts (watchdog_), which must keep going downhill from a saddle.
  constexpr int kWatch = 3;  // the step that raised it and two more
  constexpr double kCut = 0.25;
  std::vector<double> y_watch, y_full;
  Eigen::VectorXd lambda_watch, r_watch, l_full, r_full;
  double m_watch = 0;
  int watch = 0;  // full steps left on trial (0: none)
  for (int it = 0; it < max_iterations; ++it) {
    if (converged(false)) {
      lambda_ = lambda;
      return true;
    }
    ++res.iterations;
    dx = step(sys, y, t, lambda, r, mu, res);
    // No step to be had (the solve is not accurate to 1e-8 of a residual
    // at round-off): converged there if it is at the floor.
    auto at_floor = [&] {
      if (watch > 0 || !converged(true)) return false;
      lambda_ = lambda;
      return true;
    };
    if (!dx.allFinite()) return at_floor();
    if (watch > 0) {  // on trial: full steps
      y_try = y;
      sys.displace(y_try.data(), dx.data(), 1.0);
      Eigen::VectorXd l_try = lambda + dx.tail(nc);
      residual(sys, y_try, t, l_try, r_try);
      const double m1 = merit(r_try, nu, F);
      if (std::isfinite(m1) && (m1 < (1 - 1e-4) * m_watch || --watch > 0)) {
        if (m1 < (1 - 1e-4) * m_watch) watch = 0, m_watch = 0;  // the trial succeeded
        y = y_try, lambda = l_try, r = r_try;
        continue;
      }
      // The trial failed: back to where it began, and the line search there
      // (m_watch stays set: no new trial before a backtracked step).
      watch = 0;
      y = y_watch, lambda = lambda_watch, r = r_watch;
      dx = step(sys, y, t, lambda, r, mu, res);
      if (!dx.allFinite()) return false;
    }
    // Backtracking line search on the scaled residual.
    const double m0 = merit(r, nu, F);
    double a = 1;
    bool accepted = false;
    for (int ls = 0; ls < 12; ++ls, a *= 0.5) {
      y_try = y;
      sys.displace(y_try.data(), dx.data(), a);
      Eigen::VectorXd l_try = lambda + a * dx.tail(nc);
      residual(sys, y_try, t, l_try, r_try);
      if (ls == 0) y_full = y_try, l_full = l_try, r_full = r_try;
      if (merit(r_try, nu, F) < (1 - 1e-4 * a) * m0) {
        if (a < kCut && mu == 0 && m_watch == 0 && watchdog_ && r.head(nu).cwiseAbs().maxCoeff() > floor_of() &&
            std::isfinite(merit(r_full, nu, F)))
          break;  // to the trial below
        y = y_try;
        lambda = l_try;
        r = r_try;
        accepted = true;
        break;
      }
    }
    if (!accepted && mu == 0 && m_watch == 0 && watchdog_ && r.head(nu).cwiseAbs().maxCoeff() > floor_of() &&
        std::isfinite(merit(r_full, nu, F))) {
      y_watch = y, lambda_watch = lambda, r_watch = r, m_watch = m0;
      watch = kWatch - 1;
      y = y_full, lambda = l_full, r = r_full;
      continue;
    }
    if (accepted) m_watch = 0;  // trials allowed again
    if (!accepted && converged(true)) {  // no step improves on round-off
      lambda_ = lambda;
      return true;
    }
    if (!accepted) mu = mu > 0 ? 10 * mu : kMu0;  // damp the next step more
    else if (a == 1 && mu > 0) mu = mu < 1e-6 * kMu0 ? 0.0 : 0.1 * mu;
  }
  lambda_ = lambda;
  return converged(true);
}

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
void StaticNewton::assemble(System& sys, const std::vector<double>& y, double t, const Eigen::VectorXd& lambda, const Eigen::VectorXd& r, double mu, StaticResult& res) {
  NewtonPattern& P = use_fd_ ? *fd_pattern_ : *pattern_;
  const int nu = P.nu, nc = P.m, n = P.n;
  double* A = P.A.valuePtr();
  std::fill(A, A + P.A.nonZeros(), 0.0);
  std::vector<double> y_try(y.size()), e(nu, 0.0);
  Eigen::VectorXd r_try(n), r_fd;
  ++res.jacobians;
  if (P.analytic) {
    sys.skip_analytic(true);
    r_fd.resize(n);
    residual(sys, y, t, lambda, r_fd);
    ++res.jacobian_evaluations;
  }
  const Eigen::VectorXd& r0 = P.analytic ? r_fd : r;
  for (const auto& cols : P.groups) {
    for (int c : cols) e[c] = 1e-7 * (rotation_[c] ? 1.0 : std::max(1.0, position_scale_));
    y_try = y;
    sys.displace(y_try.data(), e.data(), 1.0);
    residual(sys, y_try, t, lambda, r_try);
    ++res.jacobian_evaluations;
    for (int c : cols) {
      for (std::size_t k = 0; k < P.col_rows[c].size(); ++k) {
        const int row = P.col_rows[c][k];
        A[P.index[c][k]] = (r_try[row] - r0[row]) / e[c];
      }
      e[c] = 0;
    }
  }
  sys.skip_analytic(false);
  Eigen::VectorXd r_here(n);
  residual(sys, y, t, lambda, r_here);  // restores the constraint rows at y
  ++res.jacobian_evaluations;
  if (P.analytic) {
    PatternSink sink(P, 1.0, 0.0);
    sys.load_jacobian(t, y.data(), sink);
  }
  ConstraintSolver* cs = sys.constraint_solver();
  Eigen::VectorXd unit = Eigen::VectorXd::Zero(nc);
  for (int k = 0; k < nc; ++k) {
    unit[k] = 1;
    cs->transpose_times(unit.data(), gt_.data());
    unit[k] = 0;
    const int col = nu + k;
    for (std::size_t j = 0; j < P.col_rows[col].size(); ++j) A[P.index[col][j]] = dropped(k) ? 0.0 : -gt_[P.col_rows[col][j]];
  }
  for (int i = 0; i < nu; ++i) A[P.diag[i]] -= std::max(mu, kMuMin) * mass_diag_[i];
}

Eigen::VectorXd StaticNewton::step(System& sys, const std::vector<double>& y, double t, const Eigen::VectorXd& lambda, const Eigen::VectorXd& r, double mu, StaticResult& res) {
  assemble(sys, y, t, lambda, r, mu, res);
  NewtonPattern& P = use_fd_ ? *fd_pattern_ : *pattern_;
  SparseLU& lu = use_fd_ ? *fd_lu_ : *lu_;
  const int nu = P.nu, nc = P.m, n = P.n;
  double* A = P.A.valuePtr();
  ConstraintSolver* cs = sys.constraint_solver();
  double S = 1;
  for (int i = 0; i < nu; ++i) S = std::max(S, std::abs(A[P.diag[i]]));
  // The stiffest element for the round-off floor, without the damping term.
  stiffness_max_ = 0;
  for (int i = 0; i < nu; ++i)
    stiffness_max_ = std::max(stiffness_max_, std::abs(A[P.diag[i]] + std::max(mu, kMuMin) * mass_diag_[i]));
  for (int col = 0; col < n; ++col)
    for (int p = P.A.outerIndexPtr()[col]; p < P.A.outerIndexPtr()[col + 1]; ++p) {
      if (P.A.innerIndexPtr()[p] >= nu) A[p] *= S;  // constraint rows
      if (col >= nu) A[p] *= S;                     // unknown dlambda / S
    }
  for (int k = 0; k < nc; ++k)  // a switched-off row reads dlambda_k = 0
    if (!cs->row_enabled(k) || dropped(k)) A[P.diag[nu + k]] = S;
  Eigen::VectorXd rs = r;
  rs.tail(nc) *= S;
  Eigen::VectorXd dx = -rs;
  bool sparse_ok = lu.factor(P.A) && lu.solve(dx.data()) && dx.allFinite();
  // KLU has no iterative refinement: on an ill-conditioned matrix (a long
  // line of short, axially stiff elements) one step of it recovers the
  // accuracy that the check below asks for, at the cost of one solve.
  for (int refine = 0; sparse_ok && refine < 2; ++refine) {
    Eigen::VectorXd defect = -rs - P.A * dx;
    if (defect.norm() <= 1e-8 * (rs.norm() + 1e-300)) break;
    sparse_ok = refine == 0 && lu.solve(defect.data()) && defect.allFinite();
    if (sparse_ok) dx += defect;
  }
  sparse_ok = sparse_ok && (P.A * dx + rs).norm() <= 1e-8 * (rs.norm() + 1e-300);
  // The dense fallback costs n^3: beyond a few thousand unknowns the step
  // fails instead (Newton then falls back to dynamic relaxation).
  if (!sparse_ok) dx = n <= kDenseLimit ? Eigen::VectorXd(-Eigen::MatrixXd(P.A).completeOrthogonalDecomposition().solve(rs))
                                        : Eigen::VectorXd::Constant(n, NAN);
  dx.tail(nc) *= S;
  return dx;
}

// Dynamic relaxation: RK4 pseudo-dynamics; whenever the kinetic energy
// passes a peak all velocities are set to zero (kinetic damping).
void StaticNewton::relax(System& sys, std::vector<double>& y, double t) {
  const Model& m = sys.model();
  std::vector<double> k1(y.size()), k2(y.size()), k3(y.size()), k4(y.size()), tmp(y.size());
  double h = 1e-3, lam = 0;
  for (const auto& f : m.forces)
    for (const auto& s : f->stiffness()) {
      const double mass = std::min(m.bodies[s.body_a].dynamic() ? m.bodies[s.body_a].mass : INFINITY,
                                   m.bodies[s.body_b].dynamic() ? m.bodies[s.body_b].mass : INFINITY);
      if (std::isfinite(mass) && mass > 0) lam = std::max(lam, std::sqrt(s.k / mass));
    }
  if (lam > 0) h = 1.0 / lam;  // well inside RK4's stability bound of 2.78
  double ke_prev = 0;
  const std::vector<double> start = y;
  for (int step = 0; step < 20000; ++step) {
    sys.rhs(t, y.data(), k1.data());
    for (std::size_t i = 0; i < y.size(); ++i) tmp[i] = y[i] + 0.5 * h * k1[i];
    sys.rhs(t, tmp.data(), k2.data());
    for (std::size_t i = 0; i < y.size(); ++i) tmp[i] = y[i] + 0.5 * h * k2[i];
    sys.rhs(t, tmp.data(), k3.data());
    for (std::size_t i = 0; i < y.size(); ++i) tmp[i] = y[i] + h * k3[i];
    sys.rhs(t, tmp.data(), k4.data());
    for (std::size_t i = 0; i < y.size(); ++i) y[i] += h / 6 * (k1[i] + 2 * k2[i] + 2 * k3[i] + k4[i]);
    sys.project(t, y.data());
    double ke = 0;
    for (const auto& b : m.bodies) {
      if (!b.dynamic()) continue;
      const double* s = y.data() + b.state_offset;
      const int vo = b.kind == BodyKind::Rigid ? rl::v : point_layout::v;
      ke += 0.5 * b.mass * (s[vo] * s[vo] + s[vo + 1] * s[vo + 1] + s[vo + 2] * s[vo + 2]);
      if (b.kind == BodyKind::Rigid) {
        const Vec3 w(s[rl::w], s[rl::w + 1], s[rl::w + 2]);
        ke += 0.5 * w.dot(b.inertia * w);
      }
    }
    if (!std::isfinite(ke)) {  // the pseudo-dynamics blew up: give Newton its start back
      y = start;
      break;
    }
    if (ke < ke_prev) zero_velocities(m, y), ke = 0;
    ke_prev = ke;
  }
  zero_velocities(m, y);
}

void register_static_solver(Registry& reg) {
  TypeInfo t;
  t.name = "static";
  t.category = Category::Solver;
  t.summary = "equilibrium by Newton's method with line search, load stepping and dynamic relaxation as fallback";
  t.params = {param("tolerance", PType::Number, "largest residual force, as a fraction of the total weight or of the "
                    "largest load at the start, whichever is larger").gt(0).def(1e-6),
              param("t_end", PType::Number, "unused by static stages").ge(0),
              param("load_steps", PType::Integer, "gravity ramped over this many steps").ge(1).def(1),
              param("time", PType::Number, "prescribed motions are evaluated at t + time * i / load_steps; "
                    "the next stage starts at t + time").u("s").ge(0).def(0.0),
              param("max_iterations", PType::Integer, "Newton iterations per load step").ge(1).def(50),
              param("relaxation", PType::Bool, "fall back to dynamic relaxation when Newton stalls").def(true),
              param("gravity_ramp", PType::Bool, "ramp gravity over the load steps (false: full gravity throughout)")
                  .def(true),
              param("jacobian", PType::Choice, "Newton matrix: analytic derivatives of the elements that provide "
                    "them and coloured finite differences of the rest, or finite differences of everything")
                  .one_of({"analytic", "fd"}).def("analytic")};
  t.make_static = [](const ParamReader& r) {
    auto s = std::make_shared<StaticNewton>();
    s->tolerance = r.number("tolerance");
    s->load_steps = r.integer("load_steps");
    s->time = r.number("time");
    s->max_iterations = r.integer("max_iterations");
    s->relaxation = r.flag("relaxation");
    s->gravity_ramp = r.flag("gravity_ramp");
    s->analytic = r.str("jacobian") == "analytic";
    return s;
  };
  reg.add(std::move(t));
}

}  // namespace offdyn

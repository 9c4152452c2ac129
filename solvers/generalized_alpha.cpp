// `generalized_alpha`: the generalised-alpha method of Chung & Hulbert in the
// form of Arnold & Bruls (2007) for index-3 constrained systems on a Lie
// group: positions are advanced as q_{n+1} = q_n exp(h dq) (rotation vectors
// in body axes for rigid bodies), and each step solves, by Newton's method,
//   M vd_{n+1} + w x I w - f(q_{n+1}, v_{n+1}, t_{n+1}) + G^T lambda = 0,
//   Phi(q_{n+1}, t_{n+1}) / (beta h^2) = 0
// for dq and lambda (the scaling balances the two blocks). The iteration
// matrix comes from coloured finite differences of this residual (forces and
// constraints are local, so it is sparse: the colouring follows the
// element-body and joint-body graph), with the analytic G^T for the
// multiplier columns, and is factorised by KLU with the symbolic analysis
// done once. Elements with analytic Jacobians are left out of the
// differences and their blocks added exactly (jacobian()). Velocities are
// projected onto Phi' = 0 after each step (the index-3 form holds Phi
// exactly but Phi' only to O(h^2)).
//
// Step size: fixed (`dt`, split in halves only when Newton fails), or with
// `adaptive` chosen from a local error estimate of the positions (see
// error_norm) with hysteresis, since every new h costs a new iteration
// matrix (it scales with 1/(beta h^2)).
#include <Eigen/Sparse>
#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>

#include "engine/integrator.hpp"
#include "engine/system.hpp"
#include "solvers/newton_pattern.hpp"
#include "engine/redundant_rows.hpp"
#include "solvers/solvers.hpp"
#include "solvers/sparse_lu.hpp"

namespace offdyn {
namespace {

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
                              OutputSink& sink, SolverStats& stats) override {
    setup(sys);
    const long rhs0 = sys.rhs_count();
    residuals_ = 0, diverged_ = false;
    // Joints close to 1e-10 of the model's size (round-off of positions of a
    // 1000 m line is ~1e-13 of 700 m; an absolute 1e-10 m could never be met).
    size_ = std::max(1.0, sys.position_scale(y.data()));
    const int nu = nu_, m = m_, n = nu + m;
    // Consistent start: accelerations and multipliers of the index-1 problem.
    std::vector<double> yd(y.size());
    sys.rhs(t0, y.data(), yd.data());
    v_.assign(nu, 0), a_.assign(nu, 0), vd_.assign(nu, 0), lam_.assign(m, 0);
    sys.get_velocities(y.data(), v_.data());
    sys.get_velocities(yd.data(), vd_.data());  // y' holds v' and omega' where y holds v and omega
    a_ = vd_;
    // Rows dependent on the others (closed loops, two hinges on one axis)
    // make the matrix singular: they read lambda_k = 0, the others hold them.
    dropped_ = dependent_rows(sys, t0, y.data());
    for (std::size_t c = 0, k = 0; c < sys.model().constraints.size(); ++c) {  // summary.json: per joint
      const auto& con = *sys.model().constraints[c];
      int n = 0;
      for (int r = 0; r < con.rows(); ++r, ++k) n += dropped_[k];
      if (n) stats.redundant_rows.emplace_back(con.name, n);
    }
    if (m) {
      const auto& l = sys.constraint_solver()->lambda();
      for (int k = 0; k < m; ++k) lam_[k] = dropped_[k] ? 0.0 : l[k];
    }
    x_.assign(n, 0), r_.assign(n, 0), rp_.assign(n, 0);
    const auto times = output_times(t0, t_end, dt_out);
    sink.sample(t0, y.data());
    h_factored_ = -1;
    hw_ = std::clamp(dt_, ctl_.min_step, max_step_);
    speed_ = 0, rejected_ = false;
    for (std::size_t j = 1; j < times.size(); ++j) {
      const bool ok = ctl_.adaptive ? adaptive_interval(sys, y, times[j - 1], times[j], stats)
                                    : fixed_interval(sys, y, times[j - 1], times[j], stats);
      if (!ok) return fail(sys, rhs0, stats, fail_t_, failure_);
      sink.sample(times[j], y.data());
    }
    stats.rhs_evaluations = sys.rhs_count() - rhs0 + residuals_;
    return {true, t_end, {}};
  }

  std::string describe() const override {
    std::ostringstream s;
    s << "generalized_alpha dt=" << dt_ << " rho_inf=" << rho_ << " jacobian="
      << (what_ == Differenced::Nothing ? "elements" : what_ == Differenced::NonAnalytic ? "analytic" : "fd");
    if (ctl_.adaptive) s << " adaptive rtol=" << ctl_.rtol << " atol=" << ctl_.atol;
    return s.str();
  }

 private:
  // Fixed step: the output interval in equal steps of at most dt.
  bool fixed_interval(System& sys, std::vector<double>& y, double t0, double t1, SolverStats& stats) {
    const double span = t1 - t0;
    const long steps = std::max(1L, long(std::ceil(span / dt_ - 1e-9)));
    const double h = span / steps;
    for (long s = 0; s < steps; ++s)
      if (!advance(sys, y, t0 + s * h, h, 0, stats)) return false;
    return true;
  }

  // Adaptive: what is left of the output interval goes in equal steps of at
  // most the working step hw_, so that the last lands on t1 and, while hw_
  // stays, every step of an interval (and of the next ones) has one length
  // and one matrix. A step cut short this way leaves hw_ as it was.
  bool adaptive_interval(System& sys, std::vector<double>& y, double t0, double t1, SolverStats& stats) {
    double t = t0;
    while (t < t1) {
      const double left = t1 - t;
      const long n = std::max(1L, long(std::ceil(left / hw_ - 1e-9)));
      const double h = n == 1 ? left : left / n;
      switch (attempt(sys, y, t, h, stats)) {
        case Attempt::Accepted: t = n == 1 ? t1 : t + h; break;
        case Attempt::Rejected: break;
        case Attempt::Failed: return false;
      }
    }
    return true;
  }

  enum class Attempt { Accepted, Rejected, Failed };

  // One try of a step h from t. A rejection (error estimate above 1, or
  // Newton failing: then half the step) leaves the state as it was and sets
  // a smaller hw_.
  Attempt attempt(System& sys, std::vector<double>& y, double t, double h, SolverStats& stats) {
    if (!solve(sys, y, t + h, h, stats)) {
      ++stats.rejected_steps;
      rejected_ = true;
      return shrink(t, h, 0.5 * h, "Newton did not converge") ? Attempt::Rejected : Attempt::Failed;
    }
    int order = 3;
    const double err = error_norm(h, order);
    // err ~ h^order: the step that would just pass, at least 0.2 h and at
    // most twice the working step (not twice h: a step cut short to land on
    // an output time would otherwise cap the growth below kHigh * hw_, and
    // steps could never settle above half the output interval).
    const double raw = std::pow(err, -1.0 / order), cap = kMaxFactor * std::max(h, hw_);
    const double ideal = std::min(h * std::max(raw, kMinFactor), cap);
    if (err > 1) {
      ++stats.rejected_steps;
      rejected_ = true;
      std::ostringstream why;
      why << "the local error estimate is " << err << " times the tolerance";
      return shrink(t, h, ideal / kCentre, why.str()) ? Attempt::Rejected : Attempt::Failed;
    }
    if (!accept(sys, y, t + h, h, stats)) return Attempt::Failed;
    speed_ = std::max(speed_, step_speed_);
    propose(ideal, ideal < cap);
    rejected_ = false;
    return Attempt::Accepted;
  }

  // After a rejection: the next try gets `next` (at least min_step); a step
  // already at min_step fails the run.
  bool shrink(double t, double h, double next, const std::string& why) {
    if (h <= ctl_.min_step * (1 + 1e-9)) {
      std::ostringstream msg;
      msg << "step size below min_step = " << ctl_.min_step << " s at t = " << t << " s (h = " << h
          << " s): " << why;
      failure_ = msg.str();
      fail_t_ = t;
      return false;
    }
    hw_ = std::clamp(next, ctl_.min_step, max_step_);
    return true;
  }

  // Hysteresis after an accepted step: a new hw_ costs a new iteration
  // matrix, so hw_ stays while the step that would just pass is between
  // kLow (err ~0.9 at hw_: shrink before a rejection does) and kHigh times
  // it, and a new one goes to the middle of that band (ideal / kCentre),
  // not to its edge, or the next small change of the error would move it
  // again. Not smaller when `ideal` is only the growth limit (a short step,
  // cut to land on an output time, says little about hw_), not larger right
  // after a rejection (Hairer & Wanner: the error was rising there, and err
  // vanishes where the third derivative does, at an oscillator's turning
  // points, so the next steps may need less).
  void propose(double ideal, bool estimated) {
    const bool grow = ideal >= kHigh * hw_ && !rejected_, cut = ideal < kLow * hw_ && estimated;
    if (grow || cut) hw_ = std::clamp(ideal / kCentre, ctl_.min_step, max_step_);
  }

  // Local error of the positions, relative to the tolerance (accept at <= 1).
  //
  // The acceleration-like a of generalised-alpha follows
  // (1 - am) a_{n+1} + am a_n = (1 - af) vd_{n+1} + af vd_n, which a smooth
  // vd(t) satisfies to O(h^2) with a_n = vd(t_n + delta h), delta = am - af
  // = 1/2 - gamma. With a_n = vd + delta h vdd, a_{n+1} = vd + (1 + delta) h vdd,
  // the update q_{n+1} = q_n + h v_n + h^2 ((1/2 - beta) a_n + beta a_{n+1})
  // gives h^2/2 vd + (beta + delta/2) h^3 vdd against the exact h^2/2 vd +
  // h^3/6 vdd: its local error is c h^2 (a_{n+1} - a_n), h vdd ~ a_{n+1} - a_n,
  // with c = beta - 1/6 + delta/2 = beta - 1/6 - (gamma - 1/2)/2 (1/12 for
  // rho_inf = 1, the Zienkiewicz-Xie estimate of Newmark's trapezoidal rule;
  // 0.086 at 0.8, 1/3 at 0). The velocities, v_n + h ((1 - gamma) a_n +
  // gamma a_{n+1}) = v + h vd + (delta + gamma) h^2 vdd = v + h vd + h^2/2 vdd,
  // are locally third order: the positions drive the control.
  //
  // Norm: RMS(e) / (atol + rtol h V) over the velocity coordinates (m and
  // rad alike), V the largest RMS of the mean velocity dq/h of a step so
  // far (speed_). Relative to the motion rather than to |q|: rigid
  // positions depend on the origin and rotation vectors are increments
  // anyway; a step may then err by rtol of the distance the fastest motion
  // covers in it, and the global error grows like rtol V t. Not relative to
  // this step's own increment (tried first): when everything turns at once
  // (a pendulum, a heaved line) that falls to ~h^2 a and the steps with it,
  // 10 to 30 times. Norms rather than a ratio per coordinate, for the same
  // reason. `order` (2 where the rtol term, ~h, dominates the scale, 3 where
  // atol does) is how err scales with h.
  double error_norm(double h, int& order) {
    if (!nu_) return 0;
    step_state(h);
    const double c = beta_ - 1.0 / 6 - 0.5 * (gamma_ - 0.5);
    double e2 = 0, d2 = 0;
    for (int i = 0; i < nu_; ++i) {
      const double e = c * h * h * (a1_[i] - a_[i]);
      e2 += e * e, d2 += x_[i] * x_[i];
    }
    step_speed_ = std::sqrt(d2 / nu_);
    const double rel = ctl_.rtol * h * std::max(speed_, step_speed_);
    order = rel > ctl_.atol ? 2 : 3;
    return std::sqrt(e2 / nu_) / (ctl_.atol + rel);
  }

  // Structure of the Newton system: colours of the dq columns and the
  // pattern (shared with the static solver).
  // With analytic element Jacobians, the differences leave those elements
  // out and jacobian() adds their blocks.
  void setup(System& sys) {
    NewtonPattern P(sys, what_);
    nu_ = P.nu, m_ = P.m;
    row_entries_.clear();
    if (what_ == Differenced::Nothing)  // where the constraint rows' dq entries are
      for (int k = 0; k < m_; ++k)
        for (int side = 0; side < 2; ++side) {
          RowEntry e;
          e.row = k, e.side = side;
          e.body = side ? P.row_bodies[k].second : P.row_bodies[k].first;
          if (P.uoff[e.body] < 0) continue;
          for (int i = 0; i < P.ncoord[e.body]; ++i) e.index[i] = P.value_index(nu_ + k, P.uoff[e.body] + i);
          row_entries_.push_back(e);
        }
    use_analytic_ = P.analytic;
    groups_ = std::move(P.groups);
    col_rows_ = std::move(P.col_rows);
    index_ = std::move(P.index);
    diag_ = std::move(P.diag);
    uoff_ = std::move(P.uoff);
    ncoord_ = std::move(P.ncoord);
    A_ = std::move(P.A);
    tangent_.assign(uoff_.size(), Mat3::Identity());
    unit_.assign(m_, 0.0);
    gt_.assign(nu_, 0.0);
    ytrial_.resize(sys.size());
  }

  // One step of h from t0. When Newton fails even with fresh matrices, the
  // step is split into two of h/2 (down to h / 2^kMaxHalvings); the next
  // step is the full h again. Divergence of the state is not retried.
  bool advance(System& sys, std::vector<double>& y, double t0, double h, int depth, SolverStats& stats) {
    if (step(sys, y, t0 + h, h, stats)) return true;
    if (diverged_ || depth == kMaxHalvings) return false;
    ++stats.rejected_steps;
    return advance(sys, y, t0, 0.5 * h, depth + 1, stats) &&
           advance(sys, y, t0 + 0.5 * h, 0.5 * h, depth + 1, stats);
  }

  // Solves the step to t1 and accepts it; false (and failure_) when Newton
  // fails or the state diverges (diverged_).
  bool step(System& sys, std::vector<double>& y, double t1, double h, SolverStats& stats) {
    return solve(sys, y, t1, h, stats) && accept(sys, y, t1, h, stats);
  }

  // Newton for the step to t1 from the state (y, v_, a_, vd_, lam_), which
  // it leaves as it was; false (and failure_) when it fails.
  bool solve(System& sys, std::vector<double>& y, double t1, double h, SolverStats& stats) {
    const int nu = nu_, m = m_;
    fail_t_ = t1;
    // Predictor a_{n+1} = a_n.
    for (int i = 0; i < nu; ++i) x_[i] = v_[i] + 0.5 * h * a_[i];
    for (int k = 0; k < m; ++k) x_[nu + k] = lam_[k];
    // The matrix scales with 1/h^2: rebuild it for a new h (not for the
    // round-off of span / steps, which differs between output intervals).
    fresh_ = std::abs(h - h_factored_) > reuse_ * h;
    if (fresh_ && !refresh(sys, y, t1, h, stats)) {
      failure_ = "the iteration matrix is singular";
      return false;
    }
    if (!newton(sys, y, t1, h, stats)) {
      std::ostringstream msg;
      msg << "Newton did not converge at t = " << t1 << " s (h = " << h << ", " << kMaxHalvings
          << " halvings of dt)";
      failure_ = msg.str();
      return false;
    }
    return true;
  }

  // Accepts the solved step: q, v, a, vd, lambda at n+1; false (and
  // diverged_) when the new state fails the system's checks.
  bool accept(System& sys, std::vector<double>& y, double t1, double h, SolverStats& stats) {
    const int nu = nu_, m = m_;
    step_state(h);
    std::vector<double>& yn = ytrial_;
    set_state(sys, yn, y, h);
    y = yn;
    a_ = a1_, vd_ = vd1_;
    for (int k = 0; k < m; ++k) lam_[k] = x_[nu + k];
    // The residuals skip the mass inverse; the projection weights by it.
    if (sys.has_added_mass()) sys.refresh_mass_inverse(t1, y.data());
    sys.project(t1, y.data());
    sys.get_velocities(y.data(), v_.data());
    ++stats.steps;
    const std::string bad = sys.check(y.data());
    if (!bad.empty()) {
      std::ostringstream msg;
      msg << (sys.fault().empty() ? "diverged" : "stopped") << " at t = " << t1 << " s (step " << stats.steps
          << "): " << bad;
      failure_ = msg.str();
      diverged_ = true;
      return false;
    }
    sys.commit(t1, y.data());  // accepted: history variables move on
    return true;
  }

  // A new iteration matrix at the current iterate x_.
  bool refresh(System& sys, const std::vector<double>& y, double t1, double h, SolverStats& stats) {
    ++stats.jacobians;
    const bool ok = jacobian(sys, y, t1, h, stats);
    h_factored_ = ok ? h : -1;
    return ok;
  }

  // a1, v1, vd1 from the unknown dq (x_ head) for step h.
  // (Coefficients first: this runs for every residual, and divisions in the
  // loop were a twentieth of a line's whole run.)
  void step_state(double h) {
    a1_.resize(nu_), v1_.resize(nu_), vd1_.resize(nu_);
    const double ca = 1 / (beta_ * h), cb = (0.5 - beta_) * h, c1 = (1 - gamma_) * h, c2 = gamma_ * h;
    const double d = 1 / (1 - af_), d1 = (1 - am_) * d, d2 = am_ * d, d3 = af_ * d;
    for (int i = 0; i < nu_; ++i) {
      a1_[i] = (x_[i] - v_[i] - cb * a_[i]) * ca;
      v1_[i] = v_[i] + c1 * a_[i] + c2 * a1_[i];
      vd1_[i] = d1 * a1_[i] + d2 * a_[i] - d3 * vd_[i];
    }
  }

  void set_state(const System& sys, std::vector<double>& out, const std::vector<double>& y, double h) const {
    out = y;
    sys.displace(out.data(), x_.data(), h);
    sys.set_velocities(out.data(), v1_.data());
  }

  void residual(System& sys, const std::vector<double>& y, double t1, double h, std::vector<double>& r) {
    ++residuals_;
    step_state(h);
    set_state(sys, ytrial_, y, h);
    sys.static_forces(t1, ytrial_.data(), r.data(), false);  // r = f, then the residual below
    const Model& model = sys.model();
    for (std::size_t b = 0; b < model.bodies.size(); ++b) {
      const BodyDef& body = model.bodies[b];
      if (!body.dynamic()) continue;
      const int o = sys.velocity_offset(int(b));
      for (int i = 0; i < 3; ++i) r[o + i] = body.mass * vd1_[o + i] - r[o + i];
      if (body.kind != BodyKind::Rigid) continue;
      const Vec3 w(v1_[o + 3], v1_[o + 4], v1_[o + 5]), wd(vd1_[o + 3], vd1_[o + 4], vd1_[o + 5]);
      const Vec3 rot = body.inertia * wd + w.cross(body.inertia * w);
      for (int i = 0; i < 3; ++i) r[o + 3 + i] = rot[i] - r[o + 3 + i];
    }
    sys.add_added_mass_times(vd1_.data(), r.data());  // fluid added mass (Morison)
    if (m_) {
      ConstraintSolver* cs = sys.constraint_solver();
      cs->evaluate(EvalContext(t1, sys.workspace().kin.data()));
      cs->transpose_times(x_.data() + nu_, gt_.data());
      for (int i = 0; i < nu_; ++i) r[i] += gt_[i];
      const double s = 1 / (beta_ * h * h);
      // A switched-off row (ConstraintSolver::set_enabled, a released guide) reads lambda_k = 0.
      for (int k = 0; k < m_; ++k) r[nu_ + k] = row_on(cs, k) ? s * cs->row_data()[k].phi : x_[nu_ + k];
    }
  }

  // The analytic part: the residual's force rows are M vd - f + ..., with
  // dq = h x (q_n exp(h x) for rotations) and dv/dx = gamma/beta, so they get
  // -(h K T(h x_j) + (gamma/beta) C): T the right Jacobian of SO(3)'s exp at
  // rigid body j's rotation increment h x_j (the tangent map from x to the
  // body-axes rotation that K is taken against), so the matrix is exact.
  bool jacobian(System& sys, const std::vector<double>& y, double t1, double h, SolverStats& stats) {
    if (what_ == Differenced::Nothing) return element_jacobian(sys, y, t1, h);
    std::fill(A_.valuePtr(), A_.valuePtr() + A_.nonZeros(), 0.0);  // differences fill only their rows
    sys.skip_analytic(use_analytic_);
    residual(sys, y, t1, h, r_);
    ++stats.jacobian_evaluations;
    for (const auto& cols : groups_) {
      for (int c : cols) x_[c] += eps_;
      residual(sys, y, t1, h, rp_);
      ++stats.jacobian_evaluations;
      for (int c : cols) {
        x_[c] -= eps_;
        for (std::size_t k = 0; k < col_rows_[c].size(); ++k)
          A_.valuePtr()[index_[c][k]] = (rp_[col_rows_[c][k]] - r_[col_rows_[c][k]]) / eps_;
      }
    }
    sys.skip_analytic(false);
    if (use_analytic_) {
      iterate_state(sys, y, h);
      PatternSink sink(uoff_, ncoord_, A_, -h, -gamma_ / beta_, &tangent_);
      sys.load_jacobian(t1, ytrial_.data(), sink);
    }
    if (m_) {  // the constraint rows at the current iterate
      residual(sys, y, t1, h, r_);
      ++stats.jacobian_evaluations;
      multiplier_columns(sys);
    }
    factored_rows_ = enabled_rows(sys);
    return lu_.factor(A_);
  }

  // The state at the current iterate (ytrial_, v1_) and the tangent map
  // T(h x_j) of each rigid body's rotation increment, for the blocks.
  void iterate_state(const System& sys, const std::vector<double>& y, double h) {
    step_state(h);
    set_state(sys, ytrial_, y, h);
    for (std::size_t b = 0; b < uoff_.size(); ++b)
      if (ncoord_[b] == 6) tangent_[b] = so3_right_jacobian(h * Vec3(x_[uoff_[b] + 3], x_[uoff_[b] + 4], x_[uoff_[b] + 5]));
  }

  // d(G^T lambda)/d lambda_k = G^T e_k at the last constraint evaluation; a
  // switched-off row reads lambda_k = 0.
  void multiplier_columns(System& sys) {
    for (int k = 0; k < m_; ++k) {
      unit_[k] = 1;
      sys.constraint_solver()->transpose_times(unit_.data(), gt_.data());
      unit_[k] = 0;
      const int col = nu_ + k;
      const bool on = row_on(sys.constraint_solver(), k);
      for (std::size_t j = 0; j < col_rows_[col].size(); ++j)
        A_.valuePtr()[index_[col][j]] = on || !dropped_[k] ? gt_[col_rows_[col][j]] : 0.0;
      A_.valuePtr()[diag_[col]] = on ? 0.0 : 1.0;
    }
  }

  // `jacobian: "elements"`: the whole matrix from blocks, no residuals.
  // With ca = (1 - am) / ((1 - af) beta h) = d vd/dx and cv = gamma / beta =
  // dv/dx, a body's force rows get
  //   ca (M + Ma) + cv (w x I - (I w) x)   (inertia, gyroscopic; Ma in
  //                                         velocity coordinates, its turn
  //                                         with the body, ~Ma a h, left out)
  //   - h K T - cv C                       (every element and joint,
  //                                         System::load_all_jacobians)
  // and a constraint row Phi / (beta h^2) gets G T / (beta h) on the dq of its
  // bodies (dq = h T x, G in velocity coordinates), T the tangent map of the
  // rotation increment as in jacobian().
  bool element_jacobian(System& sys, const std::vector<double>& y, double t1, double h) {
    double* values = A_.valuePtr();
    std::fill(values, values + A_.nonZeros(), 0.0);
    iterate_state(sys, y, h);
    const double cv = gamma_ / beta_, ca = (1 - am_) / ((1 - af_) * beta_ * h);
    PatternSink loads(uoff_, ncoord_, A_, -h, -cv, &tangent_);
    sys.load_all_jacobians(t1, ytrial_.data(), x_.data() + nu_, loads);
    PatternSink inertia(uoff_, ncoord_, A_, 0.0, 1.0);
    const Model& model = sys.model();
    for (std::size_t b = 0; b < model.bodies.size(); ++b) {
      const BodyDef& body = model.bodies[b];
      if (uoff_[b] < 0) continue;
      Mat6 B = Mat6::Zero();
      if (const Mat6* Ma = sys.added_mass_block(int(b))) B = ca * *Ma;
      B.topLeftCorner<3, 3>().diagonal().array() += ca * body.mass;
      if (body.kind == BodyKind::Rigid) {
        const Vec3 w(v1_[uoff_[b] + 3], v1_[uoff_[b] + 4], v1_[uoff_[b] + 5]);
        B.bottomRightCorner<3, 3>() += ca * body.inertia + cv * (skew(w) * body.inertia - skew(body.inertia * w));
      }
      inertia.add(int(b), int(b), Mat6::Zero(), B);
    }
    if (m_) {
      const ConstraintSolver* cs = sys.constraint_solver();
      const std::vector<BodyKin>& kin = sys.workspace().kin;
      for (const RowEntry& e : row_entries_) {
        if (!row_on(cs, e.row)) continue;
        const ConstraintRow& row = cs->row_data()[e.row];
        const double* J = e.side ? row.J2 : row.J1;
        for (int i = 0; i < 3; ++i) values[e.index[i]] = J[i] / (beta_ * h);
        if (ncoord_[e.body] < 6) continue;
        // omega in body axes: d/d(omega_body) = J_omega R; then the tangent map.
        const Vec3 g = tangent_[e.body].transpose() * (kin[e.body].R.transpose() * Vec3(J[3], J[4], J[5]));
        for (int i = 0; i < 3; ++i) values[e.index[3 + i]] = g[i] / (beta_ * h);
      }
      multiplier_columns(sys);
    }
    factored_rows_ = enabled_rows(sys);
    return lu_.factor(A_);
  }

  // Rows switched on at the last evaluation: when a guide lets go within a
  // step, the factored matrix no longer matches and Newton asks for a new one.
  int enabled_rows(System& sys) const {
    int on = 0;
    for (int k = 0; k < m_; ++k) on += sys.constraint_solver()->row_enabled(k);
    return on;
  }

  // Modified Newton: the matrix is kept over steps while the corrections
  // contract fast. Their ratio theta estimates the contraction rate; when it
  // says that more than kStaleAhead further iterations would be needed with
  // a matrix from earlier steps that contracts slower than kStaleTheta (a
  // node touching or leaving the seabed, motion since the matrix was made),
  // or more than kFreshAhead otherwise (a tight tolerance needs several
  // iterations even with an exact matrix, and a new one would not save
  // them), the matrix is rebuilt at the current iterate, up to
  // kMaxRefreshes times per step. A matrix from the first step alone converged at
  // theta ~ 0.86 on the line of bench/scenes/line_heave.json, and not at all
  // once touchdown nodes landed.
  bool newton(System& sys, const std::vector<double>& y, double t1, double h, SolverStats& stats) {
    const int n = nu_ + m_;
    double prev = 0;
    int refreshes = 0;
    for (int it = 0; it < kMaxIterations; ++it) {
      residual(sys, y, t1, h, r_);
      if (m_ && enabled_rows(sys) != factored_rows_) {  // a guide let go: the matrix must know
        if (refreshes == kMaxRefreshes || !refresh(sys, y, t1, h, stats)) return false;
        ++refreshes;
        continue;
      }
      for (int i = 0; i < n; ++i) r_[i] = -r_[i];
      if (!lu_.solve(r_.data())) return false;
      // Converged when the accelerations a_{n+1} = (dq - ...)/(beta h) have settled:
      // a tolerance on the position correction alone would let the
      // accelerations err by tol/(beta h^2).
      double norm = 0, amax = 0;
      for (int i = 0; i < n; ++i) x_[i] += r_[i];
      for (int i = 0; i < nu_; ++i) amax = std::max(amax, std::abs(a_[i]));
      for (int i = 0; i < nu_; ++i) norm = std::max(norm, std::abs(r_[i]) / (beta_ * h) / (tol_ * (1 + amax)));
      if (!std::isfinite(norm)) return false;
      const double theta = prev > 0 ? norm / prev : 0;
      prev = norm;
      // Converged when this correction is below the tolerance, or when the
      // iteration is estimated to be that close to its limit with a safety
      // factor: a contracting iteration is still about theta / (1 - theta)
      // times its last correction away (Hairer & Wanner's stopping test,
      // IV.8, with their kappa ~0.1). With a fresh matrix theta is ~0.01,
      // so the second correction usually ends the step; the correction test
      // alone cost a third residual in two steps of three on the line of
      // bench/scenes/line_heave.json. (theta >= 1 below the tolerance is
      // round-off, not divergence.)
      const bool contracts = theta > 0 && theta < 1;
      const double left = contracts ? norm * theta / (1 - theta) : INFINITY;
      const bool close = (theta > 0.5 && theta < 1 ? left < 1 : norm < 1) || left < kSafety;
      if (close && constraints_met(sys, y, t1, h)) return true;
      const bool cheap = what_ == Differenced::Nothing;  // matrices of element blocks
      const double ahead = refreshes || fresh_ || !cheap || theta < kStaleTheta ? kFreshAhead : kStaleAhead;
      const bool slow = theta >= 1 || (theta > 0 && std::log(norm) > ahead * -std::log(theta));
      if (slow) {
        if (refreshes == kMaxRefreshes || !refresh(sys, y, t1, h, stats)) return false;
        ++refreshes;
      }
    }
    return false;
  }

  // The joints at the current iterate: kinematics and constraint rows only
  // (a full residual here, discarded on success, was a fifth of a step's cost).
  bool constraints_met(System& sys, const std::vector<double>& y, double t1, double h) {
    if (!m_) return true;
    step_state(h);
    set_state(sys, ytrial_, y, h);
    sys.update_kinematics(t1, ytrial_.data());
    ConstraintSolver* cs = sys.constraint_solver();
    cs->evaluate(EvalContext(t1, sys.workspace().kin.data()));
    double phi = 0;
    for (int k = 0; k < m_; ++k)
      phi = std::max(phi, cs->row_enabled(k) ? std::abs(cs->row_data()[k].phi) : std::abs(x_[nu_ + k]) * beta_ * h * h);
    return phi < 1e-10 * size_;
  }

  IntegrationResult fail(System& sys, long rhs0, SolverStats& stats, double t, const std::string& msg) {
    stats.rhs_evaluations = sys.rhs_count() - rhs0 + residuals_;
    return {false, t, msg};
  }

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

}  // namespace

void register_generalized_alpha(Registry& reg) {
  TypeInfo t;
  t.name = "generalized_alpha";
  t.category = Category::Solver;
  t.summary = "implicit generalised-alpha (Chung-Hulbert, Arnold-Bruls index-3 form on the rotation group), fixed "
              "step or optionally error-controlled, Newton with a sparse iteration matrix (analytic element "
              "Jacobians where available, coloured FD otherwise) and KLU";
  t.params = {param("dt", PType::Number, "time step (the first step when adaptive)").u("s").gt(0).def(1e-3),
              param("rho_inf", PType::Number, "spectral radius at infinite frequency (1: no numerical damping)")
                  .ge(0).le(1).def(0.8),
              param("newton_tolerance", PType::Number, "largest change of the accelerations in the last Newton "
                    "iteration, relative to 1 + max |a|").gt(0).def(1e-6),
              param("jacobian", PType::Choice, "iteration matrix: \"elements\": every element and joint gives its "
                    "blocks (analytic where it has them, else differences of that element alone) and the inertia "
                    "terms are exact, no residual differences; \"analytic\": analytic blocks where elements have "
                    "them, coloured differences of the residual for the rest; \"fd\": coloured differences of "
                    "everything").one_of({"elements", "analytic", "fd"}).def("elements"),
              param("adaptive", PType::Bool, "choose the step from a local error estimate of the positions "
                    "(false: fixed dt)").def(false),
              param("rtol", PType::Number, "adaptive: relative tolerance (to the distance the fastest motion "
                    "covers in a step)").gt(0).def(1e-3),
              param("atol", PType::Number, "adaptive: absolute tolerance of the positions").u("m or rad").gt(0)
                  .def(1e-6),
              param("min_step", PType::Number, "adaptive: smallest step; a step rejected at it fails the run")
                  .u("s").gt(0).def(1e-8),
              param("max_step", PType::Number, "adaptive: largest step; 0 = no limit but the output interval")
                  .u("s").ge(0).def(0.0)};
  t.make_solver = [](const ParamReader& r) {
    StepControl c;
    c.adaptive = r.flag("adaptive");
    c.rtol = r.number("rtol"), c.atol = r.number("atol");
    c.min_step = r.number("min_step"), c.max_step = r.number("max_step");
    return std::make_shared<GeneralizedAlpha>(r.number("dt"), r.number("rho_inf"), r.number("newton_tolerance"),
                                              r.str("jacobian") == "elements"   ? Differenced::Nothing
                                              : r.str("jacobian") == "analytic" ? Differenced::NonAnalytic
                                                                                : Differenced::Everything,
                                              c);
  };
  reg.add(std::move(t));
}

}  // namespace offdyn

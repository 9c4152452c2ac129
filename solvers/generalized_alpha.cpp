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
#include "solvers/generalized_alpha.hpp"

#include <sstream>

#include "engine/redundant_rows.hpp"
#include "solvers/solvers.hpp"

namespace offdyn {

IntegrationResult GeneralizedAlpha::integrate(System& sys, std::vector<double>& y, double t0, double t_end, double dt_out,
                                              OutputSink& sink, SolverStats& stats) {
  setup(sys);
  const long rhs0 = sys.rhs_count();
  residuals_ = 0, diverged_ = false;
  // Joints close to 1e-10 of the model's size (round-off of positions of a
  // 1000 m line is ~1e-13 of 700 m; an absolute 1e-10 m could never be met).
  size_ = std::max(1.0, sys.position_scale(y.data()));
  const int nu = nu_, m = m_, n = nu + m;
  const auto times = output_times(t0, t_end, dt_out);
  x_.assign(n, 0), r_.assign(n, 0), rp_.assign(n, 0);
  if (const std::vector<double>* r = sink.resume_state()) {
    std::size_t j = resume(sys, y, *r, times, stats);
    if (j == 0) return fail(sys, rhs0, stats, t0, "the checkpoint does not fit this model and solver");
    for (++j; j < times.size(); ++j)
      if (!interval(sys, y, times, j, sink, stats)) return fail(sys, rhs0, stats, fail_t_, failure_);
    stats.rhs_evaluations = sys.rhs_count() - rhs0 + residuals_;
    return {true, t_end, {}};
  }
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
  count_dropped(sys, stats);
  if (m) {
    const auto& l = sys.constraint_solver()->lambda();
    for (int k = 0; k < m; ++k) lam_[k] = dropped_[k] ? 0.0 : l[k];
  }
  sink.sample(t0, y.data());
  h_factored_ = -1;
  hw_ = std::clamp(dt_, ctl_.min_step, max_step_);
  speed_ = 0, rejected_ = false;
  for (std::size_t j = 1; j < times.size(); ++j)
    if (!interval(sys, y, times, j, sink, stats)) return fail(sys, rhs0, stats, fail_t_, failure_);
  stats.rhs_evaluations = sys.rhs_count() - rhs0 + residuals_;
  return {true, t_end, {}};
}

std::string GeneralizedAlpha::describe() const {
  std::ostringstream s;
  s << "generalized_alpha dt=" << dt_ << " rho_inf=" << rho_ << " jacobian="
    << (what_ == Differenced::Nothing ? "elements" : what_ == Differenced::NonAnalytic ? "analytic" : "fd");
  if (ctl_.adaptive) s << " adaptive rtol=" << ctl_.rtol << " atol=" << ctl_.atol;
  return s.str();
}

// Output interval j: its steps, its sample, and a checkpoint when one is due.
bool GeneralizedAlpha::interval(System& sys, std::vector<double>& y, const OutputTimes& times, std::size_t j, OutputSink& sink,
                                SolverStats& stats) {
  const bool ok = ctl_.adaptive ? adaptive_interval(sys, y, times[j - 1], times[j], stats)
                                : fixed_interval(sys, y, times[j - 1], times[j], stats);
  if (!ok) return false;
  sink.sample(times[j], y.data());
  if (sink.checkpoint_due(times[j])) sink.checkpoint(times[j], y, checkpoint(j));
  return true;
}

// Fixed step: the output interval in equal steps of at most dt.
bool GeneralizedAlpha::fixed_interval(System& sys, std::vector<double>& y, double t0, double t1, SolverStats& stats) {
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
bool GeneralizedAlpha::adaptive_interval(System& sys, std::vector<double>& y, double t0, double t1, SolverStats& stats) {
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

// One try of a step h from t. A rejection (error estimate above 1, or
// Newton failing: then half the step) leaves the state as it was and sets
// a smaller hw_.
GeneralizedAlpha::Attempt GeneralizedAlpha::attempt(System& sys, std::vector<double>& y, double t, double h, SolverStats& stats) {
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
bool GeneralizedAlpha::shrink(double t, double h, double next, const std::string& why) {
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
void GeneralizedAlpha::propose(double ideal, bool estimated) {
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
double GeneralizedAlpha::error_norm(double h, int& order) {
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

// One step of h from t0. When Newton fails even with fresh matrices, the
// step is split into two of h/2 (down to h / 2^kMaxHalvings); the next
// step is the full h again. Divergence of the state is not retried.
bool GeneralizedAlpha::advance(System& sys, std::vector<double>& y, double t0, double h, int depth, SolverStats& stats) {
  if (step(sys, y, t0 + h, h, stats)) return true;
  if (diverged_ || depth == kMaxHalvings) return false;
  ++stats.rejected_steps;
  return advance(sys, y, t0, 0.5 * h, depth + 1, stats) &&
         advance(sys, y, t0 + 0.5 * h, 0.5 * h, depth + 1, stats);
}

// Solves the step to t1 and accepts it; false (and failure_) when Newton
// fails or the state diverges (diverged_).
bool GeneralizedAlpha::step(System& sys, std::vector<double>& y, double t1, double h, SolverStats& stats) {
  return solve(sys, y, t1, h, stats) && accept(sys, y, t1, h, stats);
}

// Newton for the step to t1 from the state (y, v_, a_, vd_, lam_), which
// it leaves as it was; false (and failure_) when it fails.
bool GeneralizedAlpha::solve(System& sys, std::vector<double>& y, double t1, double h, SolverStats& stats) {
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
bool GeneralizedAlpha::accept(System& sys, std::vector<double>& y, double t1, double h, SolverStats& stats) {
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
bool GeneralizedAlpha::refresh(System& sys, const std::vector<double>& y, double t1, double h, SolverStats& stats) {
  ++stats.jacobians;
  const bool ok = jacobian(sys, y, t1, h, stats);
  h_factored_ = ok ? h : -1;
  return ok;
}

// a1, v1, vd1 from the unknown dq (x_ head) for step h.
// (Coefficients first: this runs for every residual, and divisions in the
// loop were a twentieth of a line's whole run.)
void GeneralizedAlpha::step_state(double h) {
  a1_.resize(nu_), v1_.resize(nu_), vd1_.resize(nu_);
  const double ca = 1 / (beta_ * h), cb = (0.5 - beta_) * h, c1 = (1 - gamma_) * h, c2 = gamma_ * h;
  const double d = 1 / (1 - af_), d1 = (1 - am_) * d, d2 = am_ * d, d3 = af_ * d;
  for (int i = 0; i < nu_; ++i) {
    a1_[i] = (x_[i] - v_[i] - cb * a_[i]) * ca;
    v1_[i] = v_[i] + c1 * a_[i] + c2 * a1_[i];
    vd1_[i] = d1 * a1_[i] + d2 * a_[i] - d3 * vd_[i];
  }
}

void GeneralizedAlpha::set_state(const System& sys, std::vector<double>& out, const std::vector<double>& y, double h) const {
  out = y;
  sys.displace(out.data(), x_.data(), h);
  sys.set_velocities(out.data(), v1_.data());
}

IntegrationResult GeneralizedAlpha::fail(System& sys, long rhs0, SolverStats& stats, double t, const std::string& msg) {
  stats.rhs_evaluations = sys.rhs_count() - rhs0 + residuals_;
  return {false, t, msg};
}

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
